"""plan-and-execute benchmark: the whole loop (perceive, plan, run each pick-and-place skill,
check, re-plan) on random BlocksWorld scenes, with any perception and skill plug-ins.

    python benchmarks/plan_and_execute/run.py --perception cod --skills occp --scenes 20 --workers 2

Scene i of a seed is fixed by (seed, i): 3-6 cubes of the six colours (`--cubes`), a start and a
goal state drawn uniformly (`domains.blocksworld.generator.random_state`), the goal naming every
cube's position; its PDDL problem is written to OUT/scenes/. Each scene is one
`tamp.pipeline.plan_and_execute` run (A* + LM-cut, the simulation seeded by the scene). A
finished scene appends one JSON line to OUT/runs.jsonl, so a rerun resumes where a kill stopped
(an unfinished last line is dropped and its scene run again); OUT/table.md is rebuilt from
every line there. Counted per scene: the goal reached, the skills executed against the optimal
plan's (its pick-and-place pairs from the true start), those not as expected (each followed by a
re-plan), the plans made and the wall time.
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
    from domains.blocksworld.generator import random_state
    from domains.blocksworld.state import problem_pddl
    from domains.blocksworld.tabletop import COLOURS

    rng = random.Random(f"scene-{seed}-{index}")
    cubes = rng.sample(sorted(COLOURS), rng.randint(*sizes))
    start = random_state(cubes, rng)
    goal = random_state(cubes, rng)
    while sorted(map(tuple, goal)) == sorted(map(tuple, start)):
        goal = random_state(cubes, rng)
    return problem_pddl(f"scene-{seed}-{index:03d}", start, goal), len(cubes)


def run_scene(problem: str, cubes: int, index: int, opts: dict) -> dict:
    """One plan-and-execute run on the problem file `problem`, in this process (one thread)."""
    import torch

    from domains import BLOCKSWORLD_DOMAIN
    from perception import make_perception
    from planner import load_task
    from planner.heuristics import make_heuristic
    from planner.search import search
    from skills.policy import make_policy
    from tamp.arguments import plugin_context
    from tamp.pipeline import plan_and_execute, skill_commands

    torch.set_num_threads(1)
    seed = opts["seed"] * 1_000 + index
    context = argparse.Namespace(seed=seed, camera_size=128)
    perception = make_perception(opts["perception"], plugin_context(context, opts["perception_model"]))
    policy = make_policy(opts["skills"], plugin_context(context, opts["skills_model"]))
    task = load_task(BLOCKSWORLD_DOMAIN, problem)
    planner = lambda t: search(t, make_heuristic("lmcut", t), "astar", time_limit=60.0, heuristic_name="lmcut")
    optimal = len(skill_commands(planner(task).plan))
    start = time.perf_counter()
    run = plan_and_execute(task, planner, perception, policy, seed=seed, log=lambda line: None)
    return {"scene": Path(problem).stem, "cubes": cubes, "goal_reached": run.goal_reached,
            "executed": len(run.skills), "optimal_skills": optimal,
            "not_as_expected": sum(not s.as_expected for s in run.skills), "plans": len(run.plans),
            "steps": sum(s.outcome.steps for s in run.skills), "reason": run.reason,
            "wall_s": round(time.perf_counter() - start, 1)}


def run(args) -> list[dict]:
    """Run the scenes not in OUT/runs.jsonl yet; returns their lines."""
    from benchmarks.runner import drop_torn_line, read_runs

    runs_file = args.out / "runs.jsonl"
    (args.out / "scenes").mkdir(parents=True, exist_ok=True)
    if drop_torn_line(runs_file):
        print(f"{runs_file}: dropped an unfinished last line; that scene runs again", file=sys.stderr)
    done = {r["scene"] for r in read_runs(runs_file)[0]}
    todo = []
    for i in range(args.scenes):
        text, cubes = scene_problem(args.seed, i, args.cubes)
        path = args.out / "scenes" / f"scene-{args.seed}-{i:03d}.pddl"
        if path.stem not in done:
            path.write_text(text)
            todo.append((str(path), cubes, i))
    opts = {k: getattr(args, k) for k in ("perception", "perception_model", "skills", "skills_model", "seed")}
    with open(args.out / "commands.txt", "a") as f:
        f.write(shlex.join(["python", "benchmarks/plan_and_execute/run.py", *sys.argv[1:]]) + "\n")
    new = []
    with ProcessPoolExecutor(max(1, min(args.workers, len(todo) or 1)),
                             mp_context=multiprocessing.get_context("spawn")) as pool:
        jobs = [pool.submit(run_scene, path, cubes, i, opts) for path, cubes, i in todo]
        for job in as_completed(jobs):
            line = {**job.result(), **{k: str(v) if v is not None else None for k, v in opts.items()}}
            with open(runs_file, "a") as f:
                f.write(json.dumps(line) + "\n")
            new.append(line)
            print(f"{line['scene']}: goal {'reached' if line['goal_reached'] else 'NOT reached'}, "
                  f"{line['executed']} skill(s) for {line['optimal_skills']}, {line['wall_s']} s", flush=True)
    return new


def table(runs: list[dict]) -> list[str]:
    """Markdown rows per cube count and in all: scenes, goal reached, skills per optimal skill,
    skills not as expected, plans, wall time."""
    lines = ["| cubes | scenes | goal reached | skills / optimal | not as expected | plans per scene | "
             "wall s per scene |", "|---|---|---|---|---|---|---|"]
    groups = [(str(n), [r for r in runs if r["cubes"] == n]) for n in sorted({r["cubes"] for r in runs})]
    for name, rows in groups + [("all", runs)]:
        if not rows:
            continue
        executed, optimal = sum(r["executed"] for r in rows), sum(r["optimal_skills"] for r in rows)
        lines.append(f"| {name} | {len(rows)} | {sum(r['goal_reached'] for r in rows) / len(rows):.0%} | "
                     f"{executed} / {optimal} | {sum(r['not_as_expected'] for r in rows)} | "
                     f"{sum(r['plans'] for r in rows) / len(rows):.1f} | "
                     f"{sum(r['wall_s'] for r in rows) / len(rows):.0f} |")
    return lines


def write_table(out: Path, machine: str) -> Path:
    from benchmarks.runner import read_runs

    runs, unreadable = read_runs(out / "runs.jsonl")
    commands = (out / "commands.txt").read_text().splitlines() if (out / "commands.txt").exists() else []
    first = runs[0] if runs else {}
    text = ["# plan-and-execute on random scenes", "",
            *[f"Runs: `{c}`  " for c in dict.fromkeys(commands)],
            f"Machine: {machine}  ",
            f"Perception {first.get('perception')}, skills {first.get('skills')}"
            + (f" ({first.get('skills_model')})" if first.get("skills_model") else "") + ", A* + LM-cut.", "",
            *table(runs), ""]
    failed = [r for r in runs if not r["goal_reached"]]
    if failed:
        text += ["Scenes where the goal was not reached:", ""]
        text += [f"- {r['scene']} ({r['cubes']} cubes): {r['reason']}" for r in sorted(failed, key=lambda r: r["scene"])]
        text.append("")
    if unreadable:
        text += [f"{unreadable} line(s) of runs.jsonl could not be read and are left out.", ""]
    path = out / "table.md"
    path.write_text("\n".join(text))
    return path


def main() -> None:
    from perception import PERCEPTION
    from skills.policy import POLICIES
    from tamp.arguments import size_range

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--perception", choices=list(PERCEPTION), default="ground-truth")
    ap.add_argument("--perception-model", type=Path, default=None, help="(default: its shipped one)")
    ap.add_argument("--skills", choices=list(POLICIES), default="scripted")
    ap.add_argument("--skills-model", type=Path, default=None, help="(default: checkpoints/occp-blocks)")
    ap.add_argument("--scenes", type=int, default=20)
    ap.add_argument("--cubes", type=size_range, default="3-5", help="cube counts, within 3-6")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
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
