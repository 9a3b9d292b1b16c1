"""Exit codes of the `tamp` command (Fast Downward's numbers where it has one), and what each
means: the one source of the README's table and `tamp --help` (a test checks the README)."""
SUCCESS = 0
INVALID_PLAN = 1  # tamp validate
USAGE = 2  # argparse, or options that do not go together
UNSOLVABLE = 11
OUT_OF_MEMORY = 22
OUT_OF_TIME = 23
BAD_INPUT = 31
UNSUPPORTED = 34
BAD_CHECKPOINT = 35  # missing, corrupt or incompatible model checkpoint
BAD_DATASET = 36  # missing, unreadable or foreign episode dataset
EXECUTION_FAILED = 40  # plan-and-execute did not reach the goal in the scene
INTERRUPTED = 130  # Ctrl-C

MEANING = {
    SUCCESS: "solved / success",
    INVALID_PLAN: "`tamp validate`: the plan is not valid",
    USAGE: "bad command-line usage: a bad value, or options that do not go together",
    UNSOLVABLE: "unsolvable (the reachable state space was exhausted, or the goal is unreachable even in "
                "the delete relaxation)",
    OUT_OF_MEMORY: "memory limit reached",
    OUT_OF_TIME: "time limit reached (statistics so far are still printed)",
    BAD_INPUT: "bad input: an unreadable, malformed or inconsistent PDDL file, goal, problems or results folder, "
               "or reference logs (one line: `FILE:LINE:COL: what` where the file has lines)",
    UNSUPPORTED: "unsupported PDDL requirement or construct",
    BAD_CHECKPOINT: "missing, corrupt or incompatible model checkpoint or training state "
                    "(or `--hgn-steps` outside the trained range)",
    BAD_DATASET: "missing, unreadable, foreign or mismatched episode dataset",
    EXECUTION_FAILED: "`plan-and-execute`: the goal was not reached in the simulated scene",
    INTERRUPTED: "interrupted (Ctrl-C)",
}

EXIT_OF_STATUS = {"solved": SUCCESS, "unsolvable": UNSOLVABLE, "memory": OUT_OF_MEMORY, "timeout": OUT_OF_TIME}


def markdown_table() -> str:
    """The README's exit-code table."""
    return "\n".join(["| code | meaning |", "|---|---|"] + [f"| {c} | {m} |" for c, m in MEANING.items()])


def help_text() -> str:
    """The exit codes as `tamp --help` lists them."""
    return "Exit codes (mirroring Fast Downward's where it has one):\n" + "\n".join(
        f"{c:>4}  {m.replace('`', '')}" for c, m in MEANING.items())
