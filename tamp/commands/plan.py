"""`tamp plan`: ground a PDDL problem to STRIPS and search for a plan."""
from __future__ import annotations

import json
import time
from pathlib import Path

from tamp.arguments import (add_heuristic_arguments, add_search_arguments, add_subcommand, heuristic_options,
                            positive, search_weight)
from tamp.exitcodes import EXIT_OF_STATUS


def add_parser(sub) -> None:

    p = add_subcommand(sub, "plan", "solve a PDDL problem",
                       "Ground DOMAIN/PROBLEM to STRIPS and search for a plan; print it with Fast Downward's "
                       "statistics lines (exit codes: see `tamp --help`).")
    p.add_argument("domain", type=Path, help="PDDL domain file")
    p.add_argument("problem", type=Path, help="PDDL problem file")
    add_search_arguments(p)
    add_heuristic_arguments(p)
    p.add_argument("--time-limit", type=positive(float), default=None, metavar="S",
                   help="seconds for parsing, grounding and search together (default: none)")
    p.add_argument("--memory-limit", type=positive(float), default=None, metavar="MB",
                   help="resident memory at which the search stops (default: none)")
    p.add_argument("--plan-file", type=Path, default=None, metavar="F",
                   help="write the plan here (Fast Downward's format), atomically")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    p.set_defaults(run=run)


def run(args) -> int:
    from planner import load_task
    from planner.heuristics import make_heuristic
    from planner.search import search
    from planner.validate import write_plan

    t0 = time.perf_counter()
    options, weight = heuristic_options(args), search_weight(args)  # usage errors before any work
    task = load_task(args.domain, args.problem)
    evaluator = make_heuristic(args.heuristic, task, **options)
    result = search(task, evaluator, args.search, weight=weight, time_limit=args.time_limit,
                    memory_limit_mb=args.memory_limit, heuristic_name=args.heuristic, start_time=t0)
    if args.plan_file and result.solved:
        write_plan(args.plan_file, result.plan, result.plan_cost, task.unit_cost)
    if args.json:
        out = result.to_json()
        out["task"] = {"name": task.name, "facts": task.n_facts, "operators": task.n_ops}
        print(json.dumps(out))
    else:
        print(f"Task {task.describe()}")
        if result.initial_h is not None:
            print(f"Initial heuristic value for {args.heuristic}: {format_h(result.initial_h)}")
        print("\n".join(result.plan))
        print("\n".join(result.fd_lines()))
    return EXIT_OF_STATUS[result.status]


def format_h(h: float) -> str:
    return "infinity" if h == float("inf") else (str(int(h)) if h == int(h) else f"{h:.4f}")
