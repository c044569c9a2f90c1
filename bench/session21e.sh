#!/usr/bin/env bash
# The twenty-first session's fifth device run (docs/benchmarks.md): A/B of the exact
# triangles' build on one card: this tree against .v_nopf (no read-ahead of the next
# chunk) and .v_ch128 (chunks of 128 at 32² too), cornell / atrium / shelf with ISM, and
# atrium --ism-triangles 0 / 1024. Carry [".device", ".v_nopf", ".v_ch128"].
# bash bench/session21e.sh OUT
set -u
out=$1; w=/tmp/s21e; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved --visibility ism"
for tree in .v_nopf .v_ch128; do
  python3 bench/before_after.py "$w/$tree" $tree/src --frames 20 \
    -- --scene cornell $R -- --scene atrium $R -- --scene shelf $R \
    -- --scene atrium $R --ism-triangles 0 -- --scene atrium $R --ism-triangles 1024 \
    2>&1 | grep "^|\|Error\|error" | tail -n 12 | sed "s/| before |/| $tree |/" | tee -a "$out/ab.md"
done
tar -czf "$out/json.tgz" -C "$w" .
