"""plan-and-execute benchmark: the whole loop (perceive, plan, run each pick-and-place skill,
check, re-plan) on random BlocksWorld scenes, with any perception and skill plug-ins.

    python benchmarks/plan_and_execute/run.py --perception cod --skills occp --scenes 20 --workers 2

Scene i of a seed is fixed by (seed, i): 3-6 cubes of the six colours (`--cubes`, default all of
3-6), a start and a goal state drawn uniformly (`domains.blocksworld.generator.random_problem`),
the goal naming every cube's position; its PDDL problem is written to OUT/scenes/. Each scene is
one `tamp.pipeline.plan_and_execute` run (A* + LM-cut, the simulation seeded by the scene). A
finished scene appends one JSON line to OUT/runs.jsonl, so a rerun resumes where a kill stopped
(an unfinished last line is dropped and its scene run again; a scene that raised is recorded
with its error and run again); OUT/settings.json holds the run's settings, and a rerun with
others into the same OUT is refused. OUT/table.md is rebuilt from every line there.
Counted per scene: the goal reached as the run's perception saw it and as the simulator's true
state has it (they differ only for a learned perception), what that true state is where the
goal does not hold (whether a plan from it exists, or no grounded state has its facts), the
skills executed against the
optimal plan's (its pick-and-place pairs from the true start), those not as expected (each
followed by a re-plan), the plans made and the wall time.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import platform
import random
import shlex
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

RESULTS = Path(__file__).parent / "results"


def scene_problem(seed: int, index: int, sizes: tuple[int, int]) -> tuple[str, int]:
    """(PDDL problem text, cube count) of scene `index` of `seed`."""
    from domains.blocksworld.generator import random_problem
    from domains.blocksworld.tabletop import COLOURS

    rng = random.Random(f"scene-{seed}-{index}")
    cubes = rng.sample(sorted(COLOURS), rng.randint(*sizes))
    return random_problem(f"scene-{seed}-{index:03d}", cubes, rng), len(cubes)


class _WithTruth:
    """A perception that also keeps the simulator's true facts of its last call."""

    def __init__(self, perception):
        self.perception, self.truth = perception, set()

    def __call__(self, env) -> set[str]:
        from perception.ground_truth import ground_truth_facts

        self.truth = ground_truth_facts(env)
        return self.perception(env)


def run_scene(problem: str, cubes: int, index: int, opts: dict) -> dict:
    """One plan-and-execute run on the problem file `problem`, in this process (one thread); a
    scene that raises gives a line with its `error`."""
    try:
        return _run_scene(problem, cubes, index, opts)
    except Exception as e:  # noqa: BLE001 - recorded, and the scene runs again on a rerun
        return {"scene": Path(problem).stem, "cubes": cubes, "error": f"{type(e).__name__}: {e}"}


def _run_scene(problem: str, cubes: int, index: int, opts: dict) -> dict:
    import torch

    from domains import BLOCKSWORLD_DOMAIN
    from perception import make_perception
    from planner import load_task
    from skills.policy import make_policy
    from tamp.arguments import plugin_context
    from tamp.pipeline import make_planner, plan_and_execute, skill_commands

    torch.set_num_threads(1)
    seed = random.Random(f"sim-{opts['seed']}-{index}").randrange(2**31)
    context = argparse.Namespace(seed=seed, camera_size=128, env="blocks")
    perception = _WithTruth(make_perception(opts["perception"], plugin_context(context, opts["perception_model"])))
    policy = make_policy(opts["skills"], plugin_context(context, opts["skills_model"]))
    task = load_task(BLOCKSWORLD_DOMAIN, problem)
    planner = make_planner("lmcut", "astar", time_limit=60.0)
    optimal = planner(task)
    if not optimal.solved:
        raise RuntimeError(f"no optimal plan from the true start ({optimal.status})")
    start = time.perf_counter()
    run = plan_and_execute(task, planner, perception, policy, seed=seed, log=lambda line: None)
    wall = round(time.perf_counter() - start, 1)
    goal = {task.facts[i] for i in task.goal}
    return {"scene": Path(problem).stem, "cubes": cubes, "goal_reached": run.goal_reached,
            "goal_true": goal <= perception.truth, "true_end_state": _end_state(task, planner, perception.truth, goal),
            "executed": len(run.skills),
            "optimal_skills": len(skill_commands(optimal.plan)),
            "not_as_expected": sum(not s.as_expected for s in run.skills), "plans": len(run.plans),
            "steps": sum(s.outcome.steps for s in run.skills), "reason": run.reason,
            "wall_s": wall}


