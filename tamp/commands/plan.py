"""`tamp plan`: ground a PDDL problem to STRIPS and search for a plan."""
from __future__ import annotations

import json
import signal
import time
from contextlib import contextmanager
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
    try:
        with alarm(args.time_limit):  # the search checks the limit itself; parsing and grounding cannot
            task = load_task(args.domain, args.problem)
            evaluator = make_heuristic(args.heuristic, task, **options)
    except TimeLimitReached:
        return _timed_out_before_search(args, time.perf_counter() - t0)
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


REPEAT_S = 0.05


class TimeLimitReached(BaseException):
    """Raised by `alarm`; a BaseException, so that no parser's `except Exception` turns it into a
    parse error."""


@contextmanager
def alarm(seconds: float | None):
    """Raise TimeLimitReached in the main thread once `seconds` (None: never) have passed inside,
    and again every REPEAT_S after that until the block is left: a signal handler's exception that
    lands in a weakref callback or a finaliser is printed and dropped by Python, not propagated."""
    if seconds is None:
        yield
        return

    def expired(signum, frame):
        raise TimeLimitReached

    previous = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, seconds, REPEAT_S)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _timed_out_before_search(args, seconds: float) -> int:
    """Report a time-out during parsing, grounding or heuristic set-up, as a search time-out is."""
    from planner.search import SearchResult

    result = SearchResult("timeout", total_time=seconds, heuristic=args.heuristic, algorithm=args.search)
    if args.json:
        print(json.dumps({**result.to_json(), "task": None}))
    else:
        print(f"Time limit reached while parsing and grounding ({seconds:.1f} s).")
        print("\n".join(result.fd_lines()))
    return EXIT_OF_STATUS[result.status]


def format_h(h: float) -> str:
    return "infinity" if h == float("inf") else (str(int(h)) if h == int(h) else f"{h:.4f}")
