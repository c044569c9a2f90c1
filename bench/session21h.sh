#!/usr/bin/env bash
# The twenty-first session's final headline (docs/benchmarks.md): bench/headline.sh on this
# tree with the card's ceilings, and the ISM frames against .v_head (a7e8415, points only).
# Carry [".device", ".v_head"]. bash bench/session21h.sh OUT
set -u
out=$1; w=/tmp/s21h; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
bash bench/headline.sh "$w/headline" 2>&1 | tee "$out/headline.md"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved --visibility ism"
python3 bench/before_after.py "$w/ba" .v_head/src --frames 20 \
  -- --scene cornell $R -- --scene atrium $R -- --scene shelf $R -- --scene room $R \
  2>&1 | grep "^|\|Error\|error" | tail -n 12 | tee "$out/before_after.md"
tar -czf "$out/json.tgz" -C "$w" .
