#!/usr/bin/env bash
# The twenty-first session's point density for the hybrid maps (docs/benchmarks.md):
# atrium's ISM build and frame at --ism-points 65536 / 131072 / 196608 / 262144 with the
# default 1024 exact triangles, and points only (--ism-triangles 0) beside them.
# Carry [".device"]. bash bench/session21g.sh OUT
set -u
out=$1; w=/tmp/s21g; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved --visibility ism"
{
  for c in "atrium 0 65536" "atrium 1024 65536" "atrium 1024 131072" "atrium 1024 196608" \
           "atrium 1024 262144" "glossyroom 1024 65536" "glossyroom 1024 196608" \
           "spheres 1024 65536" "spheres 1024 196608" "cornell 1024 196608"; do
    set -- $c
    n="$1-$2-$3"
    python3 -m rsmgi bench --scene $1 $R --ism-triangles $2 --ism-points $3 \
      --frames 20 --json "$w/$n.json" > "$w/$n.txt" 2>&1 || echo "FAILED $n"
    echo "| $1 | $2 | $3 | $(grep -E '^(frame GPU|ism|indirect)' "$w/$n.txt" \
      | awk '{if ($1=="frame") print "frame", $3; else print $1, $2}' | tr '\n' ' ') |"
  done
} 2>&1 | tee "$out/sweep.md"
tar -czf "$out/json.tgz" -C "$w" .
