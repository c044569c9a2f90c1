#!/usr/bin/env bash
# The seventeenth session's second device run: four one-line experiments against this tree
# (docs/benchmarks.md). bash bench/session17b.sh OUT; trees .v_head (git archive eeece16
# src) and .v_sub (the gathers' tile box by subgroup operations), .v_j2 (the diffuse
# gather's loop two VPLs an iteration), .v_order (the G-buffer after the VPLs and ISM),
# .v_u8 (ISM_BUILD_UNROLL 8).
set -u
out=$1; w=/tmp/s17b; mkdir -p "$out" "$w"
python3 -c "
import moderngl; c = moderngl.create_standalone_context(backend='egl', require=430)
print([e for e in sorted(c.extensions) if 'subgroup' in e.lower()])" | tee "$out/ext.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved"
ba() { python3 bench/before_after.py "$@" 2>&1 | grep "^|"; }
{
  echo "## subgroup tile box"
  AFTER_SRC=.v_sub/src ba "$w/sub" .v_head/src --frames 20 -- --scene cornell $R \
    -- --scene glossyroom $R --glossy on -- --scene cornell $R --visibility ism
  echo "## two VPLs an iteration"
  AFTER_SRC=.v_j2/src ba "$w/j2" .v_head/src --frames 20 -- --scene cornell $R \
    -- --scene atrium $R
  echo "## G-buffer after the VPLs"
  AFTER_SRC=.v_order/src ba "$w/order" .v_head/src --frames 20 -- --scene cornell $R \
    -- --scene cornell $R --visibility ism -- --scene atrium $R --visibility ism
  echo "## ISM_BUILD_UNROLL 8"
  AFTER_SRC=.v_u8/src ba "$w/u8" .v_head/src --frames 20 -- --scene cornell $R --visibility ism \
    -- --scene cornell $R --visibility ism --ism-points 262144
} 2>&1 | tee "$out/exp.md"
tar -czf "$out/json.tgz" -C "$w" .
