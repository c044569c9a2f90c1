#!/usr/bin/env bash
# The interleaved gather's work-group shape on the card (RSMGI_GATHER_TILE="x,y,pixels"),
# with and without ISM, the glossy gather before/after against BEFORE_SRC, and its shape
# (RSMGI_GLOSSY_TILE). The ISM lookups from a storage buffer were timed here too until
# 2026-12-22 (H100: no faster, and the copy doubled the ISM stage; removed):
#   bash bench/gather_tiles.sh OUT_DIR [BEFORE_SRC]
# Without BEFORE_SRC no before/after. The shortest run (about 2 minutes), for a device
# session with little time left: VIS=none TILES="16,16,1 16,8,2"
# bash bench/gather_tiles.sh OUT_DIR. RES="--width 64 --height 48": a dry run on a CPU.
set -u
out=$1; before=${2:-}
mkdir -p "$out"
R="${RES:---width 1920 --height 1080} --vpls 1024 --indirect interleaved --frames ${FRAMES:-10}"
G="--scene glossyroom $R --glossy on"
if [ -n "${QUICK:-}" ]; then BA=(-- $G); else BA=(-- $G -- $G --visibility ism); fi
[ -n "$before" ] && python3 bench/before_after.py "$out/ba" "$before" --frames ${FRAMES:-10} \
  "${BA[@]}" 2>&1 | grep "^|"
for tile in ${TILES:-16,16,1 16,8,2 8,8,4}; do
  for vis in ${VIS:-none ism}; do
    RSMGI_GATHER_TILE=$tile python3 -m rsmgi bench --scene cornell $R --visibility $vis \
      > "$out/tile-$tile-$vis.txt" 2>&1 || echo "FAILED: $out/tile-$tile-$vis.txt"
    echo "$tile $vis $(grep -E '^(indirect|frame GPU)' "$out/tile-$tile-$vis.txt" | tr -s ' ' | tr '\n' ' ')"
  done
done
# The glossy gather's shape (RSMGI_GLOSSY_TILE), glossyroom with glossy on; 16,8,2 is the default
for tile in ${GLOSSY_TILES:-16,16,1 16,8,2 8,8,4}; do
  for vis in ${VIS:-none ism}; do
    RSMGI_GLOSSY_TILE=$tile python3 -m rsmgi bench $G --visibility $vis \
      > "$out/glossy-$tile-$vis.txt" 2>&1 || echo "FAILED: $out/glossy-$tile-$vis.txt"
    echo "glossy $tile $vis $(grep -E '^(glossy|frame GPU)' "$out/glossy-$tile-$vis.txt" | tr -s ' ' | tr '\n' ' ')"
  done
done
