#!/usr/bin/env bash
# For the next device run (docs/benchmarks.md, nineteenth session: it could not run then):
# the glossy part at half resolution beside the diffuse gather at full (--glossy-scale
# 0.5) against both at full (--glossy-scale 1, the default), on this tree; the glossy-off
# frames beside them for issue 14's cost. Carry [".device"]. bash bench/session19f.sh OUT
set -u
out=$1; w=/tmp/s19f; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
G="--scene glossyroom --width 1920 --height 1080 --vpls 1024 --indirect interleaved"
{
  for round in 1 2; do
    for vis in none ism; do
      for c in "--glossy off" "--glossy on --glossy-scale 1" "--glossy on --glossy-scale 0.5"; do
        n="$round-$vis-$(echo $c | tr -d ' -')"
        python3 -m rsmgi bench $G $c --visibility $vis --frames 20 > "$w/$n.txt" 2>&1 ||
          echo "FAILED $n"
        echo "$vis | $c | $(grep -E '^(frame GPU|indirect|downsample|glossy|filter|upsample|compose)' \
          "$w/$n.txt" | awk '{print $(NF-3), $(NF-2)}' | tr '\n' ' ')"
      done
    done
  done
} 2>&1 | tee "$out/exp.md"
tar -czf "$out/json.tgz" -C "$w" .
