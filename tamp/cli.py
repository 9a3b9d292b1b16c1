"""The `tamp` command line: one entry point, a subcommand per job (see `tamp.commands`); its exit
codes are `tamp.exitcodes`."""
from __future__ import annotations

import argparse
import sys
import warnings

from planner.errors import PlanningInputError, PlanningWarning, UnsupportedFeatureError
from tamp.exitcodes import BAD_CHECKPOINT, BAD_DATASET, BAD_INPUT, INTERRUPTED, UNSUPPORTED, USAGE, help_text


def build_parser() -> argparse.ArgumentParser:
    from tamp.commands import add_parsers

    parser = argparse.ArgumentParser(prog="tamp", description="Object-centric task planning with learned "
                                     "heuristics and skills.\n\n" + help_text(),
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_parsers(parser.add_subparsers(dest="command", required=True, metavar="COMMAND"))
    return parser


def error_kinds() -> list[tuple[type, str, int]]:
    """(exception, how its line starts, exit code), most specific first: the bad-input errors that
    end a command with one line instead of a traceback."""
    from planner.hgn.checkpoint import CheckpointError
    from skills.errors import DatasetError
    from tamp.arguments import UsageError

    return [(UsageError, "error", USAGE), (CheckpointError, "bad checkpoint", BAD_CHECKPOINT), (DatasetError, "bad dataset", BAD_DATASET),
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
