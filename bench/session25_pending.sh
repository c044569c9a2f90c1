#!/usr/bin/env bash
# What the twenty-fifth session left untimed on a GPU (docs/benchmarks.md, twenty-fifth
# session): the exact build's cone form against 7884bc2 (before the row spans), and the
# segment length (ISM_SEGMENT 8 / 16 (the tree's) / 32 / 64, and 16 with boxes of at most
# 4 texels a row cast whole, without their span). About 2 minutes on the device.
#   bash bench/session25_pending.sh prepare       # here: .v_h, .v_s8, .v_s32, .v_s64, .v_m4
#   source .device/on-device.sh; bash bench/session25_pending.sh run "$OUT"   # on the GPU,
#   carrying .device .v_h .v_s8 .v_s32 .v_s64 .v_m4
set -eu
if [ "$1" = prepare ]; then
  for v in h s8 s32 s64 m4; do rm -rf ".v_$v" && mkdir ".v_$v"; done
  git archive 7884bc2 src | tar -x -C .v_h
  for v in s8 s32 s64 m4; do git archive HEAD src | tar -x -C ".v_$v"; done
  for n in 8 32 64; do
    sed -i "s/^ISM_SEGMENT = 16/ISM_SEGMENT = $n/" ".v_s$n/src/rsmgi/passes/defines.py"
  done
  sed -i 's/ivec2 span = row_span(a, y);/ivec2 span = bw <= 4u ? ivec2(0, SIDE - 1) : row_span(a, y);/' \
    .v_m4/src/rsmgi/shaders/ism_build.glsl
  grep -c "bw <= 4u" .v_m4/src/rsmgi/shaders/ism_build.glsl
  exit 0
fi
out=$2
for t in h s16 s8 s32 s64 m4 h; do
  p=$PWD/.v_$t/src
  [ "$t" = s16 ] && p=$PWD/src
  echo "== $t"
  PYTHONPATH=$p:$PYTHONPATH python3 bench/experiments/proxy_cost.py "$out/pc_$t" \
    --cases "atrium default,lowpoly,cornell,shelf" --frames 20 2>&1 | grep "^|"
done
