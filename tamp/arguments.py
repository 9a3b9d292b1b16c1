"""Argument types, the help formatter and option groups that several subcommands share."""
from __future__ import annotations

import argparse
import collections
import math
import zlib
from pathlib import Path


class UsageError(Exception):
    """Options that parse but do not go together (or name nothing usable): one line, exit 2,
    like argparse's own usage errors."""


class HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """Descriptions as written; an option's default shown after its help, unless there is none to
    show (None, a flag's False) or the help already says it."""

    def _get_help_string(self, action):
        text = action.help or ""
        if action.default in (None, False, argparse.SUPPRESS) or "default" in text or "required" in text:
            return text
        return super()._get_help_string(action)


def positive(kind):
    """An argparse type: a finite `kind` (int or float) > 0."""
    return _finite(kind, "> 0", lambda value: value > 0, "positive")


def non_negative(kind):
    """An argparse type: a finite `kind` (int or float) >= 0."""
    return _finite(kind, ">= 0", lambda value: value >= 0, "non-negative")


def _finite(kind, bound: str, holds, adjective: str):
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a {kind.__name__}, got '{text}'")
        if not math.isfinite(value) or not holds(value):
            raise argparse.ArgumentTypeError(f"must be a finite number {bound}, got {text}")
        return value
    parse.__name__ = f"{adjective} {kind.__name__}"
    return parse


def size_range(text: str) -> list[int]:
    """'5-10' or '3,4,11' -> sizes."""
    try:
        sizes = []
        for part in text.split(","):
            lo, _, hi = part.partition("-")
            sizes += list(range(int(lo), int(hi or lo) + 1))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected sizes like 5-10 or 3,4,11, got '{text}'")
    if not sizes or min(sizes) < 1:
        raise argparse.ArgumentTypeError(f"sizes must be >= 1, got '{text}'")
    return sizes


def problem_sizes(text: str) -> list[int]:
    """`size_range` of BlocksWorld problem sizes: at least 2 blocks (1 block has one state, so no
    goal differs from the start)."""
    sizes = size_range(text)
    if min(sizes) < 2:
        raise argparse.ArgumentTypeError(f"a problem needs at least 2 blocks (one block has a single state), "
                                         f"got '{text}'")
    return sizes


def output_folder(text: str) -> Path:
    """An argparse type: a folder to write into (made if missing), not an existing file."""
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"'{text}' exists and is not a folder")
    return path


def add_subcommand(sub, name: str, help: str, description: str | None = None) -> argparse.ArgumentParser:
    """A subcommand parser with the shared formatter."""
    return sub.add_parser(name, help=help, description=description or help, formatter_class=HelpFormatter)


def add_heuristic_arguments(p: argparse.ArgumentParser) -> None:
    """--heuristic (from the registry) and the learned heuristic's --model / --hgn-steps."""
    from planner.heuristics import HEURISTICS

    p.add_argument("--heuristic", choices=sorted(HEURISTICS), default="lmcut", help="search heuristic")
    p.add_argument("--model", default=None, metavar="PATH", help="STRIPS-HGN checkpoint folder (for --heuristic hgn)")
    p.add_argument("--hgn-steps", type=positive(int), default=None, metavar="M",
                   help="message-passing steps at inference, 1..trained (default: as trained)")


def heuristic_options(args) -> dict:
    """The keyword options of `make_heuristic` for the parsed heuristic arguments; UsageError for
    --model / --hgn-steps without --heuristic hgn, or hgn without --model."""
    if args.heuristic != "hgn":
        if args.model is not None or args.hgn_steps is not None:
            raise UsageError(f"--model and --hgn-steps are for --heuristic hgn, not {args.heuristic}")
        return {}
    if args.model is None:
        raise UsageError("--heuristic hgn needs --model PATH (e.g. checkpoints/hgn-blocksworld-opt)")
    return {"model": args.model, "steps": args.hgn_steps}


def add_search_arguments(p: argparse.ArgumentParser) -> None:
    """--search (from the registry) and wastar's --weight."""
    from planner.search import ALGORITHMS

    p.add_argument("--search", choices=ALGORITHMS, default="astar", help="search algorithm")
    p.add_argument("--weight", type=positive(float), default=None, help="weight of h in wastar (default: 2)")


def search_weight(args) -> float:
    """The weight of the parsed search arguments; UsageError for --weight without --search wastar."""
    if args.weight is not None and args.search != "wastar":
        raise UsageError(f"--weight is for --search wastar, not {args.search}")
    return 2.0 if args.weight is None else args.weight


def variations_and_cubes(env: str, spec: str, cubes_text: str) -> tuple[list[str], list[str]]:
    """(the variation keys of `spec`, the cube colours of `cubes_text`) for `env`; UsageError for an
    unknown variation or a bad cube set."""
    from domains.blocksworld.tabletop import check_cubes
    from skills.commands import select_variations

    cubes = [c.strip() for c in cubes_text.split(",")]
    try:
        variations = select_variations(env, spec, cubes)
        if env == "blocks":
            check_cubes(cubes)
    except ValueError as e:
        raise UsageError(str(e))
    return variations, cubes


