#!/usr/bin/env bash
# The twenty-second session's guards (docs/benchmarks.md): the ISM frames on this tree
# against .v_prev (8415475, exact triangles without guards). Carry [".device", ".v_prev"].
# bash bench/session22a.sh OUT
set -u
out=$1; w=/tmp/s22a; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved --visibility ism"
python3 bench/before_after.py "$w/ba" .v_prev/src --frames 20 \
  -- --scene cornell $R -- --scene atrium $R -- --scene shelf $R -- --scene glossyroom $R \
  -- --scene wall $R 2>&1 | grep "^|\|Error\|error" | tail -n 12 | tee "$out/before_after.md"
tar -czf "$out/json.tgz" -C "$w" .
