#!/usr/bin/env bash
# Episode datasets for training the Pick-Place policies: agent (UR5e) scripted episodes collected with
# the executed arm actions perturbed (DART noise, `tamp collect --action-noise`; the labels stay the
# expert's), in two halves so that train-policy --render-workers 2 renders them side by side, and
# demonstrator (Panda) episodes, no images (train-policy renders the frames it uses from the stored
# states). Resumable: rerun the same script after a kill.
#   bash benchmarks/skills/collect_pick_place.sh [OUT_DIR] [AGENT_PER_VARIATION] [DEMO_PER_VARIATION] [SIGMA]
set -euo pipefail
out=${1:-runs/occp-pick-place-data}
agent=${2:-32}
demo=${3:-8}
sigma=${4:-0.2}
mkdir -p "$out"
for half in 0 1; do
    tamp collect --env pick-place --robot ur5e --episodes $((agent * 8)) --workers 2 --seed $((500 + half)) \
        --no-render --action-noise "$sigma" --out "$out/ur5e-noise-$half.hdf5"
done
tamp collect --env pick-place --robot panda --episodes $((demo * 16)) --workers 2 --seed 400 --no-render \
    --out "$out/panda.hdf5"