def chosen_variations(env: str, spec: str) -> list[str] | None:
    """The pick-place variation keys of `spec` for a detector's evaluation (None for 'all');
    UsageError for an unknown variation, or a choice on blocks, whose episodes draw their cube sets."""
    from skills.commands import select_variations

    if spec == "all":
        return None
    if env == "blocks":
        raise UsageError("--variations: blocks episodes draw their cube sets (and so their commands); "
                         "a choice of variations is for --env pick-place")
    try:
        return select_variations(env, spec)
    except ValueError as e:
        raise UsageError(f"--variations: {e}")


def holdout_variations(env: str, spec: str) -> list[str]:
    """The variation keys of a trainer's --holdout-variations: comma-separated keys or 1-based
    indices into the env's variations (for blocks those of the 4-cube scene, as eval-skill's
    --variations); UsageError for an unknown one. A blocks key may name any of the 6 colours: that
    one is checked against the data once it is loaded (by the trainer)."""
    from skills.commands import select_variations

    items = [s.strip() for s in spec.split(",") if s.strip()]
    try:
        return [key for item in items
                for key in (select_variations(env, item) if env == "pick-place" or item.isdigit() else [item])]
    except ValueError as e:
        raise UsageError(f"--holdout-variations: {e}")


def epoch_summary(summary: dict, held_out: bool) -> str:
    """A trainer's closing line on its validation losses (`summary`: best_val_loss, epochs,
    history): with held-out variations the model written is the last epoch's, so its loss on them
    comes first and the lowest is only reported."""
    if not held_out or not summary["history"]:
        return f"best validation loss {summary['best_val_loss']:.4f} after {summary['epochs']} epochs"
    losses = [h["val_loss"] for h in summary["history"]]
    lowest = min(range(len(losses)), key=losses.__getitem__)
    return (f"validation loss on the held-out variations {losses[-1]:.4f} after {summary['epochs']} epochs (the model "
            f"written; lowest {losses[lowest]:.4f} at epoch {summary['history'][lowest]['epoch']})")


def add_arm_action(p: argparse.ArgumentParser) -> None:
    """--arm-action: how a learned policy reads its arm action from its mixture (`plugin_context`
    passes it on; `skills.policy.ARM_ACTIONS`, the first the default)."""
    from skills.policy import ARM_ACTIONS

    p.add_argument("--arm-action", choices=ARM_ACTIONS, default=ARM_ACTIONS[0],
                   help="(learned policies) the arm's action: the mixture's mode (the most probable component's "
                        "mean) or its mean (the components' means weighted)")


def refuse_arm_action(policy: str, args) -> None:
    """UsageError where --arm-action names a rule other than the default for `policy`, which has
    no mixture to read it from."""
    from skills.policy import ARM_ACTIONS

    if getattr(args, "arm_action", None) not in (None, ARM_ACTIONS[0]):
        raise UsageError(f"--arm-action {args.arm_action}: the {policy} policy has no mixture; give a learned one")


def add_verbose(p: argparse.ArgumentParser) -> None:
    p.add_argument("--verbose", action="store_true", help="show the simulator's start-up warnings")


def apply_verbose(args) -> None:
    """Let robosuite's start-up warnings through when --verbose was given."""
    if getattr(args, "verbose", False):
        import skills.sim

        skills.sim.VERBOSE = True


def add_plugin_arguments(p: argparse.ArgumentParser) -> None:
    """--perception (from the registry) and --perception-model."""
    from perception import PERCEPTION

    p.add_argument("--perception", choices=list(PERCEPTION), default="ground-truth",
                   help="how the scene's facts are perceived")
    p.add_argument("--perception-model", type=Path, default=None, metavar="DIR",
                   help="checkpoint of a learned perception (default: its shipped one)")


DEMONSTRATION_SEEDS = 900_000_000  # collection uses seed * 1000003 + i: far from these for small seeds


def plugin_context(args, model: Path | None = None) -> dict:
    """The context every plug-in is made with (see `perception/__init__.py`): the named
    checkpoint, a demonstration maker (the scripted Panda on a fresh random scene at each call),
    seed, camera size and the env the run simulates (`args.env`; None where `args` names none: a
    learned policy then runs whatever env it was trained on) and the arm action rule (`add_arm_action`)."""
    seed, camera_size = getattr(args, "seed", 0), getattr(args, "camera_size", 128)
    made: collections.Counter = collections.Counter()

    def demonstration(variation, cubes, frames, size):
        """A fresh demonstration at every call (its own scene), from seeds apart from collection's:
        the k-th of a variation has the same seed whatever else this process demonstrated."""
        from skills.demonstrations import demonstrate
        made[variation] += 1
        key = zlib.crc32(variation.encode()) % 65_521
        return demonstrate(variation, cubes, seed=DEMONSTRATION_SEEDS + 1_009 * seed + 1_000 * key + made[variation],
                           frames=frames, size=size, camera_size=camera_size)

    return {"model": model, "demonstration": demonstration, "seed": seed, "camera_size": camera_size,
            "env": getattr(args, "env", None), "arm_action": getattr(args, "arm_action", None)}
