"""The subcommands of `tamp`, one module each with `add_parser(subparsers)` and `run(args) -> exit code`.

Adding one: a module here and its name in COMMANDS (the order of `tamp --help`)."""
from importlib import import_module

COMMANDS = ["plan", "validate", "plan_and_execute", "generate", "train_gnn", "benchmark", "collect", "train_cod", "eval_cod",
            "perceive", "train_policy", "eval_skill"]


def add_parsers(subparsers) -> None:
    for name in COMMANDS:
        import_module(f"tamp.commands.{name}").add_parser(subparsers)
