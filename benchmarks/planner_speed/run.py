"""Planner speed: this project's A* against pyperplan and the bundled Fast Downward.

Runs A* with LM-cut and h_add on reference BlocksWorld problems with three
planners, one process per run, appending one JSON line per finished run to
RESULTS/runs.jsonl (a rerun skips finished runs), then writes RESULTS/table.md:
expansions per second (expanded / search time, partial counts on time-outs)
and search time per problem, per size and planner, and the speed ratios.

    python benchmarks/planner_speed/run.py --sizes 6,8,10,11,12 --per-size 5 \
        --time-limit 60 --pyperplan-time-limit 30 --out benchmarks/planner_speed/results
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
DEFAULT_REFERENCE = REPO.parent / "shared" / "reference" / "blocksworld" / "problems"
PLANNERS = ("tamp", "fast-downward", "pyperplan")
HEURISTICS = ("lmcut", "hadd")
FD_CONFIG = {"lmcut": "astar-lmcut", "hadd": "astar-hadd"}


def run_tamp(domain, problem, heuristic, limit):
    out = subprocess.run([sys.executable, "-m", "tamp.cli", "plan", str(domain), str(problem), "--heuristic",
                          heuristic, "--time-limit", str(limit), "--json"], capture_output=True, text=True)
    r = json.loads(out.stdout)
    return {k: r[k] for k in ("status", "plan_length", "expanded", "evaluated", "search_time", "total_time")}


def run_fd(domain, problem, heuristic, limit):
    from planner.oracle import run_fast_downward
    r = run_fast_downward(domain, problem, FD_CONFIG[heuristic], time_limit=limit)
    search_time = r.search_time if r.search_time is not None else r.wall_time
    return {"status": r.status, "plan_length": r.plan_length, "expanded": r.expanded, "evaluated": r.evaluated,
            "search_time": search_time, "total_time": r.total_time or r.wall_time}


def run_pyperplan(domain, problem, heuristic, limit):
    out = subprocess.run([sys.executable, __file__, "--pyperplan-worker", str(domain), str(problem), heuristic,
                          str(limit)], capture_output=True, text=True, timeout=limit * 3 + 60)
    return json.loads(out.stdout)


def pyperplan_worker(domain, problem, heuristic, limit):
    """Run pyperplan's A* in this process, counting expansions (goal tests) until the limit."""
    from pyperplan.heuristics.lm_cut import LmCutHeuristic
    from pyperplan.heuristics.relaxation import hAddHeuristic
    from pyperplan.planner import _ground, _parse
    from pyperplan.search import astar_search
    task = _ground(_parse(domain, problem))
    h = {"lmcut": LmCutHeuristic, "hadd": hAddHeuristic}[heuristic](task)
    counts = {"expanded": 0, "evaluated": 0}
    goal_reached, h_call = task.goal_reached, h.__call__

    def counting_goal(state):
        counts["expanded"] += 1
        return goal_reached(state)

    def counting_h(node):
        counts["evaluated"] += 1
        return h_call(node)

    task.goal_reached = counting_goal

    def alarm(*_):
        raise TimeoutError

    signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, limit)
    t0 = time.perf_counter()
    try:
        plan = astar_search(task, counting_h)
        status = "solved" if plan is not None else "unsolvable"
    except TimeoutError:
        plan, status = None, "timeout"
    elapsed = time.perf_counter() - t0
    signal.setitimer(signal.ITIMER_REAL, 0)
    print(json.dumps({"status": status, "plan_length": len(plan) if plan else None, **counts,
                      "search_time": elapsed, "total_time": elapsed}))


RUNNERS = {"tamp": run_tamp, "fast-downward": run_fd, "pyperplan": run_pyperplan}


def select_problems(problems_dir: Path, sizes, per_size):
    return [problems_dir / f"bw-{n:02d}-{i:02d}.pddl" for n in sizes for i in range(per_size)
            if (problems_dir / f"bw-{n:02d}-{i:02d}.pddl").exists()]


def run_all(args):
    args.out.mkdir(parents=True, exist_ok=True)
    runs_file = args.out / "runs.jsonl"
    done = set()
    if runs_file.exists():
        for line in runs_file.read_text().splitlines():
            r = json.loads(line)
            done.add((r["problem"], r["planner"], r["heuristic"]))
    domain = args.problems / "domain.pddl"
    todo = [(p, pl, h) for p in select_problems(args.problems, args.sizes, args.per_size)
            for pl in args.planners for h in args.heuristics if (p.stem, pl, h) not in done]
    for i, (problem, planner, heuristic) in enumerate(todo, 1):
        limit = args.pyperplan_time_limit if planner == "pyperplan" else args.time_limit
        result = RUNNERS[planner](domain, problem, heuristic, limit)
        result.update(problem=problem.stem, blocks=int(problem.stem.split("-")[1]), planner=planner,
                      heuristic=heuristic, time_limit=limit)
        with open(runs_file, "a") as f:
            f.write(json.dumps(result) + "\n")
        print(f"[{i}/{len(todo)}] {problem.stem} {planner} {heuristic}: {result['status']} "
              f"{result['expanded']} expanded in {result['search_time']:.2f}s", flush=True)
    write_table(runs_file, args.out / "table.md", this_command())


