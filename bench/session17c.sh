#!/usr/bin/env bash
# The seventeenth session's third device run (docs/benchmarks.md): what a dispatch costs,
# the rasterizer without its argument dispatches against .v_head (git archive eeece16 src),
# and the interleaved frame's cost by VPL count. bash bench/session17c.sh OUT
set -u
out=$1; w=/tmp/s17c; mkdir -p "$out" "$w"
python3 bench/dispatch_cost.py --json "$out/dispatch.json"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved"
{
  echo "## rasterizer: args by the last group"
  python3 bench/before_after.py "$w/args" .v_head/src --frames 20 -- --scene cornell $R \
    -- --scene cornell $R --visibility ism -- --scene atrium $R --visibility ism 2>&1 | grep "^|"
  echo "## by VPL count (cornell, interleaved)"
  for v in 256 1024 4096; do
    python3 -m rsmgi bench --scene cornell --width 1920 --height 1080 --vpls $v \
      --indirect interleaved --frames 20 --json "$w/v$v.json" > /dev/null
    python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print('|', sys.argv[2], '|', round(d['frame_gpu_ms']['median'], 3), '|', ' '.join(f'{k} {v[\"median\"]:.3f}' for k, v in d['passes_ms'].items()), '|')" "$w/v$v.json" $v
  done
} 2>&1 | tee "$out/exp.md"
tar -czf "$out/json.tgz" -C "$w" .
