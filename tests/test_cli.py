"""`tamp` command line: JSON output, FD-style text, exit codes, plan files, one-line errors."""
import json
import signal
import time
from pathlib import Path

import pytest

from conftest import domain_files, reference
from tamp.cli import main
from tamp import exitcodes


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def bw(problem):
    ref = reference()
    return ref / "problems" / "domain.pddl", ref / "problems" / f"{problem}.pddl"


def test_json_output_has_the_documented_keys(capsys, optimal):
    code, out, _ = run(capsys, "plan", *bw("bw-06-02"), "--heuristic", "lmcut", "--json")
    r = json.loads(out)
    assert code == exitcodes.SUCCESS
    for key in ("solved", "status", "plan", "plan_length", "plan_cost", "expanded", "evaluated",
                "generated", "search_time", "total_time", "initial_h"):
        assert key in r, key
    assert r["solved"] and r["status"] == "solved" and r["plan_length"] == optimal["bw-06-02"]
    assert all(a.startswith("(") and a == a.lower() for a in r["plan"])
    assert isinstance(r["initial_h"], int)


def test_text_output_is_fast_downward_style(capsys):
    code, out, _ = run(capsys, "plan", *bw("bw-04-03"), "--heuristic", "hmax")
    lines = out.splitlines()
    assert code == 0
    assert "Initial heuristic value for hmax: 4" in lines  # reference log: 4
    assert "Plan length: 8 step(s)." in lines
    for prefix in ("Expanded ", "Evaluated ", "Generated ", "Search time: ", "Total time: "):
        assert any(l.startswith(prefix) for l in lines), prefix


def test_plan_file_is_written_and_validates(capsys, tmp_path):
    plan = tmp_path / "plan.txt"
    code, _, _ = run(capsys, "plan", *bw("bw-05-00"), "--plan-file", plan)
    assert code == 0 and plan.read_text().endswith("; cost = 10 (unit cost)\n")
    code, out, _ = run(capsys, "validate", *bw("bw-05-00"), plan)
    assert code == 0 and out.strip() == "Plan valid, cost 10."
    steps = [line for line in plan.read_text().splitlines() if not line.startswith(";")]
    (tmp_path / "short.txt").write_text("\n".join(steps[:-1]) + "\n")  # the last action left out
    code, out, _ = run(capsys, "validate", *bw("bw-05-00"), tmp_path / "short.txt")
    assert code == exitcodes.INVALID_PLAN == 1 and "goal" in out.lower() and "valid, cost" not in out


def test_exit_codes_for_each_outcome(capsys, tmp_path):
    dom, prob = bw("bw-03-00")
    text = prob.read_text()
    (tmp_path / "unsolvable.pddl").write_text(text[:text.index("(:goal")] + "(:goal (on b1 b1)))")
    assert run(capsys, "plan", dom, tmp_path / "unsolvable.pddl")[0] == exitcodes.UNSOLVABLE
    # 3 s: more than parsing, grounding and loading the compiled kernels take on a slow machine
    code, out, _ = run(capsys, "plan", *bw("bw-12-00"), "--heuristic", "hmax", "--time-limit", "3", "--json")
    assert code == exitcodes.OUT_OF_TIME and json.loads(out)["status"] == "timeout"
    assert json.loads(out)["expanded"] > 0
    code, out, _ = run(capsys, "plan", *bw("bw-12-00"), "--heuristic", "hmax", "--memory-limit", "1", "--json")
    assert code == exitcodes.OUT_OF_MEMORY and json.loads(out)["status"] == "memory"


