"""Exit codes of the `tamp` command (Fast Downward's numbers where it has one)."""
SUCCESS = 0
INVALID_PLAN = 1  # tamp validate
USAGE = 2  # argparse
UNSOLVABLE = 11
OUT_OF_MEMORY = 22
OUT_OF_TIME = 23
BAD_INPUT = 31
UNSUPPORTED = 34
BAD_CHECKPOINT = 35  # missing, corrupt or incompatible model checkpoint
BAD_DATASET = 36  # missing, unreadable or foreign episode dataset
EXECUTION_FAILED = 40  # plan-and-execute did not reach the goal in the scene
INTERRUPTED = 130  # Ctrl-C

EXIT_OF_STATUS = {"solved": SUCCESS, "unsolvable": UNSOLVABLE, "memory": OUT_OF_MEMORY, "timeout": OUT_OF_TIME}
