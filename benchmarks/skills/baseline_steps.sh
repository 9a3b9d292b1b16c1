# Steps shared by the baseline scripts (frozen_baselines.sh, e2e_baselines.sh,
# occp_recipe_baselines.sh), sourced by them; each step is skipped where its marker file exists, so
# a script reruns after a kill from the step it stopped in (train-policy resumes its own runs).

# detector_options VARIANT DETECTOR: sets the array `detector` to what train-policy needs for
# VARIANT: `--cod DETECTOR` for the variants fed the detector's boxes, nothing for those that see
# none (mosaic, mosaic-p) or the simulator's (*-gt-bb*), for which train-policy refuses --cod: the
# rule of PolicyConfig.detector_fed (skills/policy/occp/config.py), which a test checks it against.
detector_options() {
    detector=()
    [[ $1 == mosaic || $1 == mosaic-p || $1 == *-gt-bb* ]] || detector=(--cod "$2")
}

# train_once OUT MARKER TRAIN-POLICY-OPTION...: `tamp train-policy OPTION... --out OUT`, then
# touches OUT/MARKER; skipped where that marker exists.
train_once() {
    local out=$1 marker=$2
    shift 2
    [[ -e "$out/$marker" ]] && return
    tamp train-policy "$@" --out "$out"
    touch "$out/$marker"
}

# evaluate_once POLICY ENV: the 16 x 10 x 1 rollouts of benchmarks/skills/run.py (its results/ and
# table.md), then touches POLICY/.baseline-evaluated; skipped where that marker exists.
evaluate_once() {
    [[ -e "$1/.baseline-evaluated" ]] && return
    python benchmarks/skills/run.py --policy "$1" --env "$2" --episodes 10 --repeats 1 --workers 2
    touch "$1/.baseline-evaluated"
}
