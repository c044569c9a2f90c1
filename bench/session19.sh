#!/usr/bin/env bash
# The nineteenth session's device run (docs/benchmarks.md): the gathers' K² subsets of a
# tile as consecutive work groups (this tree) against .v_base (git archive 0b9a8df src),
# then the headline frames on this tree. Carry [".device", ".v_base"].
# bash bench/session19.sh OUT
set -u
out=$1; w=/tmp/s19; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved"
{
  echo "## subsets of a tile consecutive (before: .v_base, after: this tree)"
  python3 bench/before_after.py "$w/zx" .v_base/src --frames 20 -- --scene cornell $R \
    -- --scene cornell $R --visibility ism -- --scene atrium $R --visibility ism \
    -- --scene glossyroom $R --glossy on -- --scene glossyroom $R --glossy on --visibility ism \
    -- --scene cornell $R --indirect-scale 0.5 2>&1 | grep "^|\|Error\|error" | tail -n 16
} 2>&1 | tee "$out/exp.md"
CEILINGS=/none bash bench/headline.sh "$w/head" 2>&1 | tee "$out/headline.md"
tar -czf "$out/json.tgz" -C "$w" .
