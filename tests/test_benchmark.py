"""Benchmark runner and report: resume, executors, thesis-layout tables, reference comparison."""
import csv
import json
import shutil

import pytest

from benchmarks.report import load_reference, markdown_table, table, write_report
from benchmarks.runner import ResultsBusy, parse_configurations, results_lock, run_benchmark
from conftest import TINY_POLICY, reference


@pytest.fixture
def tiny_problems(tmp_path):
    ref = reference() / "problems"
    d = tmp_path / "problems"
    d.mkdir()
    for name in ("domain", "bw-03-00", "bw-04-01", "bw-05-00"):
        shutil.copy(ref / f"{name}.pddl", d)
    return d


def strip_volatile(lines):
    drop = ("search_time", "total_time", "wall_time", "host")
    return sorted((json.dumps({k: v for k, v in r.items() if k not in drop}, sort_keys=True) for r in lines))


def test_configurations_parse_names_models_and_steps():
    cfgs = parse_configurations("hmax,lmcut,hgn:checkpoints/hgn-blocksworld-opt@5")
    assert [c.name for c in cfgs] == ["hmax", "lmcut", "hgn-blocksworld-opt@5"]
    assert parse_configurations("hgn:models/mine")[0].name == "hgn-mine"
    assert cfgs[2].plan_args() == ["--search", "astar", "--heuristic", "hgn", "--model",
                                   "checkpoints/hgn-blocksworld-opt", "--hgn-steps", "5"]
    with pytest.raises(ValueError, match="duplicate"):
        parse_configurations("hmax,hmax")
    for bad in ("hgn:", "hgn:m@0", "hgn:m@x"):
        with pytest.raises(ValueError, match="bad HGN entry"):
            parse_configurations(bad)


def test_a_torn_last_line_is_cut_and_its_run_redone(tiny_problems, tmp_path, capsys):
    for name in ("bw-04-01", "bw-05-00"):
        (tiny_problems / f"{name}.pddl").unlink()
    out = tmp_path / "results"
    out.mkdir()
    (out / "runs.jsonl").write_text('{"problem": "bw-03-00", "conf')  # a kill mid-write
    new = run_benchmark(tiny_problems, parse_configurations("blind"), out, time_limit=30, progress=False)
    assert [r["problem"] for r in new] == ["bw-03-00"]
    lines = (out / "runs.jsonl").read_text().splitlines()
    assert len(lines) == 1 and json.loads(lines[0])["solved"]
    assert "dropped an unfinished last line (29 bytes)" in capsys.readouterr().err


def test_a_second_benchmark_on_one_folder_is_refused(tmp_path):
    with results_lock(tmp_path / "results"):
        with pytest.raises(ResultsBusy):
            with results_lock(tmp_path / "results"):
                pass
    with results_lock(tmp_path / "results"):  # released
        pass


@pytest.mark.slow
def test_runs_append_and_resume_skips_finished_pairs(tiny_problems, tmp_path, optimal):
    out = tmp_path / "results"
    configs = parse_configurations("hmax,lmcut")
    first = run_benchmark(tiny_problems, configs[:1], out, time_limit=30, jobs=2, progress=False)
    assert len(first) == 3 and all(r["solved"] for r in first)
    assert {r["problem"]: r["plan_length"] for r in first} == {p: optimal[p] for p in ("bw-03-00", "bw-04-01", "bw-05-00")}
    again = run_benchmark(tiny_problems, configs, out, time_limit=30, jobs=2, progress=False)
    assert sorted((r["problem"], r["config"]) for r in again) == [("bw-03-00", "lmcut"), ("bw-04-01", "lmcut"),
                                                                  ("bw-05-00", "lmcut")]
    lines = (out / "runs.jsonl").read_text().splitlines()
    assert len(lines) == 6 and {json.loads(l)["size"] for l in lines} == {3, 4, 5}
    with open(out / "runs.jsonl", "a") as f:
        f.write('{"problem": "bw-05-00", "conf')  # a line cut by a crash
    assert len(run_benchmark(tiny_problems, configs, out, time_limit=30, progress=False)) == 0
    with open(out / "runs.jsonl", "a") as f:
        f.write('\n{"problem": "bw-04-01", "config": "hadd", "status": "error"}\n')
    rerun = run_benchmark(tiny_problems, parse_configurations("hadd"), out, time_limit=30, progress=False)
    assert len(rerun) == 3  # an error line does not count as finished