def test_bad_input_gives_one_line_and_a_distinct_code(capsys, tmp_path):
    bad = tmp_path / "bad.pddl"
    bad.write_text("(define (domain d)\n (:predicates (p))\n (:action a :parameters ()\n :effect (p))")
    code, out, err = run(capsys, "plan", bad, domain_files("gripper", "p04")[1])
    assert code == exitcodes.BAD_INPUT and out == ""
    assert err.count("\n") == 1 and f"{bad}:4:" in err and "expected" in err
    cond = tmp_path / "cond.pddl"
    cond.write_text("(define (domain d) (:requirements :strips :conditional-effects) (:predicates (p))"
                    " (:action a :parameters () :precondition (p) :effect (when (p) (p))))")
    code, _, err = run(capsys, "plan", cond, bad)
    assert code == exitcodes.UNSUPPORTED and "unsupported requirement :conditional-effects" in err


def test_existing_plan_file_survives_a_failed_run(capsys, tmp_path):
    plan = tmp_path / "plan.txt"
    plan.write_text("(pick-up b1)\n")
    dom, prob = bw("bw-12-00")
    code, _, _ = run(capsys, "plan", dom, prob, "--heuristic", "hmax", "--time-limit", "0.2", "--plan-file", plan)
    assert code == exitcodes.OUT_OF_TIME and plan.read_text() == "(pick-up b1)\n"


@pytest.mark.parametrize("argv", [["plan", "d", "p", "--time-limit", "-3"], ["plan", "d", "p", "--heuristic", "nope"],
                                  ["plan", "d", "p", "--search", "dfs"], ["plan", "d", "p", "--weight", "x"]])
def test_bad_cli_values_exit_2(capsys, argv):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == exitcodes.USAGE
    assert "error: argument" in capsys.readouterr().err


def test_plan_and_execute_plans_the_default_scene(capsys):
    code, out, _ = run(capsys, "plan-and-execute", "--plan-only")
    assert code == 0
    assert "Plan length: 8 step(s)." in out and "4 pick-and-place skill(s)" in out
    assert "1. pick red, place it on a free slot" in out and "4. pick yellow, place it on cube green" in out


def test_an_arm_action_for_the_scripted_skills_is_one_usage_line_before_planning(capsys):
    code, out, err = run(capsys, "plan-and-execute", "--arm-action", "mean")
    assert code == exitcodes.USAGE and err.count("\n") == 1 and "the scripted policy has no mixture" in err
    assert "Plan" not in out


def test_unwritable_plan_file_is_one_line(capsys, tmp_path):
    code, _, err = run(capsys, "plan", *bw("bw-03-01"), "--plan-file", tmp_path / "missing" / "plan.txt")
    assert code == exitcodes.BAD_INPUT and "cannot write plan file" in err and err.count("\n") == 1


def test_a_failed_plan_file_write_leaves_no_temporary_file(capsys, tmp_path):
    target = tmp_path / "plan.txt"
    target.mkdir()  # a folder where the file should go: the rename fails
    code, _, err = run(capsys, "plan", *bw("bw-03-01"), "--plan-file", target)
    assert code == exitcodes.BAD_INPUT and err.count("\n") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.txt"]


@pytest.mark.parametrize("command", [["plan", "{domain}", "{problem}"], ["plan-and-execute", "--plan-only"]])
def test_planning_imports_no_simulator_and_prints_no_warnings(command):
    """In a fresh interpreter: after `tamp plan` and `--plan-only`, robosuite (and torch) are not loaded."""
    import subprocess
    import sys

    from domains import BLOCKSWORLD_DOMAIN, DEFAULT_SCENE_PROBLEM
    argv = [a.format(domain=BLOCKSWORLD_DOMAIN, problem=DEFAULT_SCENE_PROBLEM) for a in command]
    code = ("import sys; from tamp.cli import main; rc = main(%r); "
            "print('LOADED', sorted(m for m in ('robosuite', 'mujoco', 'torch') if m in sys.modules)); "
            "sys.exit(rc)" % argv)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "LOADED []" in done.stdout
    assert done.stderr == ""


def _all_parsers(parser, path=("tamp",)):
    import argparse
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _all_parsers(sub, path + (name,))


