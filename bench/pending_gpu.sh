#!/usr/bin/env bash
# What the fourteenth session left untimed on a GPU, in one device run (about 40 s on the
# H100): this tree against BEFORE_SRC (`git archive aff5ce3 src`: before the ISM build's
# per-thread map origin, the near fields' tap walk and the demodulated glossy gather), and
# `--ism-quality fine` at 32² maps (its lookup since then: 4% + 2; docs/validation.md) beside
# the 64² default.
#   mkdir -p .before && git archive aff5ce3 src | tar -x -C .before
#   bash bench/pending_gpu.sh OUT_DIR .before/src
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
for size in 64 32; do
  python3 -m rsmgi bench --scene cornell $R --visibility ism --ism-quality fine \
    --ism-size $size --frames ${FRAMES:-20} --json "$out/fine-$size.json" > /dev/null &&
    python3 -c "import json,sys; d=json.load(open(sys.argv[1])); p=d['passes_ms']
print('fine at', sys.argv[2], 'maps: ism', round(p['ism']['median'], 3), 'indirect',
      round(p['indirect']['median'], 3), 'frame', d.get('frame_gpu_ms'))" "$out/fine-$size.json" $size
done
