#!/usr/bin/env bash
# The seventeenth session's device run (docs/benchmarks.md): the fused compose against the
# tree before it, the headline frames, and the ISM build's unrolled reads.
# bash bench/session17.sh OUT BEFORE_SRC U4_SRC U1_SRC U2_SRC (BEFORE_SRC: git archive 4aa8930
# src; U*: that tree with bench/experiments/ism-build-unroll.patch, ISM_BUILD_UNROLL = 4, 1, 2)
set -u
out=$1; before=$2; w=/tmp/s17; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved"
ba() { python3 bench/before_after.py "$@" 2>&1 | grep "^|"; }
{
  echo "## fused compose: before vs this tree"
  ba "$w/fuse" "$before" --frames 20 -- --scene cornell $R -- --scene cornell $R --visibility ism \
    -- --scene glossyroom $R --glossy on -- --scene cornell $R --indirect-scale 0.5 \
    -- --scene atrium $R --visibility ism
} | tee "$out/fuse.md"
bash bench/headline.sh "$w/h" 2>&1 | tee "$out/headline.md"
C="-- --scene cornell $R --visibility ism -- --scene atrium $R --visibility ism"
C="$C -- --scene cornell $R --visibility ism --ism-points 262144"
for u in 4 1 2; do
  src=$3; [ $u = 1 ] && src=$4; [ $u = 2 ] && src=$5
  echo "## before vs ISM_BUILD_UNROLL $u"; AFTER_SRC=$src ba "$w/u$u" "$before" --frames 20 $C
done 2>&1 | tee "$out/unroll.md"
tar -czf "$out/json.tgz" -C "$w" .
