#!/usr/bin/env bash
# The four variants of the thesis' comparison (Tables 3.6 / 3.9) on the same visual features: the
# frozen backbone of a trained policy, fresh control modules for each variant (train-policy
# --backbone-from --modules), 40 epochs on the same episodes, then 16 x 10 x 1 rollouts of each
# (benchmarks/skills/run.py). The rows differ in what the control modules are fed: no box
# (mosaic), the detector's target box (mosaic-ctod), the detector's target and place boxes to a
# reaching and a placing module (mosaic-cod; its grasp-phase samples train both modules, as for
# every mosaic-cod policy), the simulator's boxes (mosaic-cod-gt-bb). Resumable: rerun after a
# kill (a finished step is skipped; train-policy resumes its own runs). Extra train-policy
# options for mosaic-cod-p alone (e.g. the blocks policy's "--place-box held
# --only-boxed-places", which also leaves out some of its placing samples) go in COD_ARGS.
#   bash benchmarks/skills/frozen_baselines.sh ENV BACKBONE COD OUT_PREFIX DATASET...
set -euo pipefail
env=$1 backbone=$2 cod=$3 prefix=$4
shift 4
common=(--env "$env" --data "$@" --backbone-from "$backbone" --epochs 40 --lr 1e-3 --batch-demos 16
        --render-workers 2)
source "$(dirname "${BASH_SOURCE[0]}")/baseline_steps.sh"
train() {  # VARIANT MODULES [DETECTOR OPTIONS...]
    local variant=$1 modules=$2
    shift 2
    train_once "$prefix-$variant" .baseline-trained --variant "$variant" --modules "$modules" "${common[@]}" "$@"
}
# shellcheck disable=SC2086  # COD_ARGS is a list of options
train mosaic-cod-p reach,place --cod "$cod" ${COD_ARGS:-}
train mosaic-cod-gt-bb-p reach,place
train mosaic-ctod-p control --cod "$cod"
train mosaic-p control
for variant in mosaic-cod-p mosaic-cod-gt-bb-p mosaic-ctod-p mosaic-p; do
    evaluate_once "$prefix-$variant" "$env"
done