def test_a_timeout_is_recorded_with_partial_statistics(tmp_path):
    ref = reference() / "problems"
    d = tmp_path / "p"
    d.mkdir()
    shutil.copy(ref / "domain.pddl", d)
    shutil.copy(ref / "bw-12-00.pddl", d)
    [r] = run_benchmark(d, parse_configurations("hmax"), tmp_path / "r", time_limit=4, progress=False)  # > start-up, loaded or not
    assert r["status"] == "timeout" and not r["solved"] and r["expanded"] > 0


@pytest.mark.slow
def test_ray_executor_gives_the_same_lines_as_local(tiny_problems, tmp_path):
    pytest.importorskip("ray")
    configs = parse_configurations("hadd,lmcut")
    local = run_benchmark(tiny_problems, configs, tmp_path / "local", time_limit=30, jobs=2, progress=False)
    ray_lines = run_benchmark(tiny_problems, configs, tmp_path / "ray", time_limit=30, executor="ray", progress=False)
    assert strip_volatile(local) == strip_volatile(ray_lines) and len(local) == 6


def run_line(problem, size, config, solved, length, expanded, time, limit=300):
    return {"problem": problem, "size": size, "config": config, "heuristic": config, "search": "astar",
            "solved": solved, "status": "solved" if solved else "timeout", "plan_length": length if solved else None,
            "expanded": expanded, "evaluated": 2 * expanded, "search_time": time if solved else limit,
            "total_time": (time + 0.5) if solved else limit,
            "time_limit": limit}


HANDMADE = [run_line("bw-05-00", 5, "hadd", True, 10, 20, 1.0), run_line("bw-05-01", 5, "hadd", True, 14, 40, 3.0),
            run_line("bw-05-00", 5, "lmcut", True, 10, 30, 2.0), run_line("bw-05-01", 5, "lmcut", False, None, 500, 0),
            run_line("bw-11-00", 11, "hadd", True, 30, 100, 4.0), run_line("bw-11-00", 11, "lmcut", False, None, 9, 0)]


def test_table_statistics_on_a_handmade_file():
    cov = table(HANDMADE, "coverage", [5, 11], ["hadd", "lmcut"])
    assert cov == [[5, 1.0, 0.5], [11, 1.0, 0.0]]
    t = table(HANDMADE, "time", [5], ["hadd", "lmcut"])
    assert t[0][1] == (2.0, 1.0) and t[0][2] == (151.0, 149.0)  # time-outs count at the limit
    length = table(HANDMADE, "length", [5, 11], ["hadd", "lmcut"])
    assert length[0][1] == (12.0, 2.0) and length[0][2] == (10.0, 0.0) and length[1][2] is None
    exp = table(HANDMADE, "expanded", [5], ["hadd", "lmcut"])
    assert exp[0][1] == (30.0, 10.0) and exp[0][2] == (265.0, 235.0)
    md = markdown_table(cov, "coverage", ["hadd", "lmcut"])
    assert md[0] == "| size | hadd | lmcut |" and md[2] == "| 5 | **1.00** | 0.50 |" and md[3] == "| 11 | **1.00** | 0.00 |"
    assert markdown_table(length, "length", ["hadd", "lmcut"])[3] == "| 11 | 30.00 ± 0.00 | - |"


