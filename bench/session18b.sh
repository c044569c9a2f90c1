#!/usr/bin/env bash
# The eighteenth session's second device run (docs/benchmarks.md). .v_ra: the rasterizer's
# last group writing the next dispatch before the pixels, thread 0 alone after one barrier;
# .v_b: the same after the pixels; this tree: .v_ra with each staged VPL's ISM basis and
# tile worked out once for the thread's pixels, and the ARGS dispatches for draws of more
# than RASTER_LAST_WRITES_GROUPS setup groups; .v_g2: .v_ra with the ISM basis once and
# every pair looked up (no branch on its geometry term); then this tree's headline
# frames (bench/headline.sh), and the gather's cost by deletion (.v_p1-3, probes that
# shade wrongly). bash bench/session18b.sh OUT
set -u
out=$1; w=/tmp/s18b; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved"
RA="-- --scene cornell $R -- --scene atrium $R -- --scene atrium $R --visibility ism"
G="-- --scene cornell $R --visibility ism -- --scene atrium $R --visibility ism -- --scene glossyroom $R --glossy on --visibility ism"
ba() { python3 bench/before_after.py "$@" 2>&1 | grep "^|"; }
{
  echo "## rasterizer: after the pixels (.v_b) -> before them (.v_ra)"
  AFTER_SRC=.v_ra/src ba "$w/ra" .v_b/src --frames 20 $RA
  echo "## .v_ra -> ISM lookups once per staged VPL, ARGS dispatches for large draws (this tree)"
  ba "$w/hoist" .v_ra/src --frames 20 $G -- --scene atrium $R
  echo "## ISM lookups: .v_ra -> once per staged VPL, every pair looked up (.v_g2)"
  AFTER_SRC=.v_g2/src ba "$w/g2" .v_ra/src --frames 20 $G
  echo "## the interleaved gather by deletion (before: this tree; .v_p1: no pair loop,"
  echo "## .v_p2: no VPL staged either, .v_p3: no tile box either; each still reads the G-buffer)"
  for p in p1 p2 p3; do
    AFTER_SRC=.v_$p/src ba "$w/$p" src --frames 20 -- --scene cornell $R
  done
} 2>&1 | tee "$out/exp.md"
bash bench/headline.sh "$w/h" 2>&1 | tee "$out/headline.md"
tar -czf "$out/json.tgz" -C "$w" .
