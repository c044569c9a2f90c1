#!/usr/bin/env bash
# The GPU figures that docs/benchmarks.md still lacks, in one device run:
#   bash bench/frame_costs.sh OUT_DIR BEFORE_SRC
# (BEFORE_SRC: `git archive REV src` of the tree to compare with, unpacked.)
set -u
out=$1; before=$2
mkdir -p "$out"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader > "$out/gpu.txt" 2>/dev/null
RES=${RES:---width 1920 --height 1080}
R="$RES --vpls ${VPLS:-1024}"  # RES, VPLS: a dry run on a CPU
B="--scene cornell $R"
bench() {  # NAME FLAGS...: one rsmgi bench run of this tree, JSON in OUT
  local name=$1; shift
  python3 -m rsmgi bench "$@" --frames ${FRAMES:-10} --json "$out/$name.json" > "$out/$name.txt" 2>&1
  echo "== $name"; grep -E "^(ism|gbuffer|rsm|compact|bounce|nearfield|vpls|indirect|filter|glossy|direct|frame|CPU submit|GPU pad)" "$out/$name.txt"
}
# The figures the open issues still lack, first (a run cut short keeps them):
# Which EGL device is which GPU, every way (the batch's Ray mapping), and that mapping
{ python3 bench/egl_devices.py; CUDA_VISIBLE_DEVICES=0 python3 -c "from rsmgi.batch import egl_device_of_ray_gpu
print('a Ray actor given GPU 0 takes EGL device', egl_device_of_ray_gpu(0))"; } > "$out/pci.txt" 2>&1
cat "$out/pci.txt"
# BEFORE_SRC against this tree, alternating on the same card (the glossy gather's rewrite)
G="--scene glossyroom $R --indirect interleaved --glossy on"
python3 bench/before_after.py "$out/ba" "$before" --frames ${FRAMES:-10} \
  -- $G -- $G --visibility ism -- $B --indirect interleaved --visibility ism 2>&1 | tail -6
bench cornell-ism-b1 $B --indirect interleaved --visibility ism
bench cornell-ism-fine $B --indirect interleaved --visibility ism --ism-quality fine
# STAGED=DIR: an experiment's src, timed beside cornell-ism-b1 and cornell-ism-fine (same
# run, same card); bench/experiments/README.md lists them
[ -n "${STAGED:-}" ] && ( export PYTHONPATH="$STAGED:${PYTHONPATH:-}"
  bench cornell-ism-staged $B --indirect interleaved --visibility ism
  bench cornell-ism-fine-staged $B --indirect interleaved --visibility ism --ism-quality fine )
bench cornell-b1 $B --indirect interleaved
bench cornell-ism-b2 $B --indirect interleaved --visibility ism --bounces 2
bench glossyroom-on $R --scene glossyroom --indirect interleaved --glossy on
bench glossyroom-off $R --scene glossyroom --indirect interleaved --glossy off
python3 bench/viewer.py "$out/viewer.json" --size ${SIZE:-1920x1080} --frames 60 --panel on \
  --scene cornell --vpls ${VPLS:-1024} --indirect interleaved 2>&1 | tail -9
bench atrium-compute-ism $R --scene atrium --indirect interleaved --visibility ism --raster compute
[ -n "${QUICK:-}" ] && exit 0  # QUICK=1: the open issues' figures alone, about two minutes
# fine's maps with half its points: what the build costs with map size and with points
bench cornell-ism-fine-half $B --indirect interleaved --visibility ism --ism-quality fine --ism-points 131072
bench cornell-nf-screen $B --indirect interleaved --near-field screen  # the default until 2026-12-21
bench cornell-ism-nf-screen $B --indirect interleaved --visibility ism --near-field screen
bench atrium-nf-screen $R --scene atrium --indirect interleaved --visibility ism --near-field screen
python3 bench/batch_scaling.py "$out/bs" --executors local --workers 1,2,4 --frames 48 \
  --size ${SIZE:-1920x1080} --vpls ${VPLS:-1024} 2>&1 | grep "^|"
bench cornell-ism-b3 $B --indirect interleaved --visibility ism --bounces 3
bench whiteroom-b1 $R --scene whiteroom --indirect interleaved
bench whiteroom-b2 $R --scene whiteroom --indirect interleaved --bounces 2
bench glossyroom-ism-on $R --scene glossyroom --indirect interleaved --visibility ism --glossy on
bench glossyroom-ism-off $R --scene glossyroom --indirect interleaved --visibility ism --glossy off
bench cornell-full $B --indirect interleaved --gbuffer full
bench cornell-compact-on $B --indirect interleaved --compact on
bench cornell-compact-off $B --indirect interleaved --compact off
python3 -m rsmgi info --measure > "$out/info.txt" 2>&1; tail -3 "$out/info.txt"
python3 bench/raster_check.py "$out/raster_check.json" $RES 2>&1 | tail -4
bench cornell-vis $B --indirect interleaved --gbuffer visibility --raster hw
bench cornell-vis-ism $B --indirect interleaved --gbuffer visibility --raster hw --visibility ism
bench cornell-compute $B --indirect interleaved --gbuffer visibility --raster compute
bench cornell-compute-ism $B --indirect interleaved --raster compute --visibility ism
[ -z "${ESSENTIAL:-}" ] && bench atrium-ism $R --scene atrium --indirect interleaved --visibility ism
[ -z "${ESSENTIAL:-}" ] && bench atrium-ism-fine $R --scene atrium --indirect interleaved --visibility ism --ism-quality fine
bench atrium-vis-ism $R --scene atrium --indirect interleaved --visibility ism --gbuffer visibility --raster hw
timeout 60 python3 .device/gl_ceilings.py > "$out/ceilings.txt" 2>&1; tail -15 "$out/ceilings.txt"