def test_every_option_has_help_and_shows_its_default():
    from tamp.cli import build_parser
    from tamp.arguments import HelpFormatter
    seen = set()
    for path, parser in _all_parsers(build_parser()):
        seen.add(" ".join(path))
        if len(path) == 1:
            continue
        assert parser.formatter_class is HelpFormatter, path
        for action in parser._actions:
            if action.option_strings and action.dest != "help":
                assert action.help, f"{' '.join(path)} {action.option_strings[0]} has no help"
        text = parser.format_help()
        assert "(default:" in text or not any(a.option_strings and a.default not in (None, False)
                                              for a in parser._actions if a.dest != "help"), path
    assert {"tamp benchmark report", "tamp collect info", "tamp collect replay"} <= seen


def test_time_limit_and_weight_must_be_finite(capsys):
    for argv in (["plan", "d", "p", "--time-limit", "nan"], ["plan", "d", "p", "--weight", "inf"]):
        with pytest.raises(SystemExit) as e:
            main(argv)
        assert e.value.code == exitcodes.USAGE
    assert "finite number > 0" in capsys.readouterr().err


def test_a_demonstration_size_off_the_encoders_stride_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as e:
        main(["train-policy", "--env", "blocks", "--data", "d.hdf5", "--out", "p", "--demo-size", "40"])
    assert e.value.code == exitcodes.USAGE
    err = capsys.readouterr().err
    assert "--demo-size: 40 is not a multiple of 16" in err


def test_benchmark_report_is_a_nested_subcommand(capsys, tmp_path):
    code, _, err = run(capsys, "benchmark", "report", tmp_path)
    assert code == exitcodes.BAD_INPUT and "no runs.jsonl" in err and err.count("\n") == 1


def test_collect_info_is_a_nested_subcommand(capsys, tmp_path):
    code, _, err = run(capsys, "collect", "info", tmp_path / "missing.hdf5")
    assert code == exitcodes.BAD_DATASET and err.count("\n") == 1


def test_checkpoint_files_are_written_with_the_same_permissions(tmp_path):
    """model.safetensors (written by safetensors) and config.json (by Python) get one mode."""
    import torch

    from planner.checkpoints import write_checkpoint
    write_checkpoint(tmp_path / "m", torch.nn.Linear(2, 2), {"format": "x"})
    modes = {p.name: p.stat().st_mode & 0o777 for p in (tmp_path / "m").iterdir()}
    assert modes["model.safetensors"] == modes["config.json"]


def test_a_kill_between_the_checkpoint_files_leaves_a_matching_pair(tmp_path, monkeypatch):
    """Killed after the new config.json but before the new weights take their name, the folder
    loads as the new pair; a weights file swapped in by hand is refused, not mixed."""
    import os

    import torch

    import planner.checkpoints as ckpt

    replace = os.replace
    old, new = torch.nn.Linear(2, 2), torch.nn.Linear(2, 2)
    ckpt.write_checkpoint(tmp_path / "m", old, {"format": "x", "round": 1})

    calls = []

    def killed_at_the_third(*args):  # weights.next, then config.json, then the weights' rename
        calls.append(args)
        if len(calls) == 3:
            raise KeyboardInterrupt
        replace(*args)

    monkeypatch.setattr(os, "replace", killed_at_the_third)
    with pytest.raises(KeyboardInterrupt):
        ckpt.write_checkpoint(tmp_path / "m", new, {"format": "x", "round": 2})
    monkeypatch.undo()
    assert ckpt.read_checkpoint_config(tmp_path / "m", "x", "test")["round"] == 2
    loaded = ckpt.load_weights(torch.nn.Linear(2, 2), tmp_path / "m")
    assert torch.equal(loaded.weight, new.weight)
    ckpt.write_checkpoint(tmp_path / "other", torch.nn.Linear(2, 2), {"format": "x"})
    os.replace(tmp_path / "other" / "model.safetensors", tmp_path / "m" / "model.safetensors")
    (tmp_path / "m" / "model.next.safetensors").unlink()
    with pytest.raises(ckpt.CheckpointError, match="not the one config.json names"):
        ckpt.load_weights(torch.nn.Linear(2, 2), tmp_path / "m")


