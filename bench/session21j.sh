#!/usr/bin/env bash
# The twenty-first session's check after the review fixes (docs/benchmarks.md): the ISM
# frames on this tree against .v_head (a7e8415, points only). Carry [".device", ".v_head"].
# bash bench/session21j.sh OUT
set -u
out=$1; w=/tmp/s21j; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved --visibility ism"
python3 bench/before_after.py "$w/ba" .v_head/src --frames 20 \
  -- --scene cornell $R -- --scene atrium $R -- --scene glossyroom $R -- --scene wall $R \
  2>&1 | grep "^|\|Error\|error" | tail -n 8 | tee "$out/before_after.md"
tar -czf "$out/json.tgz" -C "$w" .
