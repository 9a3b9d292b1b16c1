#!/usr/bin/env bash
# The thesis' generalisation test (Table 3.12) on Pick-Place: the whole system trained without the
# variations HOLDOUT (default the thesis' 1, 6, 11, 16) and evaluated on them. The detector is
# trained as checkpoints/cod-pick-place was (unless COD_OPTIONS, below, say otherwise), the policy (mosaic-cod-p) as checkpoints/occp-pick-place
# was (checkpoints/README.md), each step with this detector's boxes: 10 epochs from scratch on
# the clean episodes of COD_DATA_DIR, 10 more at lr 1e-3, then 8 + 8 at lr 1e-3 on the DART
# episodes POLICY_DATASET..., then its placing module refitted on the frozen backbone (about 2
# hours of training on the 2-core development machine; the first run of this script trained
# 16 epochs from scratch on the DART episodes alone, which reached nothing, seen or unseen:
# benchmarks/skills/README.md). With --holdout-variations the validation samples are those of
# the held-out variations and the trainers write their last epoch (no epoch is chosen on the
# test variations; they print every epoch's loss). Then: the detector scored on the held-out and on the seen variations
# (benchmarks/cod/run.py), the policy rolled out on both (benchmarks/skills/run.py; 10 x 3 on the
# held-out ones, 10 x 1 on the seen), and, as the control, the shipped detector and policy (trained
# on every variation) on the same held-out scenes (the seeds follow the variation and the
# rollout's number, not the run). Resumable: rerun after a kill (a finished step is skipped; the
# trainers resume their own runs; the markers are files in OUT_PREFIX-results).
#   bash benchmarks/skills/unseen_variations.sh OUT_PREFIX COD_DATA_DIR POLICY_DATASET...
# COD_OPTIONS (default "--video-pool mean", the shipped detector's) are the detector's training
# options, split at spaces, e.g. COD_OPTIONS="--video-pool max --condition split" for the
# split-conditioned one; an OUT_PREFIX keeps the options it was started with.
# e.g. bash benchmarks/skills/unseen_variations.sh runs/pp-unseen runs/cod-pick-place \
#        runs/occp-pick-place-data/ur5e-noise-0.hdf5 runs/occp-pick-place-data/ur5e-noise-1.hdf5 \
#        runs/occp-pick-place-data/panda.hdf5
set -euo pipefail
if (( $# < 3 )); then
    echo "usage: bash $0 OUT_PREFIX COD_DATA_DIR POLICY_DATASET... (HOLDOUT=1,6,11,16 by default)" >&2
    exit 2
fi
prefix=$1 cod_data=$2
shift 2
holdout=${HOLDOUT:-1,6,11,16}
read -r -a cod_options <<< "${COD_OPTIONS:---video-pool mean}"
# the indices of the held-out and of the seen variations (exit 2 for an unknown one)
ids=$(python -c "
import sys
from skills.commands import select_variations, variations
every = variations('pick-place')
try:
    held = select_variations('pick-place', sys.argv[1])
except ValueError as e:
    sys.exit(f'error: HOLDOUT: {e}')
print(','.join(str(every.index(v) + 1) for v in held), ','.join(str(i + 1) for i, v in enumerate(every) if v not in held))
" "$holdout") || exit 2
read -r holdout seen <<< "$ids"
cod=$prefix-cod placed=$prefix-occp-recipe  # (the first run's policy was $prefix-occp-place)
results=$prefix-results  # the markers of the finished steps, and the held-out variations they were made for
mkdir -p "$results"
if [[ -e "$results/holdout" && "$(cat "$results/holdout")" != "$holdout" ]]; then
    echo "error: $prefix was made holding out $(cat "$results/holdout"), not $holdout: use another OUT_PREFIX" >&2
    exit 2
fi
echo "$holdout" > "$results/holdout"
made_with=$(cat "$results/cod-options" 2>/dev/null || { [[ -e "$results/.done-cod-trained" ]] && echo "--video-pool mean"; } || true)
if [[ -n "$made_with" && "$made_with" != "${cod_options[*]}" ]]; then  # (a prefix older than COD_OPTIONS: the default)
    echo "error: $prefix's detector was trained with $made_with, not ${cod_options[*]}: use another OUT_PREFIX" >&2
    exit 2
fi
echo "${cod_options[*]}" > "$results/cod-options"
step() {  # NAME COMMAND...: run COMMAND unless its marker exists, then create it
    local marker=$results/.done-$1
    shift
    [[ -e "$marker" ]] && return
    "$@"
    touch "$marker"
}
step cod-trained tamp train-cod --env pick-place --data "$cod_data/ur5e.hdf5" "$cod_data/panda.hdf5" \
    --holdout-variations "$holdout" --out "$cod" --epochs 10 --agent-frames 8 --cache runs/cod-frames \
    "${cod_options[@]}" --render-workers 2
score_cod() {  # MODEL VARIATIONS
    step "cod-scored-$(basename "$1")-${2//,/-}" python benchmarks/cod/run.py --model "$1" --env pick-place \
        --episodes 60 --scenes 0 --seed 2 --variations "$2"
}
score_cod "$cod" "$holdout"
score_cod "$cod" "$seen"
score_cod checkpoints/cod-pick-place "$holdout"
policy_args=(--variant mosaic-cod-p --env pick-place --cod "$cod" --holdout-variations "$holdout" --render-workers 2)
clean=(--data "$cod_data/ur5e.hdf5" "$cod_data/panda.hdf5") dart=(--data "$@")
step policy-1-clean tamp train-policy "${policy_args[@]}" "${clean[@]}" --epochs 10 --out "$prefix-occp-clean"
step policy-2-clean tamp train-policy "${policy_args[@]}" "${clean[@]}" --init-from "$prefix-occp-clean" \
    --lr 1e-3 --epochs 10 --out "$prefix-occp-clean2"
step policy-3-dart tamp train-policy "${policy_args[@]}" "${dart[@]}" --init-from "$prefix-occp-clean2" \
    --lr 1e-3 --epochs 8 --out "$prefix-occp-dart"
step policy-4-dart tamp train-policy "${policy_args[@]}" "${dart[@]}" --init-from "$prefix-occp-dart" \
    --lr 1e-3 --epochs 8 --out "$prefix-occp-dart2"
step policy-5-placing tamp train-policy "${policy_args[@]}" "${dart[@]}" --init-from "$prefix-occp-dart2" \
    --modules place --epochs 40 --lr 1e-3 --batch-demos 16 --out "$placed"
rollouts() {  # POLICY VARIATIONS REPEATS
    step "rollouts-$(basename "$1")-${2//,/-}" python benchmarks/skills/run.py --policy "$1" --env pick-place \
        --variations "$2" --episodes 10 --repeats "$3" --workers 2
}
rollouts "$placed" "$holdout" 3
rollouts "$placed" "$seen" 1
rollouts checkpoints/occp-pick-place "$holdout" 3
