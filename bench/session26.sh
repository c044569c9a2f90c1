#!/usr/bin/env bash
# The twenty-sixth session's GPU run (docs/benchmarks.md, twenty-sixth session): the exact
# build's cone form (.v_s16 = 096af69) against 7884bc2 (.v_h, before the row spans), the
# segment length (ISM_SEGMENT 8 / 32 / 64; m4: boxes of at most 4 texels a row cast
# whole), and the exact texels' triangle ids: the tree's build, which writes them (its
# lookups do not read them), and .v_ids, the tree with --ism-exact cast the default.
#   bash bench/session25_pending.sh prepare       # here: .v_h, .v_s8, .v_s32, .v_s64, .v_m4
#   (plus .v_s16 = git archive 096af69 src; .v_ids = the tree's src, ism_exact "cast")
#   source .device/on-device.sh; bash bench/session26.sh "$OUT" [short]   # on the GPU,
#   carrying .device .v_h .v_s8 .v_s32 .v_s64 .v_m4 .v_s16 .v_ids (short: the cast's cost
#   only, .device .v_s16 .v_ids)
set -eu
out=$1
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
date -u
run() {  # tree, cases
  p=$PWD/.v_$1/src
  [ "$1" = tree ] && p=$PWD/src
  echo "== $1"
  PYTHONPATH=$p:$PYTHONPATH python3 bench/experiments/proxy_cost.py "$out/pc_$1_$3" \
    --cases "$2" --frames 20 2>&1 | grep "^|"
}
main="atrium default,lowpoly all 64,cornell default,shelf default"
if [ "${2:-}" = short ]; then  # the cast's cost only
  for t in s16 ids tree s16 ids; do run $t "atrium default,cornell default,shelf default" s; done
  exit 0
fi
for t in s16 ids tree h; do run $t "$main" a; done
for t in s16 ids; do run $t "$main" b; done
for t in s8 s32 s64 m4 s16; do run $t "lowpoly all 64,cornell 64" c; done
