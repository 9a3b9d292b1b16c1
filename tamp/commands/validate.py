"""`tamp validate`: check a plan file against a PDDL problem."""
from __future__ import annotations

from pathlib import Path

from tamp.arguments import add_subcommand
from tamp.exitcodes import INVALID_PLAN, SUCCESS


def add_parser(sub) -> None:
    p = add_subcommand(sub, "validate", "check a plan against a PDDL problem",
                       "Apply PLAN (one action per line, Fast Downward's format) from the initial state; "
                       "exit 0 if it is applicable and reaches the goal, 1 otherwise.")
    p.add_argument("domain", type=Path, help="PDDL domain file")
    p.add_argument("problem", type=Path, help="PDDL problem file")
    p.add_argument("plan", type=Path, help="plan file")
    p.set_defaults(run=run)


def run(args) -> int:
    from planner import load_task
    from planner.validate import read_plan, validate

    task = load_task(args.domain, args.problem)
    report = validate(task, read_plan(args.plan))
    print(report)
    return SUCCESS if report.valid else INVALID_PLAN
