#!/usr/bin/env bash
# The twentieth session's third comparison (docs/benchmarks.md): the RSM's and the
# G-buffer's compute rasterizations run link by link together (Stage.steps, one barrier
# for both; this tree) against .v_head (git archive of d437ed1, src: one after the other).
# Carry [".device", ".v_head"]. bash bench/session20c.sh OUT
set -u
out=$1; w=/tmp/s20c; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved"
python3 bench/before_after.py "$w/lockstep" .v_head/src --frames 30 \
  -- --scene cornell $R -- --scene cornell $R --visibility ism \
  -- --scene atrium $R --visibility ism -- --scene glossyroom $R --glossy on \
  -- --scene cornell $R --indirect-scale 0.5 -- --scene room $R --visibility ism \
  2>&1 | grep "^|\|Error\|error" | tail -n 14 | tee "$out/exp.md"
tar -czf "$out/json.tgz" -C "$w" .
