#!/usr/bin/env bash
# The eighteenth session's first device run (docs/benchmarks.md): the rasterizer's last
# group writing the next dispatch before the pixels, counters not coherent (.v_nc: every
# thread's memory barrier; this tree: only after a count's atomic, one barrier, before the
# pixels; .v_b: the same after them) against .v_head (git
# archive eeece16 src, the argument dispatches). Its first run compared coherent counters
# (docs/benchmarks.md). bash bench/session18a.sh OUT
set -u
out=$1; w=/tmp/s18a; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved"
C="-- --scene cornell $R -- --scene cornell $R --visibility ism -- --scene atrium $R --visibility ism -- --scene atrium $R"
ba() { python3 bench/before_after.py "$@" 2>&1 | grep "^|"; }
{
  echo "## eeece16 -> reordered, not coherent, every thread's memory barrier (.v_nc)"
  AFTER_SRC=.v_nc/src ba "$w/nc" .v_head/src --frames 20 $C
  echo "## eeece16 -> one barrier, thread 0 alone after it, before the pixels (this tree)"
  ba "$w/tree" .v_head/src --frames 20 $C
  echo "## eeece16 -> the same after the pixels (.v_b)"
  AFTER_SRC=.v_b/src ba "$w/b" .v_head/src --frames 20 $C
} 2>&1 | tee "$out/exp.md"
tar -czf "$out/json.tgz" -C "$w" .
