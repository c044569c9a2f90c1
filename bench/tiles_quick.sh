#!/usr/bin/env bash
# The shortest run of gather_tiles.sh's questions, for a device session with little time
# left: the glossy gather's shapes, the ISM lookups from a buffer or the texture, the
# diffuse gather's shapes, each once on `glossyroom` / `cornell` (1080p, 1024 VPLs):
#   bash bench/tiles_quick.sh OUT_DIR      (RES="--width 64 --height 48": a dry run on a CPU)
set -u
out=$1
mkdir -p "$out"
R="${RES:---width 1920 --height 1080} --vpls 1024 --indirect interleaved --frames ${FRAMES:-10}"
run() {  # NAME ENV FLAGS...: one rsmgi bench, its pass lines
  local name=$1 env=$2; shift 2
  env $env python3 -m rsmgi bench $R "$@" > "$out/$name.txt" 2>&1 || echo "FAILED: $name"
  echo "$name $(grep -E '^(ism|indirect|glossy|filter|frame GPU)' "$out/$name.txt" | tr -s ' ' | tr '\n' ' ')"
}
for tile in 16,16,1 16,8,2 8,8,4; do
  run "glossy-$tile" "RSMGI_GLOSSY_TILE=$tile" --scene glossyroom --glossy on
done
for lookup in texture buffer; do
  run "lookup-$lookup" "RSMGI_ISM_LOOKUP=$lookup" --scene cornell --visibility ism
done
for tile in 16,16,1 16,8,2; do
  run "tile-$tile" "RSMGI_GATHER_TILE=$tile" --scene cornell
done
