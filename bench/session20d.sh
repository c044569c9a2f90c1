#!/usr/bin/env bash
# The twentieth session's last device run (docs/benchmarks.md): the headline frames with the
# card's ceilings (bench/headline.sh), then rsmgi against Mitsuba 3 cuda_ad_rgb on the same
# card (bench/versus_mitsuba.py; pack it first with ../shared/device/prepare_mitsuba_cuda.sh).
# Carry [".device", ".mi"]. bash bench/session20d.sh OUT
set -u
out=$1; w=/tmp/s20d; mkdir -p "$out" "$w/headline" "$w/vm"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
date -u | tee -a "$out/gpu.txt"
bash bench/headline.sh "$w/headline" 2>&1 | tee "$out/headline.md"
tar -C /tmp -xJf .mi/mi.tar.xz
export PYTHONPATH=$PYTHONPATH:/tmp/mi-site RSMGI_MITSUBA_VARIANT=cuda_ad_rgb
python3 bench/versus_mitsuba.py "$w/vm" 2>&1 | tee "$out/versus_mitsuba.txt" | tail -n 30
cp "$w/vm/versus_mitsuba.json" "$out/" 2>/dev/null
date -u | tee -a "$out/gpu.txt"
tar -czf "$out/raw.tgz" -C "$w" .
