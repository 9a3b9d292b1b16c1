"""`tamp benchmark`: run (problem, configuration) pairs; `tamp benchmark report`: the tables."""
from __future__ import annotations

import os
import platform
import shlex
import sys
from pathlib import Path

from tamp.arguments import UsageError, add_subcommand, output_folder, positive, size_range
from tamp.exitcodes import SUCCESS


def add_parser(sub) -> None:
    from planner.search import ALGORITHMS

    p = add_subcommand(sub, "benchmark", "run heuristic benchmarks; 'benchmark report' makes the tables",
                       "Run every (problem, configuration) pair of PROBLEMS (a folder with domain.pddl) in worker "
                       "processes, appending one JSON line per run to OUT/runs.jsonl; a rerun skips finished "
                       "pairs. 'tamp benchmark report RESULTS' writes the tables.")
    p.add_argument("--problems", type=Path, help="folder of problems with domain.pddl (required)")
    p.add_argument("--heuristics", default="hmax,hadd,lmcut",
                   help="comma-separated; learned: hgn:PATH@M (M message-passing steps)")
    p.add_argument("--search", choices=ALGORITHMS, default="astar", help="search algorithm")
    p.add_argument("--time-limit", type=positive(float), default=300, metavar="S", help="seconds per run")
    p.add_argument("--memory-limit", type=positive(float), default=None, metavar="MB",
                   help="resident memory per run (default: none)")
    p.add_argument("--jobs", type=positive(int), default=1, help="runs at the same time")
    p.add_argument("--executor", choices=["local", "ray"], default="local", help="where runs execute")
    p.add_argument("--address", default=None, help="Ray cluster address HOST:PORT (default: start a local Ray)")
    p.add_argument("--out", type=output_folder, help="results folder (required)")
    p.set_defaults(run=run)
    nested = p.add_subparsers(dest="action", metavar="{report}")
    r = add_subcommand(nested, "report", "write the tables, CSVs and plots of a results folder")
    r.add_argument("results", type=Path, help="the results folder with runs.jsonl")
    r.add_argument("--out", dest="report_out", type=Path, default=None,
                   help="output folder (default: RESULTS)")
    r.add_argument("--reference", type=Path, default=None,
                   help="Fast Downward / Scorpion logs folder or summary.csv to compare against")
    r.add_argument("--in-distribution", type=size_range, default="5-10", help="sizes the models were trained on")
    r.add_argument("--title", default="Heuristic benchmark", help="the report's title")
    r.add_argument("--solved-by", default=None, metavar="CONFIG",
                   help="also time and plan length on the problems this configuration solved, e.g. "
                        "hgn-blocksworld-opt@1 for the thesis' Tables 5.7 / 5.8 (default: none)")
    r.set_defaults(run=run_report)


def run(args) -> int:
    from benchmarks.runner import ResultsBusy, parse_configurations, results_lock, run_benchmark
    from planner.errors import PlanningInputError
    from planner.hgn.checkpoint import CheckpointError, read_config

    if args.problems is None or args.out is None:
        raise UsageError("tamp benchmark needs --problems DIR and --out DIR")
    if not (args.problems / "domain.pddl").exists():
        raise PlanningInputError("no domain.pddl in the problems folder", str(args.problems))
    try:
        configs = parse_configurations(args.heuristics, args.search)
    except ValueError as e:
        raise UsageError(f"--heuristics: {e}")
    for c in configs:
        if c.model:  # a bad model or step count fails here, once, not in every run
            trained = read_config(c.model)["model"].get("steps")
            if c.steps and trained and c.steps > trained:
                raise CheckpointError(f"--heuristics {c.name}: --hgn-steps {c.steps} outside the trained range "
                                      f"1..{trained}", str(c.model))
    try:
        with results_lock(args.out):
            new = run_benchmark(args.problems, configs, args.out, args.time_limit, args.memory_limit, args.jobs,
                                args.executor, args.address)
    except ResultsBusy:
        raise UsageError(f"another tamp benchmark is writing to {args.out} (it holds {args.out / '.lock'})") from None
    print(f"{len(new)} runs appended to {args.out / 'runs.jsonl'}")
    return SUCCESS


def run_report(args) -> int:
    from benchmarks.report import UnknownConfiguration, write_report
    from planner.errors import PlanningInputError

    if not (args.results / "runs.jsonl").exists():
        raise PlanningInputError("no runs.jsonl in the results folder", str(args.results))
    if args.reference is not None and not args.reference.exists():
        raise PlanningInputError("reference logs not found", str(args.reference))
    machine = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    command = shlex.join(["tamp", *sys.argv[1:]]) if sys.argv[0].endswith("tamp") else None
    try:
        report = write_report(args.results, args.report_out, args.reference,
                              (min(args.in_distribution), max(args.in_distribution)), args.title, command, machine,
                              args.solved_by)
    except UnknownConfiguration as e:
        raise UsageError(f"--solved-by: {e}") from None
    print(f"wrote {report}")
    return SUCCESS
