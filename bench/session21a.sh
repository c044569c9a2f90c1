#!/usr/bin/env bash
# The twenty-first session's first device run (docs/benchmarks.md): exact triangles in the
# imperfect shadow maps (--ism-triangles, passes/occluders.py). The headline ISM frames on
# this tree (default 4096 triangles) against .v_head (git archive of a7e8415, points only),
# then this tree's ISM build over --ism-triangles and --ism-size. Carry [".device", ".v_head"].
# bash bench/session21a.sh OUT
set -u
out=$1; w=/tmp/s21a; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved --visibility ism"
python3 bench/before_after.py "$w/ba" .v_head/src --frames 20 \
  -- --scene cornell $R -- --scene atrium $R -- --scene shelf $R \
  2>&1 | grep "^|\|Error\|error" | tail -n 12 | tee "$out/before_after.md"
{
  for scene in cornell atrium shelf; do
    for size in 32 64; do
      for t in 0 1024 4096 16384; do
        n="$scene-$size-$t"
        python3 -m rsmgi bench --scene $scene $R --ism-size $size --ism-triangles $t \
          --frames 20 --json "$w/$n.json" > "$w/$n.txt" 2>&1 || echo "FAILED $n"
        echo "| $scene | $size² | $t | $(grep -E '^(frame GPU|ism|gather|indirect)' "$w/$n.txt" \
          | awk '{if ($1=="frame") print "frame", $3; else print $1, $2}' | tr '\n' ' ') |"
      done
    done
  done
} 2>&1 | tee "$out/sweep.md"
tar -czf "$out/json.tgz" -C "$w" .