def _end_state(task, planner, truth: set[str], goal: set[str]) -> str:
    """What the simulator's true state at the end is: "goal", "solved" (a plan to the goal
    exists from it), the planner's status from it otherwise ("unsolvable", "timeout", ...), or
    "outside the task" (facts no grounded state has)."""
    if goal <= truth:
        return "goal"
    try:
        start = task.with_init(truth)
    except KeyError:
        return "outside the task"
    return planner(start).status


def run(args) -> list[dict]:
    """Run the scenes of OUT/runs.jsonl not finished yet; returns their lines. SystemExit if OUT
    holds a run with other settings or another run holds OUT."""
    from benchmarks.runner import ResultsBusy, results_lock

    try:
        with results_lock(args.out):
            return _run(args)
    except ResultsBusy:
        raise SystemExit(f"error: another run is writing to {args.out} (it holds {args.out / '.lock'})") from None


def _run(args) -> list[dict]:
    from benchmarks.runner import append_line, drop_torn_line, read_runs
    from planner.files import write_atomic

    opts = {"perception": args.perception, "perception_model": _path(args.perception_model),
            "skills": args.skills, "skills_model": _path(args.skills_model), "seed": args.seed,
            "cubes": list(args.cubes)}
    settings = args.out / "settings.json"
    if settings.exists() and json.loads(settings.read_text()) != opts:
        raise SystemExit(f"error: {args.out} holds a run with other settings ({settings}); "
                         "give another --out")
    write_atomic(settings, json.dumps(opts, indent=1) + "\n", keep_identical=True)
    runs_file = args.out / "runs.jsonl"
    (args.out / "scenes").mkdir(parents=True, exist_ok=True)
    if drop_torn_line(runs_file):
        print(f"{runs_file}: dropped an unfinished last line; that scene runs again", file=sys.stderr)
    done = finished(read_runs(runs_file)[0])
    todo = []
    for i in range(args.scenes):
        text, cubes = scene_problem(args.seed, i, args.cubes)
        path = args.out / "scenes" / f"scene-{args.seed}-{i:03d}.pddl"
        if path.stem not in done:
            write_atomic(path, text, keep_identical=True)
            todo.append((str(path), cubes, i))
    with open(args.out / "commands.txt", "a") as f:
        f.write(shlex.join(["python", "benchmarks/plan_and_execute/run.py", *sys.argv[1:]]) + "\n")
    new = []
    pool = ProcessPoolExecutor(max(1, min(args.workers, len(todo))), mp_context=multiprocessing.get_context("spawn"))
    try:
        for job in as_completed([pool.submit(run_scene, path, cubes, i, opts) for path, cubes, i in todo]):
            line = job.result()
            append_line(runs_file, line)
            new.append(line)
            print(f"{line['scene']}: " + (f"error: {line['error']}" if "error" in line else
                  f"goal {'reached' if line['goal_true'] else 'NOT reached'}, {line['executed']} skill(s) for "
                  f"{line['optimal_skills']}, {line['wall_s']} s"), flush=True)
    finally:
        pool.shutdown(cancel_futures=True)
    return new


def _path(path: Path | None) -> str | None:
    return None if path is None else str(path)


def finished(lines: list[dict]) -> dict[str, dict]:
    """Scene name -> its last line without an error, of a runs.jsonl's `lines`."""
    return {r["scene"]: r for r in lines if "error" not in r}


