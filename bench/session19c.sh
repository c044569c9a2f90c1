#!/usr/bin/env bash
# The nineteenth session's third device run (docs/benchmarks.md): fewer special-function
# ops a pair (one inverse square root for 1/d², |d| and l; GGX D·V with one reciprocal),
# this tree against .v_base (git archive 530f9e1 src), then the gathers' work-group shapes
# on this tree. Carry [".device", ".v_base"]. bash bench/session19c.sh OUT
set -u
out=$1; w=/tmp/s19c; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved"
{
  echo "## fewer special-function ops (before: .v_base)"
  python3 bench/before_after.py "$w/mufu" .v_base/src --frames 20 \
    -- --scene cornell $R -- --scene cornell $R --visibility ism \
    -- --scene atrium $R --visibility ism -- --scene glossyroom $R --glossy off \
    -- --scene glossyroom $R --glossy on -- --scene glossyroom $R --glossy on --visibility ism \
    2>&1 | grep "^|\|Error\|error" | tail -n 14
  echo "## work-group shapes (x,y,pixels), this tree"
  for tile in 16,8,2 16,16,1 8,8,4 16,8,4 32,8,2 8,16,2; do
    for vis in none ism; do
      RSMGI_GATHER_TILE=$tile python3 -m rsmgi bench --scene cornell $R --visibility $vis \
        --frames 20 > "$w/tile-$tile-$vis.txt" 2>&1 || echo "FAILED $tile $vis"
      echo "$tile $vis $(grep -E '^(indirect|frame GPU)' "$w/tile-$tile-$vis.txt" | tr -s ' ' | tr '\n' ' ')"
    done
    for vis in none ism; do
      RSMGI_GLOSSY_TILE=$tile python3 -m rsmgi bench --scene glossyroom $R --glossy on \
        --visibility $vis --frames 20 > "$w/glossy-$tile-$vis.txt" 2>&1 || echo "FAILED g $tile $vis"
      echo "glossy $tile $vis $(grep -E '^(indirect|frame GPU)' "$w/glossy-$tile-$vis.txt" | tr -s ' ' | tr '\n' ' ')"
    done
  done
} 2>&1 | tee "$out/exp.md"
tar -czf "$out/json.tgz" -C "$w" .
