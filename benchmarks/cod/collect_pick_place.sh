#!/usr/bin/env bash
# Episode datasets for training the Pick-Place COD: agent (UR5e) and demonstrator (Panda) scripted
# episodes of the 16 variations (box i into bin j), no images (train-cod renders the frames it uses
# from the stored states). Resumable: rerun the same script after a kill.
#   bash benchmarks/cod/collect_pick_place.sh [OUT_DIR] [AGENT_PER_VARIATION] [DEMO_PER_VARIATION]
set -euo pipefail
out=${1:-runs/cod-pick-place}
agent=${2:-24}
demo=${3:-8}
mkdir -p "$out"
tamp collect --env pick-place --robot ur5e --episodes $((agent * 16)) --workers 2 --seed 300 --no-render \
    --out "$out/ur5e.hdf5"
tamp collect --env pick-place --robot panda --episodes $((demo * 16)) --workers 2 --seed 400 --no-render \
    --out "$out/panda.hdf5"
