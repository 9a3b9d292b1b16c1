"""Reference planner: the Fast Downward binary bundled with `up-fast-downward`.

Used for optimal labels, side-by-side speed figures and cross-checks. Its log
is parsed by `parse_fd_log`, which reads Scorpion's logs too (same format).
"""
from __future__ import annotations

import importlib.resources
import re
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from planner.validate import normalise_action

CONFIGS = {
    "astar-lmcut": ["--search", "astar(lmcut())"],
    "astar-hmax": ["--search", "astar(hmax())"],
    "astar-hadd": ["--search", "astar(add())"],
    "astar-blind": ["--search", "astar(blind())"],
    "gbfs-ff": ["--search", "eager_greedy([ff()])"],
    "lama-first": ["--alias", "lama-first"],
}
OPTIMAL_CONFIGS = {"astar-lmcut", "astar-hmax", "astar-blind", "scorpion-opt"}


@dataclass
class FDRun:
    """Statistics of one Fast Downward / Scorpion run, parsed from its log."""
    solved: bool = False
    status: str = "unknown"  # solved, unsolvable, timeout, memory, unknown
    plan: list[str] = field(default_factory=list)
    plan_cost: int | None = None
    expanded: int | None = None
    evaluated: int | None = None
    generated: int | None = None
    expanded_until_last_jump: int | None = None
    search_time: float | None = None
    total_time: float | None = None
    initial_h: int | None = None
    wall_time: float | None = None

    @property
    def plan_length(self) -> int | None:
        return len(self.plan) if self.solved else None


_NUM = {
    "expanded": (r"\] Expanded (\d+) state\(s\)\.", int),
    "evaluated": (r"\] Evaluated (\d+) state\(s\)\.", int),
    "generated": (r"\] Generated (\d+) state\(s\)\.", int),
    "expanded_until_last_jump": (r"\] Expanded until last jump: (\d+) state\(s\)\.", int),
    "search_time": (r"\] Search time: ([\d.]+)s", float),
    "total_time": (r"\] Total time: ([\d.]+)s", float),
    "plan_cost": (r"\] Plan cost: (\d+)", int),
    "initial_h": (r"Initial heuristic value for [^:]+: (\d+)", int),
}
_ACTION = re.compile(r"^([a-z][\w-]*(?: [\w-]+)*) \(\d+\)$", re.IGNORECASE)


def parse_fd_log(text: str) -> FDRun:
    """Parse a Fast Downward (or Scorpion) log: status, plan and statistics.

    The last occurrence of each statistic wins (iterated searches print several).
    A log without "Solution found" is unsolvable if the search said so, timeout
    or memory if the driver or search reported those limits, else unknown.
    """
    run = FDRun()
    for key, (pattern, conv) in _NUM.items():
        hits = re.findall(pattern, text)
        if hits:
            setattr(run, key, conv(hits[-1] if key != "initial_h" else hits[0]))
    if run.expanded is None:  # stopped early: the last progress line has partial counts
        progress = re.findall(r"(\d+) evaluated, (\d+) expanded", text)
        if progress:
            run.evaluated, run.expanded = int(progress[-1][0]), int(progress[-1][1])
    run.solved = "Solution found!" in text
    if run.solved:
        run.status = "solved"
        run.plan = [normalise_action(m.group(1)) for line in text.splitlines()
                    if (m := _ACTION.match(line.split("] ", 1)[-1].strip()))]
    elif re.search(r"Completely explored state space|search exit code: 1[12]\b|"
                   r"translate exit code: 10\b", text):
        run.status = "unsolvable"
    elif re.search(r"Time limit (has been )?reached|exit code: 23\b|exit code: -9\b|SIGXCPU|out of time",
                   text, re.IGNORECASE):
        run.status = "timeout"
    elif re.search(r"Memory limit (has been )?reached|exit code: 22\b|out of memory|MemoryError",
                   text, re.IGNORECASE):
        run.status = "memory"
    return run


def fast_downward_script() -> Path:
    return Path(str(importlib.resources.files("up_fast_downward").joinpath("downward/fast-downward.py")))


def run_fast_downward(domain: str | Path, problem: str | Path, config: str = "astar-lmcut",
                      time_limit: float | None = None, memory_limit_mb: int | None = None,
                      options: list[str] | None = None) -> FDRun:
    """Run the bundled Fast Downward with a named configuration (see CONFIGS), or with the
    planner `options` given (e.g. ["--search", "astar(lmcut(), bound=0)"]) instead."""
    if options is None and config not in CONFIGS:
        raise KeyError(f"unknown Fast Downward configuration '{config}' (choose from {', '.join(CONFIGS)})")
    with tempfile.TemporaryDirectory(prefix="fd-") as tmp:
        cmd = [sys.executable, str(fast_downward_script()), "--plan-file", str(Path(tmp) / "plan")]
        if time_limit is not None:
            cmd += ["--overall-time-limit", f"{max(1, int(time_limit))}s"]
        if memory_limit_mb is not None:
            cmd += ["--overall-memory-limit", f"{int(memory_limit_mb)}M"]
        options = CONFIGS[config] if options is None else options
        driver = options if options[0] == "--alias" else []  # driver options precede the files
        cmd += [*driver, str(Path(domain).resolve()), str(Path(problem).resolve()),
                *([] if driver else options)]
        t0 = time.perf_counter()
        out = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True)
        run = parse_fd_log(out.stdout + out.stderr)
        run.wall_time = time.perf_counter() - t0
        if run.status == "unknown":
            run.status = {11: "unsolvable", 12: "unsolvable", 22: "memory", 23: "timeout"}.get(out.returncode, "unknown")
    return run


def translate(domain: Path, problem: Path) -> str:
    """The text of Fast Downward's output.sas for the problem (its translator alone)."""
    with tempfile.TemporaryDirectory(prefix="fd-sas-") as tmp:
        done = subprocess.run([sys.executable, str(fast_downward_script()), "--translate",
                               str(Path(domain).resolve()), str(Path(problem).resolve())],
                              cwd=tmp, capture_output=True, text=True)
        out = Path(tmp) / "output.sas"
        if done.returncode != 0 or not out.exists():
            raise RuntimeError(f"{problem}: Fast Downward's translator failed (exit {done.returncode})")
        return out.read_text()
