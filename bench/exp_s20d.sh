set -u
out=$1
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$out/gpu.txt"
R="--width 1920 --height 1080 --vpls 1024 --indirect interleaved --frames 20"
for round in 1 2; do
  for t in .v_head .v_nf1 .v_nf2; do
    for s in "--scene cornell" "--scene cornell --visibility ism" "--scene atrium --visibility ism"; do
      PYTHONPATH=$t/src:${PYTHONPATH:-} python3 -m rsmgi bench $R $s > /tmp/x.txt 2>&1
      echo "$t | $s | $(grep -E '^(frame GPU|nearfield)' /tmp/x.txt | awk '{print $(NF-3), $(NF-2)}' | tr "\n" " ") $(grep -m1 -i error /tmp/x.txt)"
    done
  done
done | tee "$out/exp.md"
