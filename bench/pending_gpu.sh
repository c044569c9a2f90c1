#!/usr/bin/env bash
# What the fourteenth and fifteenth sessions left untimed on a GPU, in one device run (an
# estimated 2-4 minutes; run on 2026-12-24, docs/benchmarks.md, sixteenth session): this tree against BEFORE_SRC
# (`git archive aff5ce3 src`: before the ISM build's
# per-thread map origin, the near fields' tap walk and the demodulated glossy gather), and
# `--ism-quality fine` at 32² maps (its lookup since then: 4% + 2; docs/validation.md) beside
# the 64² default. The fifteenth session added the ISM pool in 8 bytes a point (ism_packed.glsl,
# measured slower and reverted in aeafec0, so PACK_BEFORE now compares like with like):
# with PACK_BEFORE (`git archive 028c40b src`, the tree just before it) its before/after, and
# the build's cost at 65536, 131072 and 262144 points (docs/validation.md: at 32², 262144
# points and the plane test at small biases meet issue 11's map targets).
#   mkdir -p .before && git archive aff5ce3 src | tar -x -C .before
#   mkdir -p .before2 && git archive 028c40b src | tar -x -C .before2
#   PACK_BEFORE=.before2/src bash bench/pending_gpu.sh OUT_DIR .before/src
# RES="--width 64 --height 48" for a dry run on a CPU.
set -u
out=$1; before=$2
mkdir -p "$out"
R="${RES:---width 1920 --height 1080} --vpls 1024 --indirect interleaved"
python3 bench/before_after.py "$out/ba" "$before" --frames ${FRAMES:-20} \
  -- --scene cornell $R -- --scene cornell $R --visibility ism \
  -- --scene cornell $R --visibility ism --ism-quality fine \
  -- --scene atrium $R --visibility ism -- --scene glossyroom $R --glossy on \
  -- --scene glossyroom $R --glossy on --visibility ism 2>&1 | grep "^|"
# One `rsmgi bench` run with ISM at $R and the arguments given; prints LABEL and its ISM,
# indirect and frame times.
bench_ism() {
  local label=$1 json=$2; shift 2
  python3 -m rsmgi bench $R --visibility ism --frames ${FRAMES:-20} --json "$json" "$@" \
    > /dev/null &&
    python3 -c "import json,sys; d=json.load(open(sys.argv[1])); p=d['passes_ms']
print(sys.argv[2], 'ism', round(p['ism']['median'], 3), 'indirect',
      round(p['indirect']['median'], 3), 'frame', d.get('frame_gpu_ms'))" "$json" "$label"
}
for size in 64 32; do
  bench_ism "fine at $size maps:" "$out/fine-$size.json" --scene cornell --ism-quality fine \
    --ism-size $size
done
if [ -n "${PACK_BEFORE:-}" ]; then
  python3 bench/before_after.py "$out/pack" "$PACK_BEFORE" --frames ${FRAMES:-20} \
    -- --scene cornell $R --visibility ism -- --scene atrium $R --visibility ism 2>&1 | grep "^|"
fi
for scene in cornell atrium; do
  for points in 65536 131072 262144; do
    bench_ism "$scene $points points:" "$out/points-$scene-$points.json" --scene $scene \
      --ism-points $points
  done
done
