#!/usr/bin/env bash
# The twentieth session's second device run (docs/benchmarks.md): issue 14's costs on this
# tree, with --glossy-scale 0.5 the default: each further bounce (cornell + ISM, and
# whiteroom without, bounces 1/2/3), the glossy part (glossyroom, glossy off/on, with and
# without ISM), two rounds; and issue 13's frames beside them. Carry [".device"].
# bash bench/session20b.sh OUT
set -u
out=$1; w=/tmp/s20b; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved --frames 20"
run() {  # name, flags...
  local n=$1; shift
  python3 -m rsmgi bench $R "$@" --json "$w/$n.json" > "$w/$n.txt" 2>&1 || echo "FAILED $n"
  echo "$n | $(grep -E '^(frame GPU|bounce|ism|indirect|glossy|filter)' "$w/$n.txt" |
    awk '{print $(NF-3), $(NF-2)}' | tr '\n' ' ')"
}
{
  for round in 1 2; do
    for b in 1 2 3; do run "r$round-cornell-ism-b$b" --scene cornell --visibility ism --bounces $b; done
    for b in 1 2 3; do run "r$round-whiteroom-b$b" --scene whiteroom --bounces $b; done
    for vis in none ism; do
      run "r$round-glossy-off-$vis" --scene glossyroom --glossy off --visibility $vis
      run "r$round-glossy-on-$vis" --scene glossyroom --glossy on --visibility $vis
    done
    run "r$round-cornell" --scene cornell
    run "r$round-atrium-ism" --scene atrium --visibility ism
  done
} 2>&1 | tee "$out/exp.md"
tar -czf "$out/json.tgz" -C "$w" .
