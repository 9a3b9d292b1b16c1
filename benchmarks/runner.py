"""Benchmark runner: every (problem, configuration) pair as its own `tamp plan` process.

Each finished run appends one JSON line to OUT/runs.jsonl (so a crash or
Ctrl-C loses nothing but the runs in flight) and a rerun skips the pairs
already there. Runs execute on a local pool of worker threads, each driving a
child process with its own time and memory limit, or on a Ray cluster with
the same result lines (`executor="ray"`).
"""
from __future__ import annotations

import fcntl
import json
import os
import platform
import re
import shlex
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path

GRACE_S = 30  # wall-clock allowance on top of the planner's own limit


@dataclass(frozen=True)
class Configuration:
    """A heuristic (with its options) under a search algorithm, named for tables."""
    name: str
    heuristic: str
    search: str = "astar"
    model: str | None = None
    steps: int | None = None

    def plan_args(self) -> list[str]:
        args = ["--search", self.search, "--heuristic", self.heuristic]
        if self.model:
            args += ["--model", self.model]
        if self.steps:
            args += ["--hgn-steps", str(self.steps)]
        return args


def parse_configurations(text: str, search: str = "astar") -> list[Configuration]:
    """'hmax,lmcut,hgn:PATH@10' -> configurations; an hgn entry is named after its folder
    (prefixed with 'hgn-' unless it starts with 'hgn'), plus '@M'. ValueError for an unknown or
    repeated name, or none."""
    from planner.heuristics import HEURISTICS

    configs = []
    for item in filter(None, (s.strip() for s in text.split(","))):
        if item.startswith("hgn:"):
            path, _, steps = item[4:].rpartition("@") if "@" in item else (item[4:], "", "")
            if steps and not (steps.isdigit() and int(steps) > 0) or not path:
                raise ValueError(f"bad HGN entry '{item}' (expected hgn:PATH or hgn:PATH@M, M >= 1)")
            steps_n = int(steps) if steps else None
            folder = Path(path).name
            label = (folder if folder.startswith("hgn") else f"hgn-{folder}") + (f"@{steps_n}" if steps_n else "")
            configs.append(Configuration(label, "hgn", search, str(path), steps_n))
        elif item in HEURISTICS and item != "hgn":
            configs.append(Configuration(item, item, search))
        else:
            known = ", ".join(sorted(h for h in HEURISTICS if h != "hgn"))
            raise ValueError(f"unknown heuristic '{item}' (known: {known}, or hgn:PATH[@M])")
    if not configs:
        raise ValueError(f"'{text}' names no heuristic")
    names = [c.name for c in configs]
    if len(set(names)) != len(names):
        raise ValueError(f"duplicate configuration names in '{text}'")
    return configs


def problem_size(stem: str) -> int | None:
    """Blocks (or other size) from a name like bw-10-03; None if the name has no size."""
    m = re.match(r"^[a-z]+-(\d+)-\d+$", stem)
    return int(m.group(1)) if m else None


def list_problems(problems_dir: Path) -> list[Path]:
    """The problem files of a folder: every *.pddl except domain.pddl, sorted."""
    return sorted(p for p in problems_dir.glob("*.pddl") if p.name != "domain.pddl")


def run_one(domain: str, problem: str, config: dict, time_limit: float, memory_limit: float | None,
            threads: int = 1) -> dict:
    """Run one pair in a child `tamp plan` process using `threads` CPU threads; always returns a line."""
    cfg = Configuration(**config)
    # parallel runs must not oversubscribe the cores: OpenMP threads that spin slow torch down badly
    env = {**os.environ, "OMP_NUM_THREADS": str(threads), "MKL_NUM_THREADS": str(threads)}
    cmd = [sys.executable, "-m", "tamp.cli", "plan", domain, problem, *cfg.plan_args(),
           "--time-limit", str(time_limit), "--json"]
    if memory_limit:
        cmd += ["--memory-limit", str(memory_limit)]
    t0 = time.perf_counter()
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=time_limit + GRACE_S, env=env)
        result = json.loads(out.stdout) if out.stdout.strip() else {
            "status": "error", "error": out.stderr.strip().splitlines()[-1] if out.stderr.strip() else f"exit {out.returncode}"}
    except subprocess.TimeoutExpired:
        result = {"status": "timeout", "error": "killed after the wall-clock grace period"}
    except json.JSONDecodeError:
        result = {"status": "error", "error": "no JSON on stdout"}
    stem = Path(problem).stem
    keep = ("status", "plan_length", "plan_cost", "expanded", "evaluated", "generated", "search_time",
            "total_time", "initial_h", "error")
    line = {"problem": stem, "size": problem_size(stem), "config": cfg.name, "heuristic": cfg.heuristic,
            "search": cfg.search, "model": cfg.model, "steps": cfg.steps, "time_limit": time_limit,
            **{k: result.get(k) for k in keep}}
    line["solved"] = line["status"] == "solved"
    line["wall_time"] = time.perf_counter() - t0
    line["host"] = platform.node()
    return line


