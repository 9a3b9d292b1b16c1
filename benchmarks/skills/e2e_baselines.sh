#!/usr/bin/env bash
# The thesis' baselines (Tables 3.6 / 3.9) trained end to end, each from scratch on the same
# episodes as the shipped OCCP with the same number of whole-network epochs (30 by default; OCCP's
# shipped weights had 36: checkpoints/README.md), then 16 x 10 x 1 rollouts of each
# (benchmarks/skills/run.py): no box (mosaic-p), the detector's target box (mosaic-ctod-p), the
# simulator's boxes to a reaching and a placing module (mosaic-cod-gt-bb-p). A network and its
# rollouts take about 2 hours on the 2-core development machine, so the script is resumable: rerun
# it after a kill or in a later session (a finished step is skipped; train-policy resumes its own
# runs). VARIANTS (space-separated) picks some of them; EPOCHS sets the budget.
#   bash benchmarks/skills/e2e_baselines.sh ENV COD OUT_PREFIX DATASET...
set -euo pipefail
env=$1 cod=$2 prefix=$3
shift 3
for variant in ${VARIANTS:-mosaic-p mosaic-ctod-p mosaic-cod-gt-bb-p}; do
    out="$prefix-$variant"
    detector=()
    [[ $variant == mosaic-ctod-p ]] && detector=(--cod "$cod")
    if [[ ! -e "$out/.baseline-trained" ]]; then
        tamp train-policy --variant "$variant" --env "$env" --data "$@" "${detector[@]}" \
            --epochs "${EPOCHS:-30}" --render-workers 2 --out "$out"
        touch "$out/.baseline-trained"
    fi
    if [[ ! -e "$out/.baseline-evaluated" ]]; then
        python benchmarks/skills/run.py --policy "$out" --env "$env" --episodes 10 --repeats 1 --workers 2
        touch "$out/.baseline-evaluated"
    fi
done
