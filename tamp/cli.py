"""The `tamp` command line: one entry point, a subcommand per job (see `tamp.commands`).

Exit codes (mirroring Fast Downward's where it has one):
   0  solved / success
   1  validate: the plan is not valid
   2  bad command-line usage (argparse)
  11  unsolvable: the search exhausted the reachable state space
  22  memory limit reached
  23  time limit reached
  31  bad input: unreadable or malformed PDDL, inconsistent problem
  34  unsupported PDDL feature (requirement or construct)
  35  missing, corrupt or incompatible model checkpoint
  36  missing, unreadable or foreign episode dataset
  40  plan-and-execute: the goal was not reached in the simulated scene
 130  interrupted (Ctrl-C)
"""
from __future__ import annotations

import argparse
import sys
import warnings

from planner.errors import PlanningInputError, PlanningWarning, UnsupportedFeatureError
from tamp.exitcodes import BAD_CHECKPOINT, BAD_DATASET, BAD_INPUT, INTERRUPTED, UNSUPPORTED


def build_parser() -> argparse.ArgumentParser:
    from tamp.commands import add_parsers

    parser = argparse.ArgumentParser(prog="tamp", description="Object-centric task planning with learned "
                                     "heuristics and skills.\n" + __doc__.split("\n", 1)[1],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_parsers(parser.add_subparsers(dest="command", required=True, metavar="COMMAND"))
    return parser


def error_kinds() -> list[tuple[type, str, int]]:
    """(exception, how its line starts, exit code), most specific first: the bad-input errors that
    end a command with one line instead of a traceback."""
    from planner.hgn.checkpoint import CheckpointError
    from skills.errors import DatasetError

    return [(CheckpointError, "bad checkpoint", BAD_CHECKPOINT), (DatasetError, "bad dataset", BAD_DATASET),
            (UnsupportedFeatureError, "unsupported", UNSUPPORTED), (PlanningInputError, "error", BAD_INPUT)]


def show_warnings(command: str) -> None:
    """Print each PlanningWarning as one line on stderr (every time it is raised)."""
    default = warnings.showwarning

    def show(message, category, *rest, **kw):
        if issubclass(category, PlanningWarning):
            print(f"tamp {command}: warning: {message}", file=sys.stderr)
        else:
            default(message, category, *rest, **kw)

    warnings.simplefilter("always", PlanningWarning)
    warnings.showwarning = show


def main(argv=None) -> int:
    """Parse, run the subcommand, and turn a bad-input exception into one line and its exit code."""
    args = build_parser().parse_args(argv)
    kinds = error_kinds()
    show_warnings(args.command)
    try:
        code = args.run(args)
    except tuple(k for k, _, _ in kinds) as e:
        _, what, code = next(k for k in kinds if isinstance(e, k[0]))
        print(f"tamp {args.command}: {what}: {e}", file=sys.stderr)
    except KeyboardInterrupt:
        print(f"tamp {args.command}: interrupted", file=sys.stderr)
        code = INTERRUPTED
    sys.stdout.flush()
    return code


if __name__ == "__main__":
    sys.exit(main())
