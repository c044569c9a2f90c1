#!/usr/bin/env bash
# The twenty-first session's gather A/B (docs/benchmarks.md): where the exact texels'
# gather cost goes. This tree against .v_noplane (exact texels with the plain test only)
# and .v_cheapplane (the receiver-plane test in the VPL's frame, no division).
# Carry [".device", ".v_noplane", ".v_cheapplane"]. bash bench/session21i.sh OUT
set -u
out=$1; w=/tmp/s21i; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved --visibility ism"
for tree in .v_noplane .v_cheapplane; do
  python3 bench/before_after.py "$w/$tree" $tree/src --frames 20 \
    -- --scene cornell $R -- --scene shelf $R -- --scene room $R -- --scene atrium $R \
    2>&1 | grep "^|\|Error\|error" | tail -n 8 | sed "s/| before |/| $tree |/" | tee -a "$out/ab.md"
done
tar -czf "$out/json.tgz" -C "$w" .
