"""Real competition domains: A* + LM-cut, ours beside the bundled Fast Downward, on the first
problems of one version of each domain of the optimal STRIPS track of the Fast Downward benchmark
collection (github.com/aibasel/downward-benchmarks; pass a checkout with --benchmarks).

Per problem: status, plan cost, initial h and expansions of both planners. Each finished pair
appends a line to OUT/runs.jsonl, so a rerun resumes; OUT/table.md is rewritten every time from
all the recorded runs of the chosen domains. Each record names the commit our planner ran at;
`--rerun-ours` runs our planner again where its record comes from other planner code (planner/,
tamp/) than HEAD's; Fast Downward's record is kept if its time limit is the same. The newest
line of a problem wins.

    git clone https://github.com/aibasel/downward-benchmarks runs/downward-benchmarks
    python benchmarks/ipc/run.py --benchmarks runs/downward-benchmarks --problems 2 --time-limit 30
"""
from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
from pathlib import Path

from planner.oracle import run_fast_downward

REPO = Path(__file__).resolve().parents[2]
DOMAINS = ("airport", "barman-opt14-strips", "blocks", "childsnack-opt14-strips", "data-network-opt18-strips",
           "depot", "driverlog", "elevators-opt11-strips", "floortile-opt14-strips", "freecell",
           "ged-opt14-strips", "grid", "gripper", "hiking-opt14-strips", "logistics00", "miconic", "movie",
           "mprime", "mystery", "nomystery-opt11-strips", "openstacks-opt14-strips",
           "organic-synthesis-opt18-strips", "parcprinter-opt11-strips", "parking-opt14-strips", "pathways",
           "pegsol-opt11-strips", "petri-net-alignment-opt18-strips", "pipesworld-notankage",
           "pipesworld-tankage", "psr-small", "rovers", "satellite", "scanalyzer-opt11-strips",
           "snake-opt18-strips", "sokoban-opt11-strips", "spider-opt18-strips", "storage", "termes-opt18-strips",
           "tetris-opt14-strips", "tidybot-opt14-strips", "tpp", "transport-opt14-strips", "trucks-strips",
           "visitall-opt14-strips", "woodworking-opt11-strips", "zenotravel")


def problem_pairs(folder: Path, count: int) -> list[tuple[Path, Path]]:
    """The first `count` (domain file, problem file) pairs of a domain folder, sorted by name (a
    problem's own `pNN-domain.pddl` / `domain_pNN.pddl` / `domain-pNN.pddl` where the folder has no `domain.pddl`)."""
    problems = sorted(p for p in folder.glob("*.pddl") if "domain" not in p.name)[:count]
    pairs = []
    for p in problems:
        for name in ("domain.pddl", f"{p.stem.split('-')[0]}-domain.pddl", f"domain_{p.stem}.pddl",
                     f"domain-{p.stem}.pddl", f"{p.stem}-domain.pddl"):
            if (folder / name).exists():
                pairs.append((folder / name, p))
                break
    return pairs


def head_commit() -> str:
    """The full hash of HEAD, with "-dirty" if the planner's code (planner/, tamp/) has uncommitted changes."""
    def git(*args):
        return subprocess.run(["git", *args], capture_output=True, text=True, cwd=REPO).stdout.strip()
    head = git("rev-parse", "HEAD") or "unknown"
    return head + ("-dirty" if git("status", "--porcelain", "--", "planner", "tamp") else "")


def same_planner(recorded: str | None, head: str) -> bool:
    """True if our planner's code (planner/, tamp/) is the same at the recorded commit as at HEAD
    (never for a record without a commit or with uncommitted code on either side)."""
    if not recorded or recorded.endswith("-dirty") or head.endswith("-dirty"):
        return False
    done = subprocess.run(["git", "diff", "--quiet", recorded, "HEAD", "--", "planner", "tamp"], cwd=REPO)
    return done.returncode == 0


def ours(domain: Path, problem: Path, time_limit: float, commit: str) -> dict:
    cmd = [sys.executable, "-m", "tamp.cli", "plan", str(domain), str(problem), "--heuristic", "lmcut",
           "--time-limit", str(time_limit), "--json"]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO, timeout=time_limit + 120)
        r = json.loads(done.stdout)
    except subprocess.TimeoutExpired:
        return {"status": "timeout", "commit": commit}
    except json.JSONDecodeError:
        return {"status": "error", "error": (done.stderr.strip().splitlines() or ["?"])[-1][:200], "commit": commit}
    return {**{k: r.get(k) for k in ("status", "plan_cost", "initial_h", "expanded", "expanded_until_last_jump",
                                     "total_time")}, "operators": (r.get("task") or {}).get("operators"),
            "commit": commit}


def fast_downward(domain: Path, problem: Path, time_limit: float) -> dict:
    r = run_fast_downward(domain, problem, "astar-lmcut", time_limit=time_limit)
    return {"status": r.status, "plan_cost": r.plan_cost, "initial_h": r.initial_h, "expanded": r.expanded,
            "expanded_until_last_jump": r.expanded_until_last_jump, "total_time": r.total_time}