BAD = Path(__file__).parent / "data" / "bad"
BLOCKS_DOMAIN = Path(__file__).parent.parent / "domains" / "blocksworld" / "domain.pddl"


@pytest.mark.parametrize("domain, problem, where, message", [
    ("domain-undeclared-predicate.pddl", "problem.pddl", ":8:35", "undeclared predicate 'on-floor' in action 'pick-up'"),
    ("domain-duplicate-action.pddl", "problem.pddl", ":10:3", "action 'pick-up' is defined twice"),
    (None, "goal-undeclared-object.pddl", ":5:30", "undeclared object 'd' in the goal"),
    (None, "goal-wrong-arity.pddl", ":5:24", "predicate 'on' takes 2 argument(s), 3 given in goal"),
    (None, "objects-undeclared-type.pddl", ":3:19", "undeclared type 'brick' of object 'a'"),
])
def test_malformed_input_is_one_line_naming_file_line_and_column(capsys, domain, problem, where, message):
    dom = BAD / domain if domain else BLOCKS_DOMAIN
    code, out, err = run(capsys, "plan", dom, BAD / problem)
    bad_file = dom if domain else BAD / problem
    assert (code, out) == (exitcodes.BAD_INPUT, "")
    assert err == f"tamp plan: error: {bad_file}{where}: {message}\n"


def test_the_base_of_the_malformed_cases_is_well_formed(capsys):
    code, out, err = run(capsys, "plan", BLOCKS_DOMAIN, BAD / "problem.pddl", "--json")
    assert code == exitcodes.SUCCESS and json.loads(out)["plan_length"] == 6 and err == ""


def test_untyped_objects_against_a_typed_domain_warn(capsys):
    code, _, err = run(capsys, "plan", BLOCKS_DOMAIN, BAD / "objects-untyped.pddl")
    assert code == exitcodes.UNSOLVABLE
    assert err == (f"tamp plan: warning: {BAD / 'objects-untyped.pddl'}: no action is applicable to any object: "
                   "no object has the type(s) block its parameters take\n")


def test_deeply_nested_formula_is_one_line(capsys):
    deep = BAD / "goal-nested-too-deeply.pddl"  # the goal: 3,000 nested (not ...)
    assert deep.read_text().count("(not ") == 3000
    code, _, err = run(capsys, "plan", BLOCKS_DOMAIN, deep)
    assert code == exitcodes.BAD_INPUT and err == f"tamp plan: error: {deep}: a formula is nested too deeply\n"


def test_readme_exit_code_table_is_the_one_in_exitcodes():
    readme = (Path(__file__).parent.parent / "README.md").read_text()
    assert exitcodes.markdown_table() in readme
    assert all(f"{code:>4}  " in exitcodes.help_text() for code in exitcodes.MEANING)
    from tamp.cli import build_parser

    assert exitcodes.help_text() in build_parser().format_help()  # what `tamp --help` prints


