#!/usr/bin/env bash
# The twentieth session's first comparison (docs/benchmarks.md): --glossy-scale 0.5 with
# the upsample in the full-resolution filter's vertical pass (this tree) against .v_before
# (git archive of 7187976, src: its own upsample pass), on glossyroom, with and without ISM;
# glossy off and --glossy-scale 1 beside them. Carry [".device", ".v_before"].
# bash bench/session20a.sh OUT
set -u
out=$1; w=/tmp/s20a; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
G="--scene glossyroom --width 1920 --height 1080 --vpls 1024 --indirect interleaved"
python3 bench/before_after.py "$w/up" .v_before/src --frames 30 \
  -- $G --glossy off -- $G --glossy on --glossy-scale 1 -- $G --glossy on --glossy-scale 0.5 \
  -- $G --glossy off --visibility ism -- $G --glossy on --glossy-scale 1 --visibility ism \
  -- $G --glossy on --glossy-scale 0.5 --visibility ism \
  2>&1 | grep "^|\|Error\|error" | tail -n 16 | tee "$out/exp.md"
tar -czf "$out/json.tgz" -C "$w" .