def read_runs(runs_file: Path) -> tuple[list[dict], int]:
    """(the result lines of a runs.jsonl, how many lines could not be read)."""
    runs, bad = [], 0
    for line in runs_file.read_text().splitlines() if runs_file.exists() else []:
        try:
            runs.append(json.loads(line))
        except json.JSONDecodeError:
            bad += 1
    return runs, bad


def finished_pairs(runs_file: Path) -> set[tuple[str, str]]:
    """The (problem, configuration) pairs with a result; a run that failed to start runs again."""
    return {(r["problem"], r["config"]) for r in read_runs(runs_file)[0] if r.get("status") != "error"}


def drop_torn_line(runs_file: Path) -> int:
    """Cut a last line left unfinished by a kill mid-write (so the next record starts on a line of
    its own); returns the bytes dropped. That pair has no result and runs again."""
    if not runs_file.exists():
        return 0
    data = runs_file.read_bytes()
    if not data or data.endswith(b"\n"):
        return 0
    keep = data.rfind(b"\n") + 1
    with open(runs_file, "r+b") as f:
        f.truncate(keep)
    return len(data) - keep


def append_line(runs_file: Path, line: dict) -> None:
    """Append `line` as one JSON line to `runs_file`, on disk before this returns (a kill after it
    loses nothing; one during it leaves a torn last line, see `drop_torn_line`)."""
    with open(runs_file, "a") as f:
        f.write(json.dumps(line) + "\n")
        f.flush()
        os.fsync(f.fileno())


class ResultsBusy(Exception):
    """Another process holds a results folder's lock."""


@contextmanager
def results_lock(out: Path):
    """Hold OUT/.lock for a benchmark's whole run; ResultsBusy if another process holds it (two
    runs on one folder would run every pair twice)."""
    out.mkdir(parents=True, exist_ok=True)
    with open(out / ".lock", "a") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ResultsBusy(str(out)) from None
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def run_benchmark(problems_dir: Path, configs: list[Configuration], out: Path, time_limit: float = 300,
                  memory_limit: float | None = None, jobs: int = 1, executor: str = "local",
                  address: str | None = None, progress: bool = True) -> list[dict]:
    """Run every unfinished (problem, configuration) pair; returns the new result lines. The
    caller holds `results_lock(out)`."""
    domain = problems_dir / "domain.pddl"
    out.mkdir(parents=True, exist_ok=True)
    runs_file = out / "runs.jsonl"
    torn = drop_torn_line(runs_file)
    if torn:
        print(f"{runs_file}: dropped an unfinished last line ({torn} bytes); that run is redone", file=sys.stderr)
    done = finished_pairs(runs_file)
    todo = [(p, c) for p in list_problems(problems_dir) for c in configs if (p.stem, c.name) not in done]
    with open(out / "commands.txt", "a") as f:  # the report cites how its runs were made
        f.write(shlex.join(["tamp", *sys.argv[1:]]) + "\n")
    lock = threading.Lock()
    results = []

    def record(line):
        with lock:
            append_line(runs_file, line)
        results.append(line)

    from tqdm import tqdm
    bar = tqdm(total=len(todo), desc="benchmark", unit="run", disable=not progress)
    threads = 1 if executor == "ray" else max(1, (os.cpu_count() or 1) // max(1, jobs))
    calls = [(str(domain), str(p), asdict(c), time_limit, memory_limit, threads) for p, c in todo]
    if executor == "ray":
        for line in _run_on_ray(calls, address):
            record(line)
            bar.update()
    else:
        with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
            for fut in as_completed([pool.submit(run_one, *c) for c in calls]):
                record(fut.result())
                bar.update()
    bar.close()
    return results


def _run_on_ray(calls, address):
    try:
        import ray
    except ImportError:
        raise RuntimeError("the ray executor needs Ray: pip install 'tamp-vcil[ray]'") from None
    started = not ray.is_initialized()
    if started:
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1)(run_one)
        pending = [remote.remote(*c) for c in calls]
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            yield ray.get(ready[0])
    finally:
        if started:
            ray.shutdown()