def this_command() -> str:
    return " ".join(["python", "benchmarks/planner_speed/run.py", *sys.argv[1:]])


def recorded_command(table_file: Path) -> str | None:
    """The command an existing table names (the runs' command, which --table-only keeps)."""
    if not table_file.exists():
        return None
    for line in table_file.read_text().splitlines():
        if line.startswith("Command: `"):
            return line[len("Command: `"):].rstrip().rstrip("`")
    return None


def _rate(r):
    return r["expanded"] / r["search_time"] if r.get("expanded") and r.get("search_time") else None


def _mean(xs):
    xs = [x for x in xs if x is not None]
    return statistics.mean(xs) if xs else None


def write_table(runs_file: Path, table_file: Path, command: str) -> None:
    """The table of the runs in `runs_file`, made by `command`."""
    runs = [json.loads(l) for l in runs_file.read_text().splitlines()]
    sizes = sorted({r["blocks"] for r in runs})
    lines = ["# Planner speed: A* on reference BlocksWorld problems", "",
             f"Command: `{command}`  ",
             f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
             f"Python {platform.python_version()}, one run at a time.  ",
             "Expansions per second = expanded / search time of each run (time-outs count with their "
             "partial expansions), averaged over the problems of a size; time = mean search time per "
             "problem (time-outs count at the limit); solved = problems solved within the limit.", ""]
    for h in HEURISTICS:
        group = [r for r in runs if r["heuristic"] == h]
        if not group:
            continue
        planners = [p for p in PLANNERS if any(r["planner"] == p for r in group)]
        head = "| blocks | " + " | ".join(f"{p} exp/s | {p} time (s) | {p} solved" for p in planners)
        ratio_cols = [p for p in planners if p != "tamp"]
        head += "".join(f" | tamp / {p} exp/s" for p in ratio_cols) + " |"
        lines += [f"## A* + {h}", "", head, "|" + "---|" * (head.count("|") - 1)]
        for n in sizes:
            row, rates = [f"| {n}"], {}
            for p in planners:
                rs = [r for r in group if r["planner"] == p and r["blocks"] == n]
                rates[p] = _mean([_rate(r) for r in rs])
                t = _mean([r["search_time"] if r["status"] == "solved" else r["time_limit"] for r in rs])
                row += [f"{rates[p]:,.0f}" if rates[p] else "-", f"{t:.3f}" if t is not None else "-",
                        f"{sum(r['status'] == 'solved' for r in rs)}/{len(rs)}"]
            for p in ratio_cols:
                ok = rates.get("tamp") and rates.get(p)
                row.append(f"{rates['tamp'] / rates[p]:.2f}x" if ok else "-")
            lines.append(" | ".join(row) + " |")
        lines.append("")
    table_file.write_text("\n".join(lines))
    print(f"wrote {table_file}")


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--pyperplan-worker":
        domain, problem, heuristic, limit = sys.argv[2:6]
        return pyperplan_worker(domain, problem, heuristic, float(limit))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--problems", type=Path, default=DEFAULT_REFERENCE)
    ap.add_argument("--sizes", type=lambda s: [int(x) for x in s.split(",")], default=[6, 8, 10, 11, 12])
    ap.add_argument("--per-size", type=int, default=5)
    ap.add_argument("--planners", type=lambda s: s.split(","), default=list(PLANNERS))
    ap.add_argument("--heuristics", type=lambda s: s.split(","), default=list(HEURISTICS))
    ap.add_argument("--time-limit", type=float, default=60)
    ap.add_argument("--pyperplan-time-limit", type=float, default=30)
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    ap.add_argument("--table-only", action="store_true", help="rewrite the table from runs.jsonl")
    args = ap.parse_args()
    if "pyperplan" in args.planners and not args.table_only and importlib.util.find_spec("pyperplan") is None:
        ap.error("pyperplan is not installed: pip install '.[bench]' (or --planners tamp,fast-downward)")
    if args.table_only:
        table = args.out / "table.md"
        write_table(args.out / "runs.jsonl", table, recorded_command(table) or this_command())
    else:
        run_all(args)


if __name__ == "__main__":
    main()
