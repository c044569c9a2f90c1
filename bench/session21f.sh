#!/usr/bin/env bash
# The twenty-first session's last device run (docs/benchmarks.md): the headline frames on
# this tree (bench/headline.sh, with the card's ceilings), the ISM frames against .v_head
# (a7e8415: points only), and the ISM build over --ism-triangles on atrium and cornell.
# Carry [".device", ".v_head"]. bash bench/session21f.sh OUT
set -u
out=$1; w=/tmp/s21f; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
bash bench/headline.sh "$w/headline" 2>&1 | tee "$out/headline.md"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved --visibility ism"
python3 bench/before_after.py "$w/ba" .v_head/src --frames 20 \
  -- --scene cornell $R -- --scene atrium $R -- --scene shelf $R -- --scene room $R \
  -- --scene corridor $R \
  2>&1 | grep "^|\|Error\|error" | tail -n 12 | tee "$out/before_after.md"
{
  for c in "atrium 0" "atrium 256" "atrium 1024" "atrium 2048" "atrium 4096" "cornell 0" \
           "cornell 1024"; do
    set -- $c
    n="$1-$2"
    python3 -m rsmgi bench --scene $1 $R --ism-triangles $2 \
      --frames 20 --json "$w/$n.json" > "$w/$n.txt" 2>&1 || echo "FAILED $n"
    echo "| $1 | $2 | $(grep -E '^(frame GPU|ism|indirect)' "$w/$n.txt" \
      | awk '{if ($1=="frame") print "frame", $3; else print $1, $2}' | tr '\n' ' ') |"
  done
} 2>&1 | tee "$out/sweep.md"
tar -czf "$out/json.tgz" -C "$w" .
