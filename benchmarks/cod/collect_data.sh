#!/usr/bin/env bash
# Episode datasets for training the blocks COD: agent (UR5e) and demonstrator (Panda) scripted
# episodes, no images (train-cod renders the frames it uses from the stored states), on cube
# sets of 3-6 cubes that together use all 6 colours. Resumable: rerun the same script after a kill.
# SIGMA > 0 collects the agent episodes with DART noise on the executed arm actions (`tamp collect
# --action-noise`), the data of the blocks policies (benchmarks/skills/README.md).
#   bash benchmarks/cod/collect_data.sh [OUT_DIR] [AGENT_PER_VARIATION] [DEMO_PER_VARIATION] [SIGMA]
set -euo pipefail
out=${1:-runs/cod-blocks}
agent=${2:-4}
demo=${3:-2}
sigma=${4:-0}
mkdir -p "$out"
sets=(red,green,blue yellow,cyan,magenta red,blue,yellow,cyan green,yellow,magenta,red
      blue,cyan,magenta,green,red yellow,magenta,blue,green,cyan red,green,blue,yellow,cyan,magenta)
i=0
for cubes in "${sets[@]}"; do
  n=$(echo "$cubes" | tr ',' '\n' | wc -l)
  variations=$((n * (n - 1) + n))   # cube onto cube, and cube onto a free slot
  tamp collect --env blocks --robot ur5e --cubes "$cubes" --episodes $((agent * variations)) --workers 2 \
      --seed $((100 + i)) --no-render --action-noise "$sigma" --out "$out/ur5e-$i.hdf5"
  tamp collect --env blocks --robot panda --cubes "$cubes" --episodes $((demo * variations)) --workers 2 \
      --seed $((200 + i)) --no-render --out "$out/panda-$i.hdf5"
  i=$((i + 1))
done