@pytest.mark.parametrize("argv, message", [
    (["plan", BLOCKS_DOMAIN, BAD / "problem.pddl", "--weight", "5"], "--weight is for --search wastar, not astar"),
    (["plan", BLOCKS_DOMAIN, BAD / "problem.pddl", "--heuristic", "hgn"], "--heuristic hgn needs --model PATH"),
    (["plan", BLOCKS_DOMAIN, BAD / "problem.pddl", "--model", "m"], "--model and --hgn-steps are for --heuristic hgn"),
    (["benchmark", "--problems", BAD, "--out", "{tmp}/b", "--heuristics", "nonsense"], "unknown heuristic 'nonsense'"),
    (["benchmark", "--problems", BAD, "--out", "{tmp}/b", "--heuristics", ""], "names no heuristic"),
    (["collect", "--out", "{tmp}/d.hdf5", "--variations", "99", "--no-render"], "unknown variation '99'"),
    (["train-policy", "--env", "pick-place", "--variant", "mosaic-cod-gt-bb-p", "--data", "{tmp}/d.hdf5", "--out",
      "{tmp}/p", "--holdout-variations", "1,17"], "--holdout-variations: unknown variation '17': use 1-16"),
    (["train-cod", "--env", "pick-place", "--data", "{tmp}/d.hdf5", "--out", "{tmp}/c", "--holdout-variations",
      "pick-place/red_box/bin9"], "--holdout-variations: unknown variation 'pick-place/red_box/bin9'"),
    (["train-cod", "--env", "blocks", "--data", "{tmp}/d.hdf5", "--out", "{tmp}/c", "--holdout-variations", "0"],
     "--holdout-variations: unknown variation '0': use 1-16 or a key such as blocks/red/green"),
    (["eval-cod", "--model", "{tmp}/c", "--env", "blocks", "--variations", "1"], "is for --env pick-place"),
    (["eval-cod", "--model", "{tmp}/c", "--env", "pick-place", "--variations", "17"], "unknown variation '17'"),
])
def test_usage_errors_exit_2_with_one_line_before_any_work(capsys, tmp_path, argv, message):
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "domain.pddl").write_text(BLOCKS_DOMAIN.read_text())
    argv = [str(a).replace("{tmp}", str(tmp_path)) for a in argv]
    if argv[0] == "benchmark":
        argv[2] = str(tmp_path / "b")
    code, out, err = run(capsys, *argv)
    assert (code, out) == (exitcodes.USAGE, "")
    assert err.count("\n") == 1 and message in err
    assert not (tmp_path / "b" / "runs.jsonl").exists() and not (tmp_path / "d.hdf5").exists()


def test_held_out_variations_are_keys_or_the_thesis_indices():
    from tamp.arguments import chosen_variations, holdout_variations

    keys = ["pick-place/red_box/bin0", "pick-place/green_box/bin1", "pick-place/blue_box/bin2",
            "pick-place/yellow_box/bin3"]
    assert holdout_variations("pick-place", "1,6,11,16") == keys  # the thesis' Pick-Place hold-out
    assert holdout_variations("pick-place", f"{keys[0]}, 6") == keys[:2]
    assert holdout_variations("blocks", "1, blocks/cyan/red") == ["blocks/red/green", "blocks/cyan/red"]
    assert holdout_variations("blocks", "") == []
    assert chosen_variations("pick-place", "all") is None and chosen_variations("pick-place", "16") == keys[3:]


def test_a_second_tamp_benchmark_on_one_results_folder_is_refused_before_any_run(capsys, tmp_path):
    from benchmarks.runner import results_lock

    (tmp_path / "p").mkdir()
    (tmp_path / "p" / "domain.pddl").write_text(BLOCKS_DOMAIN.read_text())
    (tmp_path / "p" / "bw-02-00.pddl").write_text((BAD / "problem.pddl").read_text())
    with results_lock(tmp_path / "b"):  # as a running benchmark holds it
        code, out, err = run(capsys, "benchmark", "--problems", tmp_path / "p", "--out", tmp_path / "b",
                             "--heuristics", "blind")
    assert code == exitcodes.USAGE and err.count("\n") == 1 and "another tamp benchmark is writing to" in err
    assert not (tmp_path / "b" / "runs.jsonl").exists()


def test_train_gnn_refuses_a_bad_init_from_before_generating_or_labelling(capsys, tmp_path):
    code, out, err = run(capsys, "train-gnn", "--train-blocks", "3-4", "--per-size", "2", "--init-from",
                         tmp_path / "notamodel", "--data", tmp_path / "data", "--out", tmp_path / "m")
    assert code == exitcodes.BAD_CHECKPOINT and err.count("\n") == 1 and "notamodel" in err
    assert not (tmp_path / "data").exists() and not (tmp_path / "m").exists()


