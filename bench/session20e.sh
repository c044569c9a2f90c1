#!/usr/bin/env bash
# The twentieth session's last device run (docs/scaling.md, issue 16 on one GPU): issue 16's
# job (atrium, 1920x1080, 1024 VPLs, interleaved + ISM, 200 frames, PNG) with one worker,
# by the Ray executor and the local one, each frame's card (GL renderer, EGL device, PCI bus
# id) from the manifest. Pack Ray first: bash bench/pack_ray_for_device.sh; carry
# [".device", ".rayd"] and start the command with `source .device/on-device.sh;` (it sets
# PYTHONPATH). FRAMES=50 first: 200 did not finish in 192 s (docs/scaling.md). Its log and
# scaling.json (rewritten after each run) land under OUT as they come.
# bash bench/session20e.sh OUT
set -u
out=$1; w=/tmp/s20e; mkdir -p "$out" "$w"
nvidia-smi --query-gpu=name,driver_version,pci.bus_id --format=csv,noheader | tee "$out/gpu.txt"
nproc | tee -a "$out/gpu.txt"; date -u | tee -a "$out/gpu.txt"
python3 -m pip install -q --no-index --no-deps --no-compile --target /tmp/site .rayd/whl/*.whl
export PYTHONPATH=$PYTHONPATH:/tmp/site
python3 bench/batch_scaling.py "$w" --frames ${FRAMES:-200} --size 1920x1080 --vpls 1024 \
  --scene atrium --visibility ism --workers 1 --executors ray,local --json "$out/scaling.json" \
  2>&1 | tee "$out/log.txt" | grep '^|'
head -n 3 "$w/ray-1/manifest.jsonl" > "$out/manifest_head.jsonl" 2>/dev/null
date -u | tee -a "$out/gpu.txt"
