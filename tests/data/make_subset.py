"""Rebuild tests/data/reference/blocksworld/ from the full reference set.

    python tests/data/make_subset.py [SOURCE]

SOURCE is the folder holding blocksworld/ (default: $TAMP_REFERENCE, else
../shared/reference beside the repository). The subset is the problems the
tests name, their summary.csv and optimal.csv rows, and the few logs the tests
parse. Files and optimal.csv's lines are copied unchanged; the summary keeps
only the columns the tests and `benchmarks.report.load_reference` read.
"""
import csv
import os
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
OUT = HERE / "reference" / "blocksworld"

# two or three per size for 3-8 blocks, one of 9 and 10; 12-14 for the time-out and log tests
PROBLEMS = ["bw-03-00", "bw-03-01", "bw-04-01", "bw-04-03", "bw-05-00", "bw-05-02",
            "bw-06-01", "bw-06-02", "bw-06-03", "bw-07-02", "bw-07-03", "bw-07-04",
            "bw-08-00", "bw-08-01", "bw-09-03", "bw-10-00", "bw-12-00", "bw-13-07", "bw-14-00"]
LOGS = ["bw-05-00.astar-lmcut", "bw-05-00.astar-hmax", "bw-06-01.astar-hmax",
        "bw-13-07.astar-lmcut", "bw-14-00.astar-hmax"]
SUMMARY_COLUMNS = ["problem", "blocks", "config", "solved", "plan_length", "expanded", "evaluated",
                   "generated", "search_time", "initial_h"]


def main(source: Path) -> None:
    src = source / "blocksworld"
    if not (src / "problems" / "domain.pddl").exists():
        sys.exit(f"no reference set at {src}")
    if OUT.exists():
        shutil.rmtree(OUT)
    (OUT / "problems").mkdir(parents=True)
    (OUT / "scorpion" / "logs").mkdir(parents=True)
    for name in ["domain"] + PROBLEMS:
        shutil.copy(src / "problems" / f"{name}.pddl", OUT / "problems")
    for name in LOGS:
        shutil.copy(src / "scorpion" / "logs" / f"{name}.log", OUT / "scorpion" / "logs")
    keep = set(PROBLEMS)
    with open(src / "scorpion" / "summary.csv") as f, open(OUT / "scorpion" / "summary.csv", "w", newline="") as g:
        w = csv.DictWriter(g, SUMMARY_COLUMNS, extrasaction="ignore", lineterminator="\r\n")  # as the source
        w.writeheader()
        w.writerows(r for r in csv.DictReader(f) if r["problem"] in keep)
    with open(src / "optimal.csv", newline="") as f, open(OUT / "optimal.csv", "w", newline="") as g:
        lines = f.readlines()  # the lines unchanged (CRLF), header first
        g.writelines(lines[:1] + [line for line in lines[1:] if line.split(",")[0] in keep])
    print(f"wrote {OUT}")


if __name__ == "__main__":
    default = Path(os.environ.get("TAMP_REFERENCE", REPO.parent / "shared" / "reference"))
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else default)
