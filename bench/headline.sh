#!/usr/bin/env bash
# The issues' headline frames on this tree, one `rsmgi bench` each (docs/benchmarks.md):
# cornell, cornell + ISM, atrium + ISM, glossyroom glossy off / on (± ISM), at full and
# half resolution. bash bench/headline.sh OUT
set -u
out=$1; mkdir -p "$out"
# The card's ceilings in the same run (issue 13): copy ../shared/device/gl_ceilings.py into
# .device first, or name it with CEILINGS.
ceilings=${CEILINGS:-.device/gl_ceilings.py}
if [ -f "$ceilings" ]; then timeout 120 python3 "$ceilings" | tail -1 | tee "$out/ceilings.json"; fi
R="${RES:---width 1920 --height 1080} --vpls 1024 --indirect interleaved"
n=0
for scale in 1 0.5; do
  for c in "cornell" "cornell --visibility ism" "atrium --visibility ism" \
           "glossyroom --glossy off" "glossyroom --glossy on" \
           "glossyroom --glossy off --visibility ism" "glossyroom --glossy on --visibility ism"; do
    n=$((n + 1))
    python3 -m rsmgi bench --scene $c $R --indirect-scale $scale --frames ${FRAMES:-20} \
      --json "$out/$n.json" > /dev/null &&
      python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print('|', sys.argv[2], '|', sys.argv[3], '|', round((d['frame_gpu_ms'] or {'median': d['passes_sum_ms']})['median'], 3), '|', ' '.join(f'{k} {v[\"median\"]:.3f}' for k, v in d['passes_ms'].items()), '|', d['gpu'], '|')" "$out/$n.json" "$c" "$scale"
  done
done
