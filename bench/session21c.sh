#!/usr/bin/env bash
# The twenty-first session's third device run (docs/benchmarks.md): exact triangles with
# each triangle's texel box from its vertices' uv grown by the edges' bulge (17x fewer
# texels cast than the cap's disc on atrium), the near queue's memory as plain uints. This tree against
# .v_head (a7e8415, points only), then --ism-triangles and --ism-size on this tree.
# Carry [".device", ".v_head"]. bash bench/session21c.sh OUT
set -u
out=$1; w=/tmp/s21c; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved --visibility ism"
python3 bench/before_after.py "$w/ba" .v_head/src --frames 20 \
  -- --scene cornell $R -- --scene atrium $R -- --scene shelf $R \
  2>&1 | grep "^|\|Error\|error" | tail -n 12 | tee "$out/before_after.md"
{
  for c in "cornell 32 0" "cornell 32 4096" "cornell 64 4096" "shelf 32 4096" "shelf 64 4096" \
           "atrium 32 0" "atrium 32 512" "atrium 32 1024" "atrium 32 2048" "atrium 32 4096" \
           "atrium 64 1024" "atrium 64 4096"; do
    set -- $c
    n="$1-$2-$3"
    python3 -m rsmgi bench --scene $1 $R --ism-size $2 --ism-triangles $3 \
      --frames 20 --json "$w/$n.json" > "$w/$n.txt" 2>&1 || echo "FAILED $n"
    echo "| $1 | $2² | $3 | $(grep -E '^(frame GPU|ism|indirect)' "$w/$n.txt" \
      | awk '{if ($1=="frame") print "frame", $3; else print $1, $2}' | tr '\n' ' ') |"
  done
} 2>&1 | tee "$out/sweep.md"
tar -czf "$out/json.tgz" -C "$w" .
