#!/usr/bin/env bash
# The ISM build's unrolled point reads (ISM_BUILD_UNROLL, ism_build.glsl) in one device run:
# BEFORE_SRC (`git archive aeafec0 src`, the loop that reads and splats one point at a time)
# against this tree (4 points read a thread before splatting) and against U1_SRC and U2_SRC
# (this tree with 1 and 2), at 65536 and 262144 points.
# bash bench/ab_unroll.sh OUT BEFORE_SRC U1_SRC U2_SRC
set -u
out=$1; before=$2; u1=$3; u2=$4
R="${RES:---width 1920 --height 1080} --vpls 1024 --indirect interleaved --visibility ism"
F=${FRAMES:-20}
C="-- --scene cornell $R -- --scene atrium $R -- --scene cornell $R --ism-points 262144"
ba() { python3 bench/before_after.py "$@" 2>&1 | grep "^|"; }
echo "## before against 4"; ba "$out/u4" "$before" --frames $F $C
echo "## before against 1"; AFTER_SRC=$u1 ba "$out/u1" "$before" --frames $F $C
echo "## before against 2"; AFTER_SRC=$u2 ba "$out/u2" "$before" --frames $F $C
