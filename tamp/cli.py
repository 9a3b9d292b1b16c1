"""The `tamp` command line: one entry point, a subcommand per job.

Exit codes (mirroring Fast Downward's where it has one):
   0  solved / success
   2  bad command-line usage (argparse)
  11  unsolvable: the search exhausted the reachable state space
  22  memory limit reached
  23  time limit reached
  31  bad input: unreadable or malformed PDDL, inconsistent problem
  34  unsupported PDDL feature (requirement or construct)
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from tamp.exitcodes import BAD_INPUT, EXIT_OF_STATUS, SUCCESS, UNSUPPORTED

DESCRIPTION = __doc__


def _positive(kind):
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a {kind.__name__}, got '{text}'")
        if value <= 0:
            raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
        return value
    return parse


def _add_plan_parser(sub):
    from planner.heuristics import HEURISTICS
    from planner.search import ALGORITHMS
    p = sub.add_parser("plan", help="solve a PDDL problem", description="Ground DOMAIN/PROBLEM to STRIPS "
                       "and search for a plan. " + DESCRIPTION.split("\n", 1)[1],
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("domain", type=Path)
    p.add_argument("problem", type=Path)
    p.add_argument("--search", choices=ALGORITHMS, default="astar")
    p.add_argument("--weight", type=_positive(float), default=2.0, help="weight of h in wastar (default 2)")
    p.add_argument("--heuristic", choices=sorted(HEURISTICS), default="lmcut")
    p.add_argument("--time-limit", type=_positive(float), default=None, metavar="S",
                   help="seconds for parsing, grounding and search together")
    p.add_argument("--memory-limit", type=_positive(float), default=None, metavar="MB",
                   help="resident memory at which the search stops")
    p.add_argument("--plan-file", type=Path, default=None, metavar="F",
                   help="write the plan here (Fast Downward's format), atomically")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    p.set_defaults(run=cmd_plan)


def cmd_plan(args) -> int:
    from planner import load_task
    from planner.heuristics import make_heuristic
    from planner.search import search
    t0 = time.perf_counter()
    task = load_task(args.domain, args.problem)
    evaluator = make_heuristic(args.heuristic, task)
    result = search(task, evaluator, args.search, weight=args.weight, time_limit=args.time_limit,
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
            print(f"Initial heuristic value for {args.heuristic}: {_fmt_h(result.initial_h)}")
        print("\n".join(result.plan))
        print("\n".join(result.fd_lines()))
    return EXIT_OF_STATUS[result.status]


def _fmt_h(h: float) -> str:
    return "infinity" if h == float("inf") else str(int(h))


def write_plan(path: Path, plan: list[str], cost: int, unit_cost: bool) -> None:
    """Write a plan as Fast Downward does, via a temporary file and rename."""
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    tmp.write_text("".join(a + "\n" for a in plan) + f"; cost = {cost} ({'unit cost' if unit_cost else 'general cost'})\n")
    os.replace(tmp, path)


def _add_validate_parser(sub):
    p = sub.add_parser("validate", help="check a plan against a PDDL problem")
    p.add_argument("domain", type=Path)
    p.add_argument("problem", type=Path)
    p.add_argument("plan", type=Path)
    p.set_defaults(run=cmd_validate)


def cmd_validate(args) -> int:
    from planner import PlanningInputError, load_task
    from planner.validate import read_plan, validate
    task = load_task(args.domain, args.problem)
    try:
        plan = read_plan(args.plan)
    except (OSError, UnicodeDecodeError) as e:
        raise PlanningInputError(f"cannot read plan file: {getattr(e, 'strerror', None) or e}", str(args.plan))
    report = validate(task, plan)
    print(report)
    return SUCCESS if report.valid else 1


def _add_plan_and_execute_parser(sub):
    from domains import DEFAULT_SCENE_PROBLEM
    p = sub.add_parser("plan-and-execute", help="perceive, plan, execute skills, check, re-plan",
                       description="Plan a tabletop scene and execute it with the learned skills.")
    p.add_argument("--problem", type=Path, default=DEFAULT_SCENE_PROBLEM,
                   help="PDDL problem of the scene (default: the bundled default scene)")
    p.add_argument("--heuristic", default="lmcut")
    p.add_argument("--time-limit", type=_positive(float), default=60.0)
    p.set_defaults(run=cmd_plan_and_execute)


def cmd_plan_and_execute(args) -> int:
    from domains import BLOCKSWORLD_DOMAIN
    from planner import load_task
    from planner.heuristics import make_heuristic
    from planner.search import search
    task = load_task(BLOCKSWORLD_DOMAIN, args.problem)
    result = search(task, make_heuristic(args.heuristic, task), "astar", time_limit=args.time_limit,
                    heuristic_name=args.heuristic)
    print(f"Scene {task.describe()}")
    print("\n".join(result.plan))
    print("\n".join(result.fd_lines()))
    if result.solved:
        skills = [" then ".join(result.plan[i:i + 2]) for i in range(0, len(result.plan), 2)]
        print(f"{len(skills)} pick-and-place skill(s) to execute:")
        for i, s in enumerate(skills, 1):
            print(f"  {i}. {s}")
        print("Execution: the simulated scene, COD perception and OCCP skills are not built yet; "
              "stopping after planning.")
    return EXIT_OF_STATUS[result.status]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="tamp", description="Object-centric task planning with learned "
                                     "heuristics and skills.\n" + DESCRIPTION.split("\n", 1)[1],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_plan_parser(sub)
    _add_validate_parser(sub)
    _add_plan_and_execute_parser(sub)
    return parser


def main(argv=None) -> int:
    from planner.errors import PlanningInputError, UnsupportedFeatureError
    args = build_parser().parse_args(argv)
    try:
        code = args.run(args)
    except UnsupportedFeatureError as e:
        print(f"tamp {args.command}: unsupported: {e}", file=sys.stderr)
        code = UNSUPPORTED
    except PlanningInputError as e:
        print(f"tamp {args.command}: error: {e}", file=sys.stderr)
        code = BAD_INPUT
    except KeyboardInterrupt:
        print(f"tamp {args.command}: interrupted", file=sys.stderr)
        code = 130
    sys.stdout.flush()
    return code


if __name__ == "__main__":
    sys.exit(main())