def cell(r: dict, key: str) -> str:
    return "-" if r.get(key) is None or r["status"] != "solved" and key != "initial_h" else str(r[key])


def write_table(rows: list[dict], out: Path, command: str) -> None:
    solved_fd = [r for r in rows if r["fd"]["status"] == "solved"]
    both = [r for r in solved_fd if r["ours"]["status"] == "solved"]
    same = [r for r in both if r["ours"]["plan_cost"] == r["fd"]["plan_cost"]]
    lines = ["# IPC domains: A* + LM-cut, ours and Fast Downward", "", f"Command: `{command}`  ",
             f"Machine: {platform.machine()}, Python {platform.python_version()}; one run at a time. "
             f"Our planner at commit {', '.join(sorted({r['ours'].get('commit', 'unrecorded')[:10] for r in rows}))}.", "",
             f"{len(rows)} problems of {len({r['domain'] for r in rows})} domains. Fast Downward solves "
             f"{len(solved_fd)}; we solve {len(both)} of those, {len(same)} at Fast Downward's cost.", "",
             "| domain | problem | FD status | FD cost | FD h0 | FD expanded | our status | our cost | our h0 | "
             "our expanded |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        f, o = r["fd"], r["ours"]
        status = o["status"] if o["status"] != "error" else f"error: {o.get('error', '')}"
        lines.append(f"| {r['domain']} | {r['problem']} | {f['status']} | {cell(f, 'plan_cost')} | "
                     f"{cell(f, 'initial_h')} | {cell(f, 'expanded')} | {status} | {cell(o, 'plan_cost')} | "
                     f"{cell(o, 'initial_h')} | {cell(o, 'expanded')} |")
    (out / "table.md").write_text("\n".join(lines) + "\n")


def problem_set_parser(description: str, time_limit: float, limit_help: str) -> argparse.ArgumentParser:
    """The options that choose the problems, their time limit and the results folder."""
    ap = argparse.ArgumentParser(description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--benchmarks", type=Path, default=Path("runs/downward-benchmarks"),
                    help="a checkout of aibasel/downward-benchmarks (default: %(default)s)")
    ap.add_argument("--problems", type=int, default=2, help="first problems per domain")
    ap.add_argument("--time-limit", type=float, default=time_limit, help=limit_help)
    ap.add_argument("--domains", default=",".join(DOMAINS), help="comma-separated domain folders")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "ipc" / "results")
    return ap


def require_checkout(ap: argparse.ArgumentParser, folder: Path) -> None:
    """A usage error (exit 2) where `folder`, the --benchmarks option, is no folder."""
    if not folder.is_dir():
        ap.error(f"{folder}: no such folder (a checkout of aibasel/downward-benchmarks)")


def recorded(runs: Path) -> dict[tuple[str, str], dict]:
    """The records of a results file by (domain, problem); the newest line of a problem wins."""
    lines = runs.read_text().splitlines() if runs.exists() else []
    return {(r["domain"], r["problem"]): r for r in map(json.loads, lines)}


def main() -> None:
    ap = problem_set_parser(__doc__, 30.0, "seconds per planner and problem")
    ap.add_argument("--rerun-ours", action="store_true",
                    help="run our planner again where its record comes from other planner code than HEAD's")
    ap.add_argument("--table-only", action="store_true",
                    help="write the table of the runs recorded in OUT/runs.jsonl, run nothing (no checkout read)")
    opts = ap.parse_args()
    if not opts.table_only:
        require_checkout(ap, opts.benchmarks)
    opts.out.mkdir(parents=True, exist_ok=True)
    runs = opts.out / "runs.jsonl"
    done = recorded(runs)
    domains = opts.domains.split(",")
    head = head_commit()
    for domain in [] if opts.table_only else domains:
        for dom_file, prob_file in problem_pairs(opts.benchmarks / domain, opts.problems):
            key = (domain, prob_file.stem)
            stale = opts.rerun_ours and key in done and not same_planner(done[key]["ours"].get("commit"), head)
            if key not in done or stale:
                keep_fd = stale and done[key]["time_limit"] == opts.time_limit
                fd = done[key]["fd"] if keep_fd else fast_downward(dom_file, prob_file, opts.time_limit)
                done[key] = {"domain": domain, "problem": prob_file.stem, "time_limit": opts.time_limit,
                             "fd": fd, "ours": ours(dom_file, prob_file, opts.time_limit, head)}
                with open(runs, "a") as f:
                    f.write(json.dumps(done[key]) + "\n")
                print(json.dumps(done[key]), flush=True)
    # the table holds every recorded run of the chosen domains (the checkout is not read for it)
    rows = sorted((r for r in done.values() if r["domain"] in domains),
                  key=lambda r: (domains.index(r["domain"]), r["problem"]))
    command = (f"python benchmarks/ipc/run.py --benchmarks {opts.benchmarks} --problems {opts.problems} "
               f"--time-limit {opts.time_limit:g}")
    write_table(rows, opts.out, command)


if __name__ == "__main__":
    main()
