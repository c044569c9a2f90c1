#!/usr/bin/env bash
# The nineteenth session's fourth device run (docs/benchmarks.md): more work-group shapes
# (x,y,pixels) of the interleaved and glossy gathers around 16,8,2, then the headline
# frames on this tree. Carry [".device"]. bash bench/session19d.sh OUT
set -u
out=$1; w=/tmp/s19d; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved"
{
  for tile in 16,8,2 16,4,2 8,8,2 32,4,2 16,8,3 16,4,4; do
    for vis in none ism; do
      RSMGI_GATHER_TILE=$tile python3 -m rsmgi bench --scene cornell $R --visibility $vis \
        --frames 20 > "$w/tile-$tile-$vis.txt" 2>&1 || echo "FAILED $tile $vis"
      echo "$tile $vis $(grep -E '^(indirect|frame GPU)' "$w/tile-$tile-$vis.txt" | tr -s ' ' | tr '\n' ' ')"
    done
  done
  for tile in 16,4,2 8,8,2 32,4,2; do
    for vis in none ism; do
      RSMGI_GLOSSY_TILE=$tile python3 -m rsmgi bench --scene glossyroom $R --glossy on \
        --visibility $vis --frames 20 > "$w/glossy-$tile-$vis.txt" 2>&1 || echo "FAILED g $tile $vis"
      echo "glossy $tile $vis $(grep -E '^(indirect|frame GPU)' "$w/glossy-$tile-$vis.txt" | tr -s ' ' | tr '\n' ' ')"
    done
  done
} 2>&1 | tee "$out/exp.md"
CEILINGS=.device/gl_ceilings.py bash bench/headline.sh "$w/head" 2>&1 | tee "$out/headline.md"
tar -czf "$out/json.tgz" -C "$w" .
