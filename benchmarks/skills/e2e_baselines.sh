#!/usr/bin/env bash
# The thesis' baselines (Tables 3.6 / 3.9) trained end to end: each network from scratch on the
# episodes given (those of the shipped OCCP of ENV), EPOCHS whole-network epochs (default 30;
# checkpoints/README.md gives what each shipped OCCP had), then 16 x 10 x 1 rollouts
# (benchmarks/skills/run.py). The variants: no box (mosaic-p), the detector's target box
# (mosaic-ctod-p), the simulator's boxes to a reaching and a placing module (mosaic-cod-gt-bb-p);
# VARIANTS (space-separated) picks others or some. Each trains with MOSAIC's auxiliary losses
# (AUX, default "--inverse-weight 1 --contrastive-weight 1", MOSAIC's weights; AUX="" trains
# without them, as checkpoints/mosaic-pick-place was). A network and its rollouts take about 2 hours
# on the 2-core development machine, so the script resumes: rerun it after a kill or in a later
# session (a finished step is skipped; train-policy resumes its own runs).
#   bash benchmarks/skills/e2e_baselines.sh ENV COD OUT_PREFIX DATASET...
set -euo pipefail
usage="usage: bash benchmarks/skills/e2e_baselines.sh ENV COD OUT_PREFIX DATASET..."
env=${1:?$usage} cod=${2:?$usage} prefix=${3:?$usage}
shift 3
(( $# )) || { echo "$usage" >&2; exit 2; }
source "$(dirname "${BASH_SOURCE[0]}")/baseline_steps.sh"
for variant in ${VARIANTS:-mosaic-p mosaic-ctod-p mosaic-cod-gt-bb-p}; do
    out="$prefix-$variant"
    detector_options "$variant" "$cod"
    # shellcheck disable=SC2086  # AUX is a list of options
    train_once "$out" .baseline-trained --variant "$variant" --env "$env" --data "$@" ${detector[@]+"${detector[@]}"} \
        ${AUX---inverse-weight 1 --contrastive-weight 1} --epochs "${EPOCHS:-30}" --render-workers 2
    evaluate_once "$out" "$env"
done
