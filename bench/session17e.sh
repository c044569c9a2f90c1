#!/usr/bin/env bash
# The seventeenth session's last device run (docs/benchmarks.md): what a dispatch costs; the
# rasterizer without its argument dispatches (.v_raster = git archive 1b9bc40 src) against
# .v_head (git archive eeece16 src); the frame writing only its display image (this tree)
# against .v_raster; the frame by VPL count; the headline frames of this tree. bash bench/session17e.sh OUT
set -u
out=$1; w=/tmp/s17e; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
python3 bench/dispatch_cost.py --json "$out/dispatch.json"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved"
C="-- --scene cornell $R -- --scene cornell $R --visibility ism -- --scene atrium $R --visibility ism"
ba() { python3 bench/before_after.py "$@" 2>&1 | grep "^|"; }
{
  echo "## rasterizer: dispatch sizes by the last group (before eeece16, after 1b9bc40)"
  AFTER_SRC=.v_raster/src ba "$w/raster" .v_head/src --frames 20 $C
  echo "## the frame writes only its display image (before 1b9bc40, after this tree)"
  ba "$w/display" .v_raster/src --frames 20 $C
  echo "## by VPL count (cornell, interleaved): the gather's cost that does not scale"
  for v in 256 1024 4096; do
    python3 -m rsmgi bench --scene cornell $R --vpls $v --frames 20 --json "$w/v$v.json" > /dev/null
    python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print('|', sys.argv[2], '|', round(d['frame_gpu_ms']['median'], 3), '|', ' '.join(f'{k} {v[\"median\"]:.3f}' for k, v in d['passes_ms'].items()), '|')" "$w/v$v.json" $v
  done
} 2>&1 | tee "$out/exp.md"
bash bench/headline.sh "$w/h" 2>&1 | tee "$out/headline.md"
tar -czf "$out/json.tgz" -C "$w" .