def test_benchmark_steps_beyond_the_trained_ones_are_a_checkpoint_error(capsys, tmp_path):
    (tmp_path / "p").mkdir()
    (tmp_path / "p" / "domain.pddl").write_text(BLOCKS_DOMAIN.read_text())
    code, out, err = run(capsys, "benchmark", "--problems", tmp_path / "p", "--out", tmp_path / "b", "--heuristics",
                         "hgn:checkpoints/hgn-blocksworld-opt@100")
    assert code == exitcodes.BAD_CHECKPOINT and "--hgn-steps 100 outside the trained range 1..10" in err
    assert not (tmp_path / "b").exists()


@pytest.mark.parametrize("argv, message", [
    (["generate", "blocksworld", "{tmp}/g", "--blocks", "1"], "a problem needs at least 2 blocks"),
    (["train-gnn", "--train-blocks", "1-3", "--out", "{tmp}/m"], "a problem needs at least 2 blocks"),
    (["generate", "blocksworld", BAD / "problem.pddl"], "exists and is not a folder"),
])
def test_values_with_no_meaning_are_refused_by_the_parser(capsys, tmp_path, argv, message):
    with pytest.raises(SystemExit) as exit_:
        main([str(a).replace("{tmp}", str(tmp_path)) for a in argv])
    assert exit_.value.code == exitcodes.USAGE and message in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


IPC = Path(__file__).parent / "data" / "ipc"


@pytest.mark.parametrize("domain, cost, warning", [
    ("storage", 3, "type 'area' is declared twice (parents 'object' and 'surface'); using 'surface'"),
    ("tidybot-opt11-strips", 4, "the root type 'object' is declared as a type; ignored"),
    ("floortile-opt11-strips", 38, "the total-cost function is used without :action-costs among the requirements; assuming it"),
    ("data-network-opt18-strips", 105, None),
])
def test_ipc_domains_fast_downward_accepts_are_solved_at_its_optimal_cost(capsys, domain, cost, warning):
    code, out, err = run(capsys, "plan", IPC / domain / "domain.pddl", IPC / domain / "p01.pddl", "--json")
    assert code == exitcodes.SUCCESS and json.loads(out)["plan_cost"] == cost
    if domain.startswith("tidybot"):  # '- object' is blanked, not the '-object' inside a name
        assert json.loads(out)["plan"][0].startswith("(finish-object ")
    assert err == (f"tamp plan: warning: {IPC / domain / 'domain.pddl'}: {warning}\n" if warning else ""), err


def test_the_alarm_fires_again_when_its_exception_is_dropped():
    from tamp.commands.plan import TimeLimitReached, alarm

    t0, caught, before = time.perf_counter(), 0, signal.getsignal(signal.SIGALRM)
    with pytest.raises(TimeLimitReached):
        with alarm(0.05):
            while time.perf_counter() - t0 < 2:
                try:
                    time.sleep(0.001)
                except TimeLimitReached:  # dropped, as Python drops one raised in a weakref callback
                    if caught:
                        raise
                    caught += 1
    assert caught == 1 and time.perf_counter() - t0 < 1
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0) and signal.getsignal(signal.SIGALRM) is before


def test_the_time_limit_holds_while_parsing_and_grounding(capsys, tmp_path):
    big = tmp_path / "big.pddl"
    goal = " ".join("(on-table a)" for _ in range(100_000))  # 1.3 MB: seconds to parse
    big.write_text((BAD / "problem.pddl").read_text().replace("(:goal (and (on a b) (on b c)))", f"(:goal (and {goal}))"))
    code, out, _ = run(capsys, "plan", BLOCKS_DOMAIN, big, "--time-limit", "0.3", "--json")
    r = json.loads(out)
    assert code == exitcodes.OUT_OF_TIME and r["status"] == "timeout" and r["task"] is None
    assert 0.3 <= r["total_time"] < 1.5  # parsing it whole takes several seconds
