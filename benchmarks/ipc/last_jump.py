"""Where our A* + LM-cut and Fast Downward's expand different numbers of states from the same
initial value: below the last f-layer, or inside it.

With a consistent heuristic A* expands every state of f below the optimal cost C* whatever its
tie-breaking, and then states of f = C* until it pops a goal, which depends on the order ties are
met in. Fast Downward counts the first part as "Expanded until last jump" (our `tamp plan` prints
the same count). LM-cut is admissible, not consistent, so reopening can make the first part
depend on the order too, but mostly where the two counts until the last jump agree and the
totals do not, the gap is the order inside the last layer, and where they differ, the LM-cut
values of the states met before differ. To tell
whether the representation makes them differ, our A* + LM-cut also runs on Fast Downward's own
translation of the problem (`sas_task.py`: its multi-valued variables as facts, after its
relevance analysis and simplification).

The problems: those of OUT/runs.jsonl (`run.py`) that both planners solved at the same initial h
with expansions more than 10% apart. Both planners run again on each, as `run.py` runs them; the
records go to OUT/last-jump.jsonl and the table to OUT/last-jump.md.

    python benchmarks/ipc/last_jump.py --benchmarks runs/downward-benchmarks
"""
from __future__ import annotations

import json
import platform
import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: make `benchmarks` importable
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from benchmarks.ipc.run import (  # noqa: E402
    fast_downward, head_commit, ours, problem_pairs, problem_set_parser, recorded, require_checkout)
from benchmarks.ipc.sas_task import sas_task  # noqa: E402
from planner.heuristics import make_heuristic  # noqa: E402
from planner.oracle import translate  # noqa: E402
from planner.search import search  # noqa: E402

GAP = 0.1  # expansions more than this fraction of Fast Downward's apart


def gap_problems(runs: dict) -> list[tuple[str, str]]:
    """(domain, problem) of the records both planners solved at one initial h, expansions apart."""
    def apart(r):
        fd, us = r["fd"], r["ours"]
        return (fd["status"] == us["status"] == "solved" and fd["initial_h"] == us["initial_h"]
                and abs(us["expanded"] - fd["expanded"]) > GAP * fd["expanded"])
    return sorted(key for key, r in runs.items() if apart(r))


def ours_on_translation(domain: Path, problem: Path, time_limit: float) -> dict:
    """Our A* + LM-cut on Fast Downward's translation and its operator count. A
    translation we cannot read (or a failed translator) is a status "error: ..."."""
    try:
        task = sas_task(translate(domain, problem))
    except (RuntimeError, ValueError) as e:
        return {"status": f"error: {e}"}
    r = search(task, make_heuristic("lmcut", task), "astar", time_limit=time_limit)
    return {"status": r.status, "plan_cost": r.plan_cost, "expanded": r.expanded,
            "expanded_until_last_jump": r.expanded_until_last_jump, "operators": task.n_ops}


def where(fd: dict, us: dict) -> str:
    if fd["expanded_until_last_jump"] == us["expanded_until_last_jump"]:
        return "inside the last layer"
    return "below the last layer" if fd["expanded"] - fd["expanded_until_last_jump"] == \
        us["expanded"] - us["expanded_until_last_jump"] else "both"


def write_table(rows: list[dict], out: Path, command: str) -> None:
    lines = ["# A* + LM-cut: expansions until the last f-layer jump, ours and Fast Downward's", "",
             f"Command: `{command}`  ", f"Machine: {platform.machine()}, Python {platform.python_version()}; "
             f"our planner at commit {', '.join(sorted({r['ours']['commit'][:10] for r in rows}))}.", "",
             "The problems of runs.jsonl both planners solved at one initial h with expansions more than "
             f"{GAP:.0%} apart. \"until jump\": expanded before the first state of the last f-layer was popped; "
             "\"in layer\": the rest.", "",
             "| domain | problem | h0 | cost | FD until jump | FD in layer | our until jump | our in layer | gap | "
             "ours on FD's translation: until jump | in layer | operators: ours, FD's |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        fd, us = r["fd"], r["ours"]
        if "solved" != fd["status"] or "solved" != us["status"]:
            lines.append(f"| {r['domain']} | {r['problem']} | - | - | {fd['status']} | | {us['status']} | | - "
                         f"| {r['ours_on_translation']['status']} | | |")
            continue
        sas = r["ours_on_translation"]
        cells = [fd["expanded_until_last_jump"], fd["expanded"] - fd["expanded_until_last_jump"],
                 us["expanded_until_last_jump"], us["expanded"] - us["expanded_until_last_jump"], where(fd, us),
                 *((sas["expanded_until_last_jump"], sas["expanded"] - sas["expanded_until_last_jump"],
                    f"{us['operators']}, {sas['operators']}") if sas["status"] == "solved"
                   else (sas["status"], "", ""))]
        lines.append(f"| {r['domain']} | {r['problem']} | {fd['initial_h']} | {fd['plan_cost']} | "
                     + " | ".join(map(str, cells)) + " |")
    (out / "last-jump.md").write_text("\n".join(lines) + "\n")


def main() -> None:
    ap = problem_set_parser(__doc__, 30.0, "seconds per planner and problem")
    opts = ap.parse_args()
    require_checkout(ap, opts.benchmarks)
    wanted = gap_problems(recorded(opts.out / "runs.jsonl"))
    head, rows = head_commit(), []
    for domain in dict.fromkeys(d for d, _ in wanted):
        for dom_file, prob_file in problem_pairs(opts.benchmarks / domain, opts.problems):
            if (domain, prob_file.stem) in wanted:
                rows.append({"domain": domain, "problem": prob_file.stem, "time_limit": opts.time_limit,
                             "fd": fast_downward(dom_file, prob_file, opts.time_limit),
                             "ours": ours(dom_file, prob_file, opts.time_limit, head),
                             "ours_on_translation": ours_on_translation(dom_file, prob_file, opts.time_limit)})
                print(json.dumps(rows[-1]), flush=True)
    (opts.out / "last-jump.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    write_table(rows, opts.out, f"python benchmarks/ipc/last_jump.py --benchmarks {opts.benchmarks}")


if __name__ == "__main__":
    main()
