"""Where our initial LM-cut value differs from Fast Downward's: the supporter tie-breaking.

On the problems of `run.py` (the first problems of one version of each optimal-STRIPS domain of
the Fast Downward benchmark collection), the initial LM-cut value of the bundled Fast Downward
(`astar(lmcut(...), bound=0)`, which evaluates the initial state and stops) and ours, under the
four settings of the two tie-breaking options (`goal_zone_detection`, `border_detection`; both on
is the default of both planners). Each problem appends a line to OUT/tie-breaking.jsonl (a rerun
resumes; a problem already recorded is not run again, whatever commit it ran at: delete the file to
start over); OUT/tie-breaking.md is rewritten from all of them.

    python benchmarks/ipc/tie_breaking.py --benchmarks runs/downward-benchmarks --problems 2
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: make `benchmarks` importable
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from benchmarks.ipc.run import (  # noqa: E402
    REPO, head_commit, problem_pairs, problem_set_parser, recorded, require_checkout)
from planner.oracle import run_fast_downward  # noqa: E402

SETTINGS = ((False, False), (True, False), (False, True), (True, True))


def label(goal_zone: bool, border: bool) -> str:
    return {(False, False): "neither", (True, False): "goal zone", (False, True): "border",
            (True, True): "both"}[(goal_zone, border)]


def fd_initial_h(domain: Path, problem: Path, goal_zone: bool, border: bool, limit: float) -> int | None:
    search = (f"astar(lmcut(goal_zone_detection={str(goal_zone).lower()}, "
              f"border_detection={str(border).lower()}), bound=0)")
    return run_fast_downward(domain, problem, time_limit=limit, options=["--search", search]).initial_h


def our_initial_h(domain: Path, problem: Path, limit: float) -> list | str:
    """Our four values, computed in a child process (grounding can be slow) that prints them."""
    code = ("import json, sys; from planner.pddl import load_task; from planner.heuristics.lmcut import LMCut; "
            "t = load_task(sys.argv[1], sys.argv[2]); s = t.initial_state(); "
            f"print(json.dumps([float(LMCut(t, g, b)(s)[0]) for g, b in {SETTINGS!r}]))")
    try:
        done = subprocess.run([sys.executable, "-c", code, str(domain), str(problem)], capture_output=True,
                              text=True, cwd=REPO, timeout=limit)
    except subprocess.TimeoutExpired:
        return "timeout"
    if done.returncode != 0:
        return "error: " + (done.stderr.strip().splitlines() or ["?"])[-1][:120]
    return [None if v == float("inf") else int(v) for v in json.loads(done.stdout.strip().splitlines()[-1])]


def write_table(rows: list[dict], out: Path, command: str) -> None:
    valued = [r for r in rows if isinstance(r["ours"], list) and None not in r["fd"] + r["ours"]]
    lines = ["# Initial LM-cut value: ours and Fast Downward's, by tie-breaking setting", "",
             f"Command: `{command}`  ", f"Our planner at commit {', '.join(sorted({r['commit'][:10] for r in rows}))}.",
             "", f"{len(valued)} of {len(rows)} problems have all eight values (the others miss some: a time-out, "
             "an error such as a construct outside our fragment, or a dead end). Problems where our value "
             "equals Fast Downward's, per setting:", "", "| setting | equal | ours lower | ours higher |",
             "|---|---|---|---|"]
    for i, (g, b) in enumerate(SETTINGS):
        pairs = [(r["ours"][i], r["fd"][i]) for r in valued]
        lines.append(f"| {label(g, b)} | {sum(o == f for o, f in pairs)} | {sum(o < f for o, f in pairs)} | "
                     f"{sum(o > f for o, f in pairs)} |")
    lines += ["", "| domain | problem | " + " | ".join(f"FD {label(*s)} | ours {label(*s)}" for s in SETTINGS) +
              " | commit |", "|---|---|" + "---|---|" * len(SETTINGS) + "---|"]
    for r in rows:
        ours = r["ours"] if isinstance(r["ours"], list) else [r["ours"].split(":")[0]] * len(SETTINGS)
        cells = [f"{'-' if f is None else f} | {'-' if o is None else o}" for f, o in zip(r["fd"], ours)]
        lines.append(f"| {r['domain']} | {r['problem']} | " + " | ".join(cells) + f" | {r['commit'][:10]} |")
    (out / "tie-breaking.md").write_text("\n".join(lines) + "\n")


def main() -> None:
    ap = problem_set_parser(__doc__, 60.0, "seconds per planner, problem and setting")
    opts = ap.parse_args()
    require_checkout(ap, opts.benchmarks)
    opts.out.mkdir(parents=True, exist_ok=True)
    runs = opts.out / "tie-breaking.jsonl"
    done = recorded(runs)
    domains = opts.domains.split(",")
    head = head_commit()
    for domain in domains:
        for dom_file, prob_file in problem_pairs(opts.benchmarks / domain, opts.problems):
            key = (domain, prob_file.stem)
            if key in done:
                continue
            done[key] = {"domain": domain, "problem": prob_file.stem, "commit": head,
                         "fd": [fd_initial_h(dom_file, prob_file, g, b, opts.time_limit) for g, b in SETTINGS],
                         "ours": our_initial_h(dom_file, prob_file, opts.time_limit)}
            with open(runs, "a") as f:
                f.write(json.dumps(done[key]) + "\n")
            print(json.dumps(done[key]), flush=True)
    rows = sorted((r for r in done.values() if r["domain"] in domains),
                  key=lambda r: (domains.index(r["domain"]), r["problem"]))
    write_table(rows, opts.out, " ".join(["python benchmarks/ipc/tie_breaking.py", *sys.argv[1:]]))


if __name__ == "__main__":
    main()
