#!/usr/bin/env bash
# The nineteenth session's fifth device run (docs/benchmarks.md): the VPL statistics made
# by the sampler's last work group instead of a dispatch of their own (this tree) against
# .v_mid (git archive of the commit before the change, src). Carry [".device", ".v_mid"].
# bash bench/session19e.sh OUT. Not kept (docs/benchmarks.md, nineteenth session): the
# change was never committed, so this script times nothing new on later trees.
set -u
out=$1; w=/tmp/s19e; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved"
python3 bench/before_after.py "$w/stats" .v_mid/src --frames 30 \
  -- --scene cornell $R -- --scene cornell $R --visibility ism \
  -- --scene atrium $R --visibility ism -- --scene glossyroom $R --glossy on \
  -- --scene cornell $R --indirect-scale 0.5 \
  2>&1 | grep "^|\|Error\|error" | tail -n 12 | tee "$out/exp.md"
tar -czf "$out/json.tgz" -C "$w" .
