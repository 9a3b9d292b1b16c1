#!/usr/bin/env bash
# The thesis' baselines (Tables 3.6 / 3.9) trained by the shipped occp-pick-place's own recipe
# (checkpoints/README.md): the same data, epochs and learning rates (today's code), so that a
# baseline differs from OCCP in its network and its boxes: 10 epochs at the default learning rate
# and 10 at 1e-3 on the clean episodes (CLEAN: benchmarks/cod/collect_pick_place.sh's folder), then
# two runs of 8 epochs at 1e-3 on the DART episodes (DART: benchmarks/skills/collect_pick_place.sh's
# folder), each from the previous weights, no auxiliary losses; then 16 x 10 x 1 rollouts
# (benchmarks/skills/run.py). OCCP's last step refits its placing module alone on the frozen
# backbone (40 epochs, 16 demonstrations a batch): its counterpart here refits the variant's modules
# the same way (OUT_PREFIX-VARIANT-refit; a one-module variant's only module, so reaching too),
# rolled out too. About 2.5 hours a variant on the 2-core development machine, so the script
# resumes: rerun it after a kill or in a later session (a finished step is skipped; train-policy
# resumes its own runs). A step's marker does not record its arguments: give other data a new
# OUT_PREFIX. DETECTOR feeds the variants that take the detector's boxes (mosaic-ctod-p: the CTOD).
#   VARIANTS="mosaic-ctod-p" bash benchmarks/skills/occp_recipe_baselines.sh DETECTOR OUT_PREFIX CLEAN DART
set -euo pipefail
usage="usage: bash benchmarks/skills/occp_recipe_baselines.sh DETECTOR OUT_PREFIX CLEAN DART"
detector_dir=${1:?$usage} prefix=${2:?$usage} clean=${3:?$usage} dart=${4:?$usage}
clean_data=("$clean/ur5e.hdf5" "$clean/panda.hdf5")
dart_data=("$dart/ur5e-noise-0.hdf5" "$dart/ur5e-noise-1.hdf5" "$dart/panda.hdf5")

train_step() {  # OUT INIT_FROM(or -) LR(or -) EPOCHS DATASET... [TRAIN-POLICY OPTION...]
    local out=$1 init=$2 lr=$3 epochs=$4
    shift 4
    [[ -e "$out/.recipe-step-trained" ]] && return
    local extra=()
    [[ $init == - ]] || extra+=(--init-from "$init")
    [[ $lr == - ]] || extra+=(--lr "$lr")
    tamp train-policy --variant "$variant" --env pick-place --data "$@" ${detector[@]+"${detector[@]}"} \
        ${extra[@]+"${extra[@]}"} --epochs "$epochs" --render-workers 2 --out "$out"
    touch "$out/.recipe-step-trained"
}

evaluate() {  # POLICY
    [[ -e "$1/.baseline-evaluated" ]] && return
    python benchmarks/skills/run.py --policy "$1" --env pick-place --episodes 10 --repeats 1 --workers 2
    touch "$1/.baseline-evaluated"
}

for variant in ${VARIANTS:-mosaic-p mosaic-ctod-p mosaic-cod-gt-bb-p}; do
    out="$prefix-$variant"
    detector=()
    [[ $variant == mosaic || $variant == mosaic-p || $variant == *-gt-bb* ]] || detector=(--cod "$detector_dir")
    train_step "$out-clean1" - - 10 "${clean_data[@]}"
    train_step "$out-clean2" "$out-clean1" 1e-3 10 "${clean_data[@]}"
    train_step "$out-dart1" "$out-clean2" 1e-3 8 "${dart_data[@]}"
    train_step "$out" "$out-dart1" 1e-3 8 "${dart_data[@]}"
    evaluate "$out"
    case $variant in
        mosaic-cod*) modules=place ;;
        *) modules=control ;;
    esac
    train_step "$out-refit" "$out" 1e-3 40 "${dart_data[@]}" --modules "$modules" --batch-demos 16
    evaluate "$out-refit"
done