def test_report_has_the_thesis_tables_and_reference_comparison(tmp_path):
    res = tmp_path / "res"
    res.mkdir()
    failed_start = {**run_line("bw-05-00", 5, "hadd", False, None, 0, 0), "status": "error"}  # redone below
    (res / "runs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in [failed_start] + HANDMADE))
    ref = tmp_path / "summary.csv"
    with open(ref, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["problem", "config", "solved", "plan_length", "expanded", "search_time"])
        w.writerows([["bw-05-00", "astar-lmcut", 1, 10, 15, 0.5], ["bw-05-01", "astar-lmcut", 1, 12, 100, 1.0],
                     ["bw-11-00", "astar-lmcut", 1, 28, 50, 2.0], ["bw-05-00", "astar-hadd", 1, 10, 40, 0.5]])
    text = write_report(res, reference=ref).read_text()
    for heading in ("In-distribution: Ratio of problems solved", "In-distribution: Search time",
                    "In-distribution: Plan length", "In-distribution: Expanded nodes",
                    "Out-of-distribution: Ratio of problems solved"):
        assert f"## {heading}" in text
    # hadd: lengths 10/10, 14/12, 30/28 -> mean gap (1 + 7/6 + 15/14) / 3; expansions 20/40 on bw-05-00
    assert "| 5 | **1.00** | 0.50 |" in text  # the error line of a pair redone later is left out
    assert f"| hadd | astar-hadd | 3/3 | {(1 + 14 / 12 + 30 / 28) / 3:.3f} | 0.500 | 2.0 |" in text
    assert "| lmcut | astar-lmcut | 1/3 | 1.000 | 2.000 | 4.0 |" in text
    assert (res / "coverage.png").exists() and (res / "in-distribution-coverage.csv").exists()
    total = text.split("## In-distribution: Total time (s), mean ± std")[1].split("##")[0]
    assert "| 5 | **2.500 ± 1.000** | 151.250 ± 148.750 |" in total  # search + 0.5 s; a time-out at the limit
    common = text.split("## In-distribution: Search time (s), mean ± std, on the problems every configuration solved")[1]
    assert common.split("\n")[2] == "1 problems." and "| 5 | **1.000 ± 0.000** | 2.000 ± 0.000 |" in common
    assert "Out-of-distribution: Search time (s), mean ± std, on the problems" not in text  # none solved by all
    rate = text.split("## In-distribution: States evaluated per second of search, mean ± std")[1].split("##")[0]
    assert "| 5 | **33 ± 7** | 30 ± 0 |" in rate  # hadd: 40 / 1 s and 80 / 3 s; lmcut: 60 / 2 s (solved only)
    assert "A time-out counts at the time limit" in text and "sizes 5, 11 (in-distribution: 5-10)." in text


def test_reference_logs_folder_reads_like_the_summary(summary):
    logs = load_reference(reference() / "scorpion" / "logs")
    csv_ref = load_reference(reference() / "scorpion" / "summary.csv")
    for key in [("bw-05-00", "astar-lmcut"), ("bw-13-07", "astar-lmcut"), ("bw-14-00", "astar-hmax")]:
        assert logs[key]["solved"] == csv_ref[key]["solved"]
        if logs[key]["solved"]:
            assert logs[key]["plan_length"] == csv_ref[key]["plan_length"]


def test_planner_speed_table_only_keeps_the_runs_command(tmp_path, monkeypatch):
    from benchmarks.planner_speed import run as planner_speed

    (tmp_path / "runs.jsonl").write_text(json.dumps({
        "problem": "probBLOCKS-6-0", "blocks": 6, "planner": "tamp", "heuristic": "lmcut", "status": "solved",
        "expanded": 100, "search_time": 0.5, "time_limit": 60}) + "\n")
    table = tmp_path / "table.md"
    planner_speed.write_table(tmp_path / "runs.jsonl", table, "python benchmarks/planner_speed/run.py --sizes 6")
    monkeypatch.setattr("sys.argv", ["run.py", "--table-only", "--out", str(tmp_path)])
    planner_speed.main()
    text = table.read_text()
    assert "Command: `python benchmarks/planner_speed/run.py --sizes 6`" in text and "| 6 | 200 | 0.500 | 1/1 |" in text
    table.unlink()  # no table yet: the command is this one
    planner_speed.main()
    assert planner_speed.recorded_command(table) == f"python benchmarks/planner_speed/run.py --table-only --out {tmp_path}"


def test_skills_table_labels_each_rows_gripper_rule():
    from benchmarks.skills.run import gripper_label

    assert gripper_label({"variant": "mosaic-p", "release_lift": 0.05}) == ", lift 5 cm"
    assert gripper_label({"variant": "mosaic-cod-p"}) == ", lift 0 cm"  # run before the hold existed
    assert gripper_label({"variant": "mosaic-ctod-p", "release_lift": None}) == ", gripper at mass > 0.5"
    assert gripper_label({"variant": "scripted expert", "release_lift": None}) == ""


def test_skills_results_of_one_policy_with_other_rollouts_or_settings_get_other_names():
    import argparse

    from benchmarks.skills.run import result_name
    from skills.policy.learned import RELEASE_LIFT

    def name(episodes=10, repeats=1, seed=0, tag="", lift=RELEASE_LIFT, place_box="held", arm_action="mode"):
        args = argparse.Namespace(policy="checkpoints/occp-blocks", env="blocks", episodes=episodes,
                                  repeats=repeats, seed=seed, arm_action=arm_action)
        return result_name(args, tag, lift, place_box, trained_rule="held")

    assert name() == "occp-blocks-10x1-blocks"
    assert name(repeats=3) == "occp-blocks-10x3-blocks"
    assert name(seed=2) == "occp-blocks-10x1-seed2-blocks"
    assert name(lift=None) == "occp-blocks-10x1-blocks"  # a policy that draws no release
    assert name(tag="variations-1-6", lift=0.0, place_box="truth") == \
        "occp-blocks-variations-1-6-lift0-truth-place-box-10x1-blocks"
    assert name(arm_action="mean") == "occp-blocks-mean-arm-10x1-blocks"


def test_report_compares_on_the_problems_one_configuration_solved_and_warns_of_unreadable_lines(tmp_path, capsys):
    from benchmarks.report import UnknownConfiguration

    runs = [run_line("bw-05-00", 5, "a", True, 10, 20, 1.0), run_line("bw-05-01", 5, "a", True, 12, 30, 2.0),
            run_line("bw-05-00", 5, "b", True, 10, 10, 0.5), run_line("bw-05-01", 5, "b", False, None, 99, 0),
            run_line("bw-05-00", 5, "c", False, None, 50, 0), run_line("bw-05-01", 5, "c", True, 14, 40, 3.0)]
    lines = [json.dumps(r) + "\n" for r in runs]
    (tmp_path / "runs.jsonl").write_text("".join(lines[:2]) + '{"problem": "bw-0\n' + "".join(lines[2:]))
    text = write_report(tmp_path, solved_by_config="b").read_text()
    assert "runs.jsonl: 1 line(s) could not be read and are left out" in capsys.readouterr().err
    assert "on the problems every configuration solved" not in text  # none is
    time = text.split("## In-distribution: Search time (s), mean ± std, on the problems b solved")[1].split("##")[0]
    assert "1 problems (Tables 5.7 / 5.8 layout). A time-out counts at the time limit" in time
    assert "| 5 | 1.000 ± 0.000 | **0.500 ± 0.000** | 300.000 ± 0.000 |" in time  # c's time-out at the limit
    length = text.split("## In-distribution: Plan length, mean ± std, on the problems b solved")[1].split("##")[0]
    assert "| 5 | **10.00 ± 0.00** | **10.00 ± 0.00** | - |" in length
    assert "on the problems a solved\n\nAll of this split's problems: the tables above are that layout." in \
        write_report(tmp_path, solved_by_config="a").read_text()
    with pytest.raises(UnknownConfiguration, match="no runs of configuration 'd'"):
        write_report(tmp_path, solved_by_config="d")
    ood = tmp_path / "ood"  # sizes outside 5-10 only: no in-distribution section, and it says so
    ood.mkdir()
    (ood / "runs.jsonl").write_text(json.dumps(run_line("bw-12-00", 12, "a", True, 30, 90, 4.0)) + "\n")
    text = write_report(ood).read_text()
    assert "sizes 12 (none in the in-distribution range 5-10)." in text and "in-distribution: 5-10" not in text
    assert "## Out-of-distribution: " in text and "## In-distribution" not in text


def test_plan_and_execute_scenes_are_fixed_by_seed_and_index_and_the_table_counts_them():
    from benchmarks.plan_and_execute import run as pe

    text, cubes = pe.scene_problem(0, 7, (3, 6))
    assert pe.scene_problem(0, 7, (3, 6)) == (text, cubes) and pe.scene_problem(1, 7, (3, 6))[0] != text
    for i in range(20):
        text, cubes = pe.scene_problem(0, i, (4, 5))
        assert 4 <= cubes <= 5
    runs = [{"scene": "s0", "cubes": 3, "goal_reached": True, "goal_true": True, "executed": 2, "optimal_skills": 2,
             "not_as_expected": 0, "plans": 1, "wall_s": 10.0},
            {"scene": "s1", "cubes": 3, "goal_reached": False, "goal_true": False, "executed": 5, "optimal_skills": 3,
             "not_as_expected": 3, "plans": 4, "wall_s": 30.0},
            {"scene": "s2", "cubes": 4, "goal_reached": True, "goal_true": True, "executed": 5, "optimal_skills": 4,
             "not_as_expected": 1, "plans": 2, "wall_s": 41.0},
            {"scene": "s3", "cubes": 4, "goal_reached": True, "goal_true": False, "executed": 4, "optimal_skills": 4,
             "not_as_expected": 0, "plans": 1, "wall_s": 35.0}]  # a perception that saw the goal wrongly
    assert pe.table(runs)[2:] == ["| 3 | 2 | 50% | 50% | 2 / 2 | 3 | 2.5 | 20 |",
                                  "| 4 | 2 | 50% | 100% | 5 / 4 | 1 | 1.5 | 38 |",
                                  "| all | 4 | 50% | 75% | 7 / 6 | 4 | 2.0 | 29 |"]
    assert pe.table(runs[1:2])[2] == "| 3 | 1 | 0% | 0% | - | 3 | 4.0 | 30 |"  # no goal reached: no ratio


def test_plan_and_execute_benchmark_resumes_and_refuses_other_settings(tmp_path, capsys):
    import argparse

    from benchmarks.plan_and_execute import run as pe

    args = argparse.Namespace(perception="ground-truth", perception_model=None, skills="scripted", skills_model=None,
                              seed=0, cubes=(3, 3), scenes=1, workers=1, out=tmp_path / "pe")
    (first,) = pe.run(args)
    assert first["goal_true"] and first["goal_reached"] and first["executed"] == first["optimal_skills"] >= 1
    assert first["not_as_expected"] == 0 and first["plans"] == 1
    assert first["true_end_state"] == "goal"
    assert pe.run(args) == []  # finished: nothing runs again
    table = pe.write_table(args.out, "test machine").read_text()
    assert "| all | 1 | 100% | 100% |" in table and "3-3 cubes, seed 0" in table
    with pytest.raises(SystemExit, match="holds a run with other settings"):
        pe.run(argparse.Namespace(**{**vars(args), "skills": "occp"}))


def test_plan_and_execute_scene_problems_are_tabletop_scenes_with_a_reachable_goal(tmp_path):
    from benchmarks.plan_and_execute import run as pe
    from domains import BLOCKSWORLD_DOMAIN
    from planner import load_task
    from planner.heuristics import make_heuristic
    from planner.search import search
    from tamp.pipeline import scene_from_task

    for i in range(5):
        text, cubes = pe.scene_problem(3, i, (3, 6))
        (tmp_path / f"s{i}.pddl").write_text(text)
        task = load_task(BLOCKSWORLD_DOMAIN, tmp_path / f"s{i}.pddl")
        towers, names = scene_from_task(task)
        assert len(names) == cubes and sum(map(len, towers)) == cubes
        result = search(task, make_heuristic("lmcut", task), "astar")
        assert result.solved and len(result.plan) >= 2  # the goal differs from the start
    planner = lambda t: search(t, make_heuristic("lmcut", t), "astar")
    start, goal = {task.facts[i] for i in task.init}, {task.facts[i] for i in task.goal}
    assert pe._end_state(task, planner, start, goal) == "solved"
    assert pe._end_state(task, planner, goal | {"(handempty)"}, goal) == "goal"
    assert pe._end_state(task, planner, start | {"(on-table purple)"}, goal) == "outside the task"


def test_a_skills_row_is_labelled_with_its_detector_once_another_has_replaced_it(tmp_path):
    from benchmarks.skills.run import boxes_label

    (tmp_path / "cod").mkdir()
    (tmp_path / "cod" / "config.json").write_text(json.dumps({"weights_sha256": "abcdef0123"}))
    row = {"detector": {"path": str(tmp_path / "cod"), "weights_sha256": "abcdef0123"}}
    assert boxes_label(row) == ""  # the same detector is still there
    (tmp_path / "cod" / "config.json").write_text(json.dumps({"weights_sha256": "99999999"}))
    assert boxes_label(row) == ", boxes of cod @ abcdef01"
    assert boxes_label({**row, "boxes": "boxes of cod-blocks at 8d8458f"}) == ", boxes of cod-blocks at 8d8458f"
    assert boxes_label({}) == ""
    assert boxes_label({"detector": {"path": str(tmp_path / "gone"), "weights_sha256": "ab"}}) == \
        f", boxes of {tmp_path / 'gone'} (not found now)"
    import hashlib

    from planner.checkpoints import weights_sha256
    (tmp_path / "cod" / "config.json").write_text(json.dumps({"format": "cod/1"}))  # written before the record
    (tmp_path / "cod" / "model.safetensors").write_bytes(b"weights")
    assert weights_sha256(tmp_path / "cod") == hashlib.sha256(b"weights").hexdigest()
    assert weights_sha256(tmp_path / "none") is None


def test_a_skills_row_on_some_variations_says_which_and_whether_they_were_held_out_in_training():
    from benchmarks.skills.run import variations_label
    from skills.commands import variations, variations_tag

    every = variations("pick-place")
    held = [every[i] for i in (0, 5, 10, 15)]
    row = {"env": "pick-place", "variations": held, "training": {"holdout_variations": held}}
    assert variations_label(row) == ", variations 1, 6, 11, 16 (trained without them)"
    assert variations_label({**row, "variations": every[1:3]}) == ", variations 2, 3 (seen in training)"
    assert variations_label({**row, "variations": every[:2]}) == ", variations 1, 2 (some held out in training)"
    assert variations_label({**row, "training": None}) == ", variations 1, 6, 11, 16"
    assert variations_label({**row, "variations": every}) == ""
    assert variations_tag("pick-place", held) == "variations-1-6-11-16"
    assert variations_tag("pick-place", every) == variations_tag("pick-place", None) == ""


def test_a_skills_row_says_its_arm_action_where_not_the_mode(tmp_path):
    import json

    from benchmarks.skills.run import COLUMNS, table
    from skills.commands import variations

    row = {"env": "pick-place", "variant": "mosaic-cod-p", "variations": variations("pick-place")[:1],
           "episodes": 10, "repeats": 1, "policy": "p", "command": "c", "seconds": 60, "machine": "m",
           "release_lift": 0.05, "sim_errors": 0, **{k: 0.5 for k in COLUMNS}, **{k + "_std": 0.0 for k in COLUMNS}}
    for name, rule in (("a", "mode"), ("b", "mean"), ("c", None)):
        (tmp_path / f"{name}.json").write_text(json.dumps({**row, "arm_action": rule}))
    rows = [line for line in table(tmp_path) if line.startswith("| `p` |")]
    assert [", mean arm action" in line for line in rows] == [False, True, False]


@pytest.mark.parametrize("env_name", ["pick-place", "blocks"])
def test_a_skills_benchmark_worker_makes_the_policy_for_the_env_it_evaluates(tmp_path, monkeypatch, env_name):
    """`evaluate_part` (a worker of benchmarks/skills/run.py) hands its env to the policy plug-in:
    a policy of that env is made, one of the other env is refused (CheckpointError)."""
    import skills.sim
    import skills.skill_eval
    from benchmarks.skills.run import evaluate_part
    from planner.errors import CheckpointError
    from skills.policy.occp.checkpoint import save_policy
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.model import PolicyNet

    for env in ("pick-place", "blocks"):
        save_policy(PolicyNet(PolicyConfig(variant="mosaic-cod-gt-bb", **TINY_POLICY)), tmp_path / env, {"env": env})

    class NoEnv:
        def close(self):
            pass

    monkeypatch.setattr(skills.sim, "make_env", lambda *a, **k: NoEnv())
    monkeypatch.setattr(skills.skill_eval, "evaluate_skill",
                        lambda policy, *a: (policy.config["env"], policy.arm_action))
    assert evaluate_part(str(tmp_path / env_name), env_name, [], [], 1, 1, 0) == (env_name, "mode")
    assert evaluate_part(str(tmp_path / env_name), env_name, [], [], 1, 1, 0, arm_action="mean") == (env_name, "mean")
    other = "blocks" if env_name == "pick-place" else "pick-place"
    with pytest.raises(CheckpointError, match=f"trained on '{other}', not '{env_name}'"):
        evaluate_part(str(tmp_path / other), env_name, [], [], 1, 1, 0)
