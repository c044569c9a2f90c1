#!/usr/bin/env bash
# The sixteenth session's before/afters in one device run (docs/benchmarks.md):
#   A. the frame's fewer bytes (the indirect view on demand, the near field and the
#      interleave filter in half floats) against HEAD_SRC (`git archive <rev> src`);
#   B. the near fields' tap walk (ec8e86a) against NOWALK_SRC (this tree with it reverted);
#   C. the 8-byte ISM pool against PACK_BEFORE (`git archive 028c40b src`) at more points;
#   D. the splats' fewer instructions (one inversesqrt, cos by its series) against FMT_SRC
#      (`git archive cfe095b src`, the tree of A).
# bash bench/ab_session16.sh OUT HEAD_SRC NOWALK_SRC PACK_BEFORE FMT_SRC
set -u
out=$1; head=$2; nowalk=$3; pack=$4; fmt=$5
R="${RES:---width 1920 --height 1080} --vpls 1024"
I="$R --indirect interleaved"
F=${FRAMES:-20}
ba() { python3 bench/before_after.py "$@" 2>&1 | grep "^|"; }
echo "## A: fewer bytes"
AFTER_SRC=$fmt ba "$out/a" "$head" --frames $F -- --scene cornell $I -- --scene cornell $I --visibility ism \
  -- --scene atrium $I --visibility ism -- --scene glossyroom $I --glossy on \
  -- --scene cornell $R -- --scene cornell $I --indirect-scale 0.5
echo "## B: tap walk (before = without it), twice"
for n in 1 2; do
  ba "$out/b$n" "$nowalk" --frames $F -- --scene cornell $I -- --scene atrium $I --visibility ism
done
echo "## C: 8-byte pool (before = 32 bytes)"
AFTER_SRC=$head ba "$out/c" "$pack" --frames $F -- --scene cornell $I --visibility ism \
  --ism-points 262144 -- --scene cornell $I --visibility ism --ism-points 1048576 --ism-size 32
echo "## D: splat instructions"
ba "$out/d" "$fmt" --frames $F -- --scene cornell $I --visibility ism \
  -- --scene atrium $I --visibility ism -- --scene cornell $I --visibility ism --ism-quality fine
echo "## E: this tree, the glossy cost's other rows"
for extra in "--glossy off" "--glossy off --visibility ism" "--glossy on --visibility ism"; do
  python3 -m rsmgi bench --scene glossyroom $I $extra --frames $F --json "$out/e.json" >/dev/null &&
    python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print('glossyroom', sys.argv[2], d['frame_gpu_ms']['median'], {k: round(v['median'], 3) for k, v in d['passes_ms'].items()})" "$out/e.json" "$extra"
done
