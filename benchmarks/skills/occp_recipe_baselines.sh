#!/usr/bin/env bash
# The thesis' baselines (Tables 3.6 / 3.9) trained by the shipped OCCP's own recipe of ENV
# (checkpoints/README.md): the same data, epochs and learning rates (today's code), so that a
# baseline differs from OCCP in its network and its boxes; no auxiliary losses. Each step starts
# from the previous one's weights.
#   pick-place (occp-pick-place): 10 epochs at the default learning rate and 10 at 1e-3 on the clean
#     episodes (CLEAN: benchmarks/cod/collect_pick_place.sh's folder), then twice 8 epochs at 1e-3
#     on the DART episodes (DART: benchmarks/skills/collect_pick_place.sh's folder).
#   blocks (occp-blocks): from the variant's pick-place policy by this script (PICK_PLACE_PREFIX:
#     that run's OUT_PREFIX; its four steps before the refit, the weights occp-blocks started from:
#     occp-pick-place before its placing refit, commit 6b8a602), twice 8 epochs at 1e-3 on the
#     blocks episodes (DATA: benchmarks/cod/collect_data.sh's folder with DART noise, its
#     ur5e-*.hdf5 and panda-*.hdf5).
# Then 16 x 10 x 1 rollouts (benchmarks/skills/run.py, OUT_PREFIX-VARIANT). OCCP's refit step refits
# its placing module alone on the frozen backbone (40 epochs, 16 demonstrations a batch; on blocks
# on held place boxes, the placing samples whose box is not the expert's place left out): its
# counterpart here refits the variant's modules the same way (OUT_PREFIX-VARIANT-refit; a one-module
# variant's only module, so reaching too; held boxes for mosaic-cod-p alone, the one variant fed the
# detector's place box; OCCP-blocks refitted twice, first on the per-frame boxes of a newer
# detector, then on held boxes: here once, on today's detector), rolled out too. About 2.5 hours a
# variant on pick-place, about 2 on blocks (estimated from OCCP-blocks' steps), on the 2-core
# development machine, so the script resumes: rerun it after a kill or in a later session (a
# finished step is skipped; train-policy resumes its own runs). A step's marker does not record its
# arguments: give other data a new OUT_PREFIX. DETECTOR feeds the variants that take the detector's
# boxes (mosaic-ctod-p: the CTOD of ENV). NETWORK_OPTS: train-policy options of the new network of
# the pick-place recipe's first step (e.g. --demo-in-control); every later step, blocks' too, starts
# from its weights and keeps its architecture. ARM_ACTION: run.py's --arm-action for the rollouts
# (the mode when unset; baseline_steps.sh's evaluate_once).
#   VARIANTS="mosaic-ctod-p" bash benchmarks/skills/occp_recipe_baselines.sh pick-place DETECTOR OUT_PREFIX CLEAN DART
#   VARIANTS="mosaic-ctod-p" bash benchmarks/skills/occp_recipe_baselines.sh blocks DETECTOR OUT_PREFIX PICK_PLACE_PREFIX DATA
set -euo pipefail
usage="usage: bash benchmarks/skills/occp_recipe_baselines.sh pick-place DETECTOR OUT_PREFIX CLEAN DART
       bash benchmarks/skills/occp_recipe_baselines.sh blocks DETECTOR OUT_PREFIX PICK_PLACE_PREFIX DATA"
(( $# == 5 )) && [[ $1 == pick-place || $1 == blocks ]] || { echo "$usage" >&2; exit 2; }
env=$1 detector_dir=$2 prefix=$3
read -ra network_opts <<< "${NETWORK_OPTS:-}"
source "$(dirname "${BASH_SOURCE[0]}")/baseline_steps.sh"
if [[ $env == pick-place ]]; then
    clean_data=("$4/ur5e.hdf5" "$4/panda.hdf5")
    data=("$5/ur5e-noise-0.hdf5" "$5/ur5e-noise-1.hdf5" "$5/panda.hdf5")
else
    pick_place_prefix=$4
    data=("$5"/ur5e-*.hdf5 "$5"/panda-*.hdf5)
    [[ -e ${data[0]} && -e ${data[-1]} ]] || { echo "$5: no ur5e-*.hdf5 or no panda-*.hdf5 in it" >&2; exit 2; }
fi

step() {  # OUT INIT_FROM(or -) LR(or -) EPOCHS DATASET... [TRAIN-POLICY OPTION...]
    local out=$1 init=$2 lr=$3 epochs=$4
    shift 4
    local extra=()
    [[ $init == - ]] || extra+=(--init-from "$init")
    [[ $lr == - ]] || extra+=(--lr "$lr")
    train_once "$out" .recipe-step-trained --variant "$variant" --env "$env" --data "$@" \
        ${detector[@]+"${detector[@]}"} ${extra[@]+"${extra[@]}"} --epochs "$epochs" --render-workers 2
}

for variant in ${VARIANTS:-mosaic-p mosaic-ctod-p mosaic-cod-gt-bb-p}; do
    out="$prefix-$variant"
    detector_options "$variant" "$detector_dir"
    if [[ $env == pick-place ]]; then
        step "$out-clean1" - - 10 "${clean_data[@]}" ${network_opts[@]+"${network_opts[@]}"}
        step "$out-clean2" "$out-clean1" 1e-3 10 "${clean_data[@]}"
        step "$out-dart1" "$out-clean2" 1e-3 8 "${data[@]}"
        step "$out" "$out-dart1" 1e-3 8 "${data[@]}"
    else
        step "$out-1" "$pick_place_prefix-$variant" 1e-3 8 "${data[@]}"
        step "$out" "$out-1" 1e-3 8 "${data[@]}"
    fi
    evaluate_once "$out" "$env"
    case $variant in
        mosaic-cod*) refit=(--modules place) ;;
        *) refit=(--modules control) ;;
    esac
    if [[ $env == blocks && ${#detector[@]} -gt 0 && $variant == mosaic-cod* ]]; then
        refit+=(--place-box held --only-boxed-places)
    fi
    step "$out-refit" "$out" 1e-3 40 "${data[@]}" "${refit[@]}" --batch-demos 16
    evaluate_once "$out-refit" "$env"
done
