"""Training data for STRIPS-HGN: states along reference plans, labelled with the remaining cost.

Two label sources, as in the thesis' Tables 5.5-5.8: `opt` (optimal plans,
the bundled Fast Downward's astar(lmcut())) and `noopt` (satisficing plans,
its lama-first). Plans are cached on disk, one JSON file per problem, with the
planner configuration that made them; a cached plan is reused only when the
configuration matches.
"""
from __future__ import annotations

import json
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planner.files import write_atomic
from planner.pddl import load_task
from planner.task import Task
from planner.validate import validate

LABEL_SOURCES = {"opt": "astar-lmcut", "noopt": "lama-first"}


@dataclass
class Sample:
    problem: str
    state: np.ndarray  # bitset
    label: float       # remaining plan cost from this state


def _label_file(cache_dir: Path, source: str, problem: Path) -> Path:
    return cache_dir / source / f"{problem.stem}.json"


def _solve(args) -> dict:
    from planner.oracle import run_fast_downward
    domain, problem, config, time_limit = args
    run = run_fast_downward(domain, problem, config, time_limit=time_limit)
    return {"problem": Path(problem).stem, "planner": "fast-downward", "config": config,
            "time_limit": time_limit, "status": run.status, "plan": run.plan}


def label_problems(domain: Path, problems: list[Path], source: str, cache_dir: Path,
                   time_limit: float = 120, jobs: int = 1, progress=None) -> dict[str, dict]:
    """Plans for `problems` from cache or the reference planner: problem stem -> record."""
    config = LABEL_SOURCES[source]
    records, todo = {}, []
    for p in problems:
        f = _label_file(cache_dir, source, p)
        if f.exists():
            rec = json.loads(f.read_text())
            if rec.get("config") == config and (rec["status"] == "solved" or rec.get("time_limit", 0) >= time_limit):
                records[p.stem] = rec
                continue
        todo.append(p)
    (cache_dir / source).mkdir(parents=True, exist_ok=True)
    with ProcessPoolExecutor(max_workers=max(1, jobs)) as pool:
        for rec in pool.map(_solve, [(domain, p, config, time_limit) for p in todo]):
            write_atomic(cache_dir / source / f"{rec['problem']}.json", json.dumps(rec))
            records[rec["problem"]] = rec
            if progress:
                progress(rec)
    return records


def plan_samples(task: Task, plan: list[str], problem: str) -> list[Sample]:
    """The states visited by `plan`, each labelled with the cost still to go."""
    report = validate(task, plan)
    if not report.valid:
        raise ValueError(f"{problem}: reference plan invalid: {report}")
    index = task.op_index()
    ops = [index[a] for a in plan]
    costs = [int(task.cost[o]) for o in ops]
    state = set(task.init.tolist())
    remaining = float(sum(costs))
    out = [Sample(problem, task.pack(state), remaining)]
    for o, c in zip(ops, costs):
        state.difference_update(task.delete(o).tolist())
        state.update(task.add(o).tolist())
        remaining -= c
        out.append(Sample(problem, task.pack(state), remaining))
    return out


def build_dataset(domain: Path, problems: list[Path], records: dict[str, dict]):
    """(tasks by problem stem, samples) for the problems whose plan was found."""
    tasks, samples = {}, []
    for p in problems:
        rec = records.get(p.stem)
        if not rec or rec["status"] != "solved":
            continue
        task = load_task(domain, p)
        tasks[p.stem] = task
        samples += plan_samples(task, rec["plan"], p.stem)
    return tasks, samples
