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
# table.md), then touches POLICY/.baseline-evaluated; skipped where that marker exists. ARM_ACTION
# (run.py's --arm-action; the mode when unset) other than the mode is passed on, and its rollouts
# get a marker of their own, .baseline-evaluated-RULE-arm, so both rules can be run on one policy.
evaluate_once() {
    local rule=${ARM_ACTION:-mode} marker=.baseline-evaluated rule_option=()
    [[ $rule == mode ]] || { marker+="-$rule-arm"; rule_option=(--arm-action "$rule"); }
    [[ -e "$1/$marker" ]] && return
    python benchmarks/skills/run.py --policy "$1" --env "$2" --episodes 10 --repeats 1 --workers 2 \
        ${rule_option[@]+"${rule_option[@]}"}
    touch "$1/$marker"
}
