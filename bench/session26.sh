#!/usr/bin/env bash
# The twenty-sixth session's GPU run (docs/benchmarks.md, twenty-sixth session): the exact
# build's cone form (.v_s16 = 096af69) against 7884bc2 (.v_h, before the row spans), the
# segment length (ISM_SEGMENT 8 / 32 / 64; m4: boxes of at most 4 texels a row cast
# whole), and the exact texels' triangle ids: the tree's build, which writes them (its
# lookups do not read them), and .v_ids, the tree with --ism-exact cast the default.
#   bash bench/session25_pending.sh prepare       # here: .v_h, .v_s8, .v_s32, .v_s64, .v_m4
#   (plus .v_s16 = git archive 096af69 src; .v_ids = the tree's src, ism_exact "cast")
#   source .device/on-device.sh; bash bench/session26.sh "$OUT"   # on the GPU, carrying
#   .device .v_h .v_s8 .v_s32 .v_s64 .v_m4 .v_s16 .v_ids
set -eu
out=$1
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
date -u
for t in s16 h ids tree s8 s32 s64 m4 s16 ids; do
  p=$PWD/.v_$t/src
  [ "$t" = tree ] && p=$PWD/src
  echo "== $t"
  PYTHONPATH=$p:$PYTHONPATH python3 bench/experiments/proxy_cost.py "$out/pc_$t" \
    --cases "atrium default,lowpoly,cornell,shelf" --frames 20 2>&1 | grep "^|"
done
