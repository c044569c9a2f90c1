#!/usr/bin/env bash
# The nineteenth session's second device run (docs/benchmarks.md): the gathers' runs of
# GATHER_SUBSET_BLOCK tiles of one subset (.v_b2, .v_b4, .v_b8: this tree with 2, 4, 8)
# and the ISM atlas in 16-bit floats (.v_h16), each against this tree (1, 32-bit).
# Carry [".device", ".v_b2", ".v_b4", ".v_b8", ".v_h16"]. bash bench/session19b.sh OUT
set -u
out=$1; w=/tmp/s19b; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved"
for t in b2 b4 b8 h16; do
  echo "## .v_$t (before: this tree)"
  AFTER_SRC=.v_$t/src python3 bench/before_after.py "$w/$t" src --frames 20 \
    -- --scene cornell $R -- --scene cornell $R --visibility ism \
    -- --scene atrium $R --visibility ism -- --scene glossyroom $R --glossy on --visibility ism \
    2>&1 | grep "^|\|Error\|error" | tail -n 10
done 2>&1 | tee "$out/exp.md"
tar -czf "$out/json.tgz" -C "$w" .