def table(runs: list[dict]) -> list[str]:
    """Markdown rows per cube count and in all: scenes, the goal reached (in the simulator's true
    state, and as the run perceived it), skills executed per optimal skill in the scenes whose
    goal was truly reached, skills not as expected, plans per scene, wall time per scene."""
    lines = ["| cubes | scenes | goal reached (true state) | goal reached (perceived) | skills / optimal, goal "
             "reached | not as expected | plans per scene | wall s per scene |", "|---|---|---|---|---|---|---|---|"]
    groups = [(str(n), [r for r in runs if r["cubes"] == n]) for n in sorted({r["cubes"] for r in runs})]
    for name, rows in groups + [("all", runs)]:
        if not rows:
            continue
        reached = [r for r in rows if r["goal_true"]]
        executed, optimal = sum(r["executed"] for r in reached), sum(r["optimal_skills"] for r in reached)
        lines.append(f"| {name} | {len(rows)} | {len(reached) / len(rows):.0%} | "
                     f"{sum(r['goal_reached'] for r in rows) / len(rows):.0%} | "
                     f"{f'{executed} / {optimal}' if reached else '-'} | "
                     f"{sum(r['not_as_expected'] for r in rows)} | {sum(r['plans'] for r in rows) / len(rows):.1f} | "
                     f"{sum(r['wall_s'] for r in rows) / len(rows):.0f} |")
    return lines


def write_table(out: Path, machine: str) -> Path:
    """OUT/table.md from OUT/runs.jsonl (each scene's last finished line) and OUT/settings.json."""
    from benchmarks.runner import read_runs
    from planner.files import write_atomic

    lines = read_runs(out / "runs.jsonl")[0]
    done = finished(lines)
    runs = sorted(done.values(), key=lambda r: r["scene"])
    errors = {r["scene"]: r["error"] for r in lines if "error" in r and r["scene"] not in done}
    commands = (out / "commands.txt").read_text().splitlines() if (out / "commands.txt").exists() else []
    opts = json.loads((out / "settings.json").read_text())
    text = ["# plan-and-execute on random scenes", "",
            *[f"Runs: `{c}`  " for c in dict.fromkeys(commands)],
            f"Machine: {machine}  ",
            f"Perception {opts['perception']}" + (f" ({opts['perception_model']})" if opts["perception_model"] else "")
            + f", skills {opts['skills']}" + (f" ({opts['skills_model']})" if opts["skills_model"] else "")
            + f", A* + LM-cut, {opts['cubes'][0]}-{opts['cubes'][1]} cubes, seed {opts['seed']}.", "",
            *table(runs), ""]
    failed = [r for r in runs if not r["goal_true"]]
    if failed:
        text += ["Scenes whose goal does not hold in the true state at the end:", ""]
        text += [f"- {r['scene']} ({r['cubes']} cubes, {r['executed']} skills for {r['optimal_skills']}): "
                 + (r["reason"] or "the perception saw the goal reached")
                 + (f"; the true state at the end: {r['true_end_state']}" if "true_end_state" in r else "")
                 for r in failed]
        text.append("")
    if errors:
        text += ["Scenes that raised (run again on a rerun):", ""] + [f"- {s}: {e}" for s, e in sorted(errors.items())]
        text.append("")
    path = out / "table.md"
    write_atomic(path, "\n".join(text))
    return path


def main() -> None:
    from perception import PERCEPTION
    from skills.policy import POLICIES
    from tamp.arguments import positive, size_range

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--perception", choices=list(PERCEPTION), default="ground-truth")
    ap.add_argument("--perception-model", type=Path, default=None, help="(default: its shipped one)")
    ap.add_argument("--skills", choices=list(POLICIES), default="scripted")
    ap.add_argument("--skills-model", type=Path, default=None, help="(default: checkpoints/occp-blocks)")
    ap.add_argument("--scenes", type=positive(int), default=20)
    ap.add_argument("--cubes", type=size_range, default="3-6", help="cube counts, within 3-6")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=positive(int), default=2)
    ap.add_argument("--out", type=Path, default=None, help="(default: results/PERCEPTION-SKILLS)")
    args = ap.parse_args()
    args.cubes = (min(args.cubes), max(args.cubes))
    if not 3 <= args.cubes[0] <= args.cubes[1] <= 6:
        ap.error("--cubes must lie within 3-6")
    args.out = args.out or RESULTS / f"{args.perception}-{args.skills}"
    run(args)
    import torch
    machine = (f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, torch "
               f"{torch.__version__}, CPU only, {args.workers} worker process(es) of 1 thread")
    print(write_table(args.out, machine).read_text())


if __name__ == "__main__":
    main()
