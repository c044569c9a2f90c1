#!/usr/bin/env bash
# The seventeenth session's last device run (docs/benchmarks.md): bench/session17c.sh (what a
# dispatch costs, the rasterizer without its argument dispatches against .v_head = git
# archive eeece16 src, cost by VPL count), then the headline frames of this tree.
# bash bench/session17d.sh OUT
set -u
out=$1; mkdir -p "$out"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
bash bench/session17c.sh "$out"
bash bench/headline.sh /tmp/s17d 2>&1 | tee "$out/headline.md"
