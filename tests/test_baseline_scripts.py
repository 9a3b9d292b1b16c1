"""The baseline scripts of benchmarks/skills/ run the steps their headers and checkpoints/README.md
give (variants, init chain, epochs, learning rates, detector options), and a rerun after they
finished runs none again. `tamp` and `python` are replaced on PATH by stand-ins that print their
command line (and make `--out`), so nothing trains."""
import os
import subprocess
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parent.parent / "benchmarks" / "skills"
STAND_IN = '#!/usr/bin/env bash\necho "{name} $*"\nwhile (( $# )); do [[ $1 == --out ]] && mkdir -p "$2"; shift; done\n'
EVAL = "python benchmarks/skills/run.py --policy {} --env {} --episodes 10 --repeats 1 --workers 2"


def run_script(tmp_path, script, *args, variants=None, **settings):
    """Runs SCRIPT with ARGS in tmp_path, VARIANTS and `settings` in its environment (none of the
    scripts' settings inherited from the caller's); returns its printed commands."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir(exist_ok=True)
    for name in ("tamp", "python"):
        (bin_dir / name).write_text(STAND_IN.format(name=name))
        (bin_dir / name).chmod(0o755)
    settings_read = ("VARIANTS", "NETWORK_OPTS", "ARM_ACTION", "AUX", "EPOCHS")
    env = {k: v for k, v in os.environ.items() if k not in settings_read}
    env["PATH"] = f"{bin_dir}:{os.environ['PATH']}"
    if variants is not None:
        env["VARIANTS"] = variants
    env.update(settings)
    done = subprocess.run(["bash", str(SCRIPTS / script), *args], capture_output=True, text=True,
                          cwd=tmp_path, env=env, timeout=60)
    assert done.returncode == 0, done.stderr
    return done.stdout.splitlines()


def train(variant, env, data, *options, out):
    return " ".join(["tamp train-policy --variant", variant, "--env", env, "--data", *data, *options,
                     "--render-workers 2 --out", out])


def test_the_pick_place_recipe_is_occp_pick_places_steps_then_a_refit_and_a_rerun_does_nothing(tmp_path):
    clean = ["C/ur5e.hdf5", "C/panda.hdf5"]
    dart = ["D/ur5e-noise-0.hdf5", "D/ur5e-noise-1.hdf5", "D/panda.hdf5"]
    args = ("occp_recipe_baselines.sh", "pick-place", "CTOD", "runs/r", "C", "D")
    lines = run_script(tmp_path, *args, variants="mosaic-ctod-p mosaic-cod-gt-bb-p")
    p = "runs/r-mosaic-ctod-p"
    assert lines[:7] == [
        train("mosaic-ctod-p", "pick-place", clean, "--cod CTOD --epochs 10", out=f"{p}-clean1"),
        train("mosaic-ctod-p", "pick-place", clean, f"--cod CTOD --init-from {p}-clean1 --lr 1e-3 --epochs 10",
              out=f"{p}-clean2"),
        train("mosaic-ctod-p", "pick-place", dart, f"--cod CTOD --init-from {p}-clean2 --lr 1e-3 --epochs 8",
              out=f"{p}-dart1"),
        train("mosaic-ctod-p", "pick-place", dart, f"--cod CTOD --init-from {p}-dart1 --lr 1e-3 --epochs 8", out=p),
        EVAL.format(p, "pick-place"),
        train("mosaic-ctod-p", "pick-place", dart, f"--modules control --batch-demos 16 --cod CTOD --init-from {p} "
              "--lr 1e-3 --epochs 40", out=f"{p}-refit"),
        EVAL.format(f"{p}-refit", "pick-place")]
    g = "runs/r-mosaic-cod-gt-bb-p"
    assert len(lines) == 14 and "--cod" not in " ".join(lines[7:])
    assert lines[12] == train("mosaic-cod-gt-bb-p", "pick-place", dart, f"--modules place --batch-demos 16 "
                              f"--init-from {g} --lr 1e-3 --epochs 40", out=f"{g}-refit")
    assert run_script(tmp_path, *args, variants="mosaic-ctod-p mosaic-cod-gt-bb-p") == []


def test_the_recipes_network_options_go_to_its_first_step_alone(tmp_path):
    lines = run_script(tmp_path, "occp_recipe_baselines.sh", "pick-place", "CTOD", "runs/r", "C", "D",
                       variants="mosaic-p", NETWORK_OPTS="--demo-in-control")
    assert lines[0] == train("mosaic-p", "pick-place", ["C/ur5e.hdf5", "C/panda.hdf5"], "--demo-in-control",
                             "--epochs 10", out="runs/r-mosaic-p-clean1")
    assert len(lines) == 7 and not any("--demo-in-control" in line for line in lines[1:])


def test_a_rule_other_than_the_mode_goes_to_the_rollouts_with_a_marker_of_its_own(tmp_path):
    args = ("occp_recipe_baselines.sh", "pick-place", "CTOD", "runs/r", "C", "D")
    mode_lines = run_script(tmp_path, *args, variants="mosaic-p")
    p = "runs/r-mosaic-p"
    mean_lines = run_script(tmp_path, *args, variants="mosaic-p", ARM_ACTION="mean")
    assert mean_lines == [EVAL.format(p, "pick-place") + " --arm-action mean",
                          EVAL.format(f"{p}-refit", "pick-place") + " --arm-action mean"]
    assert EVAL.format(p, "pick-place") in mode_lines
    assert (tmp_path / p / ".baseline-evaluated-mean-arm").exists()
    assert run_script(tmp_path, *args, variants="mosaic-p", ARM_ACTION="mean") == []


def test_the_blocks_recipe_starts_from_the_variants_pick_place_policy_and_holds_only_the_detectors_place_box(
        tmp_path):
    (tmp_path / "B").mkdir()
    for name in ("ur5e-0.hdf5", "ur5e-1.hdf5", "panda-0.hdf5", "notes.txt"):
        (tmp_path / "B" / name).touch()
    data = ["B/ur5e-0.hdf5", "B/ur5e-1.hdf5", "B/panda-0.hdf5"]
    variants = "mosaic-p mosaic-ctod-p mosaic-cod-gt-bb-p mosaic-cod-p"
    args = ("occp_recipe_baselines.sh", "blocks", "COD", "runs/b", "runs/pp", "B")
    lines = run_script(tmp_path, *args, variants=variants)
    p, c = "runs/b-mosaic-p", "runs/b-mosaic-cod-p"
    assert lines[:5] == [
        train("mosaic-p", "blocks", data, "--init-from runs/pp-mosaic-p --lr 1e-3 --epochs 8", out=f"{p}-1"),
        train("mosaic-p", "blocks", data, f"--init-from {p}-1 --lr 1e-3 --epochs 8", out=p),
        EVAL.format(p, "blocks"),
        train("mosaic-p", "blocks", data, f"--modules control --batch-demos 16 --init-from {p} --lr 1e-3 --epochs 40",
              out=f"{p}-refit"),
        EVAL.format(f"{p}-refit", "blocks")]
    assert len(lines) == 20
    assert lines[15] == train("mosaic-cod-p", "blocks", data, "--cod COD --init-from runs/pp-mosaic-cod-p "
                              "--lr 1e-3 --epochs 8", out=f"{c}-1")
    assert lines[18] == train("mosaic-cod-p", "blocks", data, "--modules place --place-box held --only-boxed-places "
                              f"--batch-demos 16 --cod COD --init-from {c} --lr 1e-3 --epochs 40", out=f"{c}-refit")
    assert [i for i, line in enumerate(lines) if "--place-box" in line] == [18]
    assert run_script(tmp_path, *args, variants=variants) == []


def test_the_blocks_recipe_refuses_a_data_folder_without_agent_or_demonstrator_episodes(tmp_path):
    (tmp_path / "B").mkdir()
    (tmp_path / "B" / "ur5e-0.hdf5").touch()
    done = subprocess.run(["bash", str(SCRIPTS / "occp_recipe_baselines.sh"), "blocks", "COD", "runs/b", "runs/pp",
                           "B"], capture_output=True, text=True, cwd=tmp_path, timeout=60)
    assert (done.returncode, done.stderr) == (2, "B: no ur5e-*.hdf5 or no panda-*.hdf5 in it\n")
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize("args", [("CTOD", "runs/r", "C", "D"), ("stack", "CTOD", "runs/r", "C", "D")])
def test_the_recipe_script_refuses_a_missing_or_unknown_env_with_its_usage(tmp_path, args):
    done = subprocess.run(["bash", str(SCRIPTS / "occp_recipe_baselines.sh"), *args], capture_output=True,
                          text=True, cwd=tmp_path, timeout=60)
    assert done.returncode == 2 and done.stderr.startswith("usage: ") and not list(tmp_path.iterdir())


def test_the_end_to_end_and_frozen_scripts_feed_the_detector_to_the_box_fed_variants_alone(tmp_path):
    lines = run_script(tmp_path, "e2e_baselines.sh", "pick-place", "COD", "runs/e", "a.hdf5")
    trained = [line for line in lines if line.startswith("tamp")]
    assert [("--cod COD" in line) for line in trained] == [False, True, False]
    assert trained[0] == train("mosaic-p", "pick-place", ["a.hdf5"], "--inverse-weight 1 --contrastive-weight 1 "
                               "--epochs 30", out="runs/e-mosaic-p")
    assert lines[1] == EVAL.format("runs/e-mosaic-p", "pick-place")
    assert run_script(tmp_path, "e2e_baselines.sh", "pick-place", "COD", "runs/e", "a.hdf5") == []
    lines = run_script(tmp_path, "frozen_baselines.sh", "blocks", "BB", "COD", "runs/f", "a.hdf5")
    assert [line.split()[3] for line in lines[:4]] == ["mosaic-cod-p", "mosaic-cod-gt-bb-p", "mosaic-ctod-p",
                                                        "mosaic-p"]
    assert [("--cod COD" in line) for line in lines[:4]] == [True, False, True, False]
    assert lines[4:] == [EVAL.format(f"runs/f-{v}", "blocks")
                         for v in ("mosaic-cod-p", "mosaic-cod-gt-bb-p", "mosaic-ctod-p", "mosaic-p")]
    assert run_script(tmp_path, "frozen_baselines.sh", "blocks", "BB", "COD", "runs/f", "a.hdf5") == []


def test_the_scripts_detector_rule_is_the_policy_configs_for_every_variant():
    from skills.policy.occp.config import VARIANTS, PolicyConfig

    probe = f'source {SCRIPTS / "baseline_steps.sh"}; for v in {" ".join(VARIANTS)}; do ' \
            'detector_options "$v" DET; echo "$v ${detector[*]}"; done'
    printed = subprocess.run(["bash", "-c", probe], capture_output=True, text=True, check=True).stdout
    fed = {line.split()[0]: line.split()[1:] == ["--cod", "DET"] for line in printed.splitlines()}
    assert fed == {v: PolicyConfig(variant=v).detector_fed for v in VARIANTS}
