"""Benchmark report: the thesis' tables from runs.jsonl, with reference-planner comparison.

Tables (one row per size, one column per configuration, best in bold), for the
in-distribution and out-of-distribution splits:
  coverage   ratio of problems solved within the limit (Tables 5.1, 5.5, 5.6)
  time       search time, mean ± std, time-outs counted at the limit (5.2, 5.7)
  total      total time (parsing, grounding, loading a model, search), likewise
  length     plan length, mean ± std over solved problems (5.3, 5.8)
  expanded   expanded nodes, mean ± std, time-outs with their partial counts (5.4)
  rate       states evaluated per second of search, and per expansion, over solved problems
and, where coverage differs, time and length again on the problems every configuration solved,
and with `solved_by` a configuration, on the problems it solved (Tables 5.7 / 5.8 compare h_add
and STRIPS-HGN_1 on the problems HGN_1 trained on optimal labels solved).
With reference logs (a folder of FD / Scorpion `*.log`, or their summary.csv):
  gap        plan length / optimal length, mean over solved problems
  vs-ref     for the same heuristic, our expansions and search time / the reference's
Writes report.md, one CSV per table and PNG plots into the output folder.
"""
from __future__ import annotations

import csv
import statistics
import sys
from collections import defaultdict
from pathlib import Path

from benchmarks.runner import read_runs
from planner.oracle import OPTIMAL_CONFIGS, parse_fd_log

# the reference logs' LM-cut has the classic tie-breaking (no goal-zone or border detection)
REFERENCE_CONFIG = {("astar", "hmax"): "astar-hmax", ("astar", "hadd"): "astar-hadd",
                    ("astar", "lmcut-classic"): "astar-lmcut", ("astar", "lmcut"): "astar-lmcut",
                    ("gbfs", "hff"): "gbfs-ff", ("astar", "blind"): "astar-blind"}


CLASSICAL_ORDER = ("blind", "hmax", "hadd", "hff", "lmcut", "lmcut-classic")


def config_order(name: str):
    """Classical heuristics first in the thesis' order, then learned ones by model and steps."""
    base, _, steps = name.partition("@")
    rank = CLASSICAL_ORDER.index(base) if base in CLASSICAL_ORDER else len(CLASSICAL_ORDER)
    return rank, base, int(steps) if steps.isdigit() else 0


def load_reference(path: Path) -> dict[tuple[str, str], dict]:
    """(problem, reference config) -> {solved, plan_length, expanded, search_time} from logs or a CSV."""
    ref = {}
    if path.is_file() and path.suffix == ".csv":
        for r in csv.DictReader(open(path)):
            num = lambda k, conv: conv(r[k]) if r.get(k) not in (None, "") else None
            ref[(r["problem"], r["config"])] = {"solved": r["solved"] == "1", "plan_length": num("plan_length", int),
                                                "expanded": num("expanded", int), "search_time": num("search_time", float)}
        return ref
    logs = sorted(path.rglob("*.log")) if path.is_dir() else []
    if not logs:
        raise FileNotFoundError(f"{path}: no summary.csv and no *.log files")
    for log in logs:
        problem, _, config = log.stem.partition(".")
        run = parse_fd_log(log.read_text(errors="replace"))
        ref[(problem, config)] = {"solved": run.solved, "plan_length": run.plan_length,
                                  "expanded": run.expanded, "search_time": run.search_time}
    return ref


def optimal_lengths(ref: dict) -> dict[str, int]:
    return {p: r["plan_length"] for (p, c), r in ref.items() if c in OPTIMAL_CONFIGS and r["solved"]}


def _mean_std(xs):
    if not xs:
        return None
    return statistics.mean(xs), (statistics.pstdev(xs) if len(xs) > 1 else 0.0)


def cell_values(runs: list[dict], metric: str):
    """The statistic of one (size, configuration) cell: a number or (mean, std), or None."""
    if not runs:
        return None
    if metric == "coverage":
        return sum(r["solved"] for r in runs) / len(runs)
    if metric == "time":
        return _mean_std([r["search_time"] if r["solved"] else r["time_limit"] for r in runs])
    if metric == "total":
        return _mean_std([r["total_time"] if r["solved"] else r["time_limit"] for r in runs])
    if metric == "length":
        return _mean_std([r["plan_length"] for r in runs if r["solved"]])
    if metric == "expanded":
        return _mean_std([r["expanded"] for r in runs if r.get("expanded") is not None])
    if metric == "rate":
        return _mean_std([r["evaluated"] / r["search_time"] for r in runs if r["solved"] and r["search_time"] > 0])
    if metric == "per-expansion":
        return _mean_std([r["evaluated"] / r["expanded"] for r in runs if r["solved"] and r["expanded"]])
    raise KeyError(metric)


METRICS = {"coverage": ("Ratio of problems solved", max), "time": ("Search time (s), mean ± std", min),
           "total": ("Total time (s), mean ± std", min),
           "length": ("Plan length, mean ± std", min), "expanded": ("Expanded nodes, mean ± std", min),
           "rate": ("States evaluated per second of search, mean ± std", max),
           "per-expansion": ("States evaluated per expansion, mean ± std", None)}
NOTES = {"time": "A time-out counts at the time limit, so a mean with time-outs is a lower bound.",
         "total": "Parsing, grounding, loading a model and search; a time-out counts at the limit.",
         "length": "Over the problems the configuration solved.",
         "expanded": "A time-out counts with the expansions it made before the limit.",
         "rate": "Over the problems the configuration solved: the heuristic's throughput inside search "
                 "(batches of one expansion's new successors), one thread per run.",
         "per-expansion": "Over the problems the configuration solved: the batch size the heuristic sees."}


def commonly_solved(runs: list[dict]) -> list[dict]:
    """The runs on the problems that every configuration of `runs` solved."""
    configs = {r["config"] for r in runs}
    solved = defaultdict(set)
    for r in runs:
        if r["solved"]:
            solved[r["problem"]].add(r["config"])
    return [r for r in runs if solved[r["problem"]] == configs]


class UnknownConfiguration(ValueError):
    """A configuration named for a table that no run has."""


def solved_by(runs: list[dict], config: str) -> list[dict]:
    """The runs on the problems that `config` solved."""
    solved = {r["problem"] for r in runs if r["config"] == config and r["solved"]}
    return [r for r in runs if r["problem"] in solved]


def table(runs: list[dict], metric: str, sizes: list[int], configs: list[str]) -> list[list]:
    """Rows [size, value per configuration] (values as returned by cell_values)."""
    by_cell = defaultdict(list)
    for r in runs:
        by_cell[(r["size"], r["config"])].append(r)
    return [[n] + [cell_values(by_cell.get((n, c), []), metric) for c in configs] for n in sizes]


def _fmt(value, metric) -> str:
    if value is None:
        return "-"
    if metric == "coverage":
        return f"{value:.2f}"
    if metric == "rate":
        return f"{value[0]:,.0f} ± {value[1]:,.0f}"
    digits = 3 if metric in ("time", "total") else 2
    return f"{value[0]:.{digits}f} ± {value[1]:.{digits}f}"


def markdown_table(rows, metric, configs) -> list[str]:
    best_of = METRICS[metric][1]
    out = ["| size | " + " | ".join(configs) + " |", "|---|" + "---|" * len(configs)]
    for row in rows:
        vals = row[1:]
        keys = [v if metric == "coverage" else v[0] for v in vals if v is not None]
        best = best_of(keys) if keys and best_of else None
        cells = []
        for v in vals:
            text = _fmt(v, metric)
            key = v if metric == "coverage" else (v[0] if v is not None else None)
            cells.append(f"**{text}**" if v is not None and key == best and len(keys) > 1 else text)
        out.append(f"| {row[0]} | " + " | ".join(cells) + " |")
    return out


def reference_comparison(runs, ref, configs) -> tuple[list[str], list[list]]:
    """Per configuration: mean optimality gap, and expansions / time ratios to the same reference heuristic."""
    optimal = optimal_lengths(ref)
    lines = ["| configuration | reference config | solved | mean plan length / optimal | "
             "mean expanded / reference | mean search time / reference |", "|---|---|---|---|---|---|"]
    csv_rows = []
    for c in configs:
        rs = [r for r in runs if r["config"] == c]
        gaps = [r["plan_length"] / optimal[r["problem"]] for r in rs if r["solved"] and optimal.get(r["problem"])]
        ref_cfg = REFERENCE_CONFIG.get((rs[0]["search"], rs[0]["heuristic"])) if rs else None
        exp_ratio, time_ratio = [], []
        for r in rs:
            other = ref.get((r["problem"], ref_cfg)) if ref_cfg else None
            if other and other["solved"] and r["solved"]:
                if other["expanded"]:
                    exp_ratio.append(r["expanded"] / other["expanded"])
                if other["search_time"]:
                    time_ratio.append(r["search_time"] / other["search_time"])
        f = lambda xs, d=3: f"{statistics.mean(xs):.{d}f}" if xs else "-"
        lines.append(f"| {c} | {ref_cfg or '-'} | {sum(r['solved'] for r in rs)}/{len(rs)} | {f(gaps)} | "
                     f"{f(exp_ratio)} | {f(time_ratio, 1)} |")
        csv_rows.append([c, ref_cfg or "", sum(r["solved"] for r in rs), len(rs), f(gaps), f(exp_ratio), f(time_ratio, 1)])
    return lines, csv_rows


def _plots(runs, sizes, configs, out: Path) -> list[Path]:
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return []
    paths = []
    for metric, ylabel, log in (("coverage", "ratio solved", False), ("expanded", "expanded nodes (mean)", True),
                                ("time", "search time (s, mean)", True)):
        fig, ax = plt.subplots(figsize=(6, 4))
        for i, c in enumerate(configs):
            rows = table(runs, metric, sizes, [c])
            xs = [r[0] for r in rows if r[1] is not None]
            ys = [r[1] if metric == "coverage" else r[1][0] for r in rows if r[1] is not None]
            ax.plot(xs, ys, marker="o", label=c)
        ax.set_xlabel("problem size (blocks)")
        ax.set_ylabel(ylabel)
        if log:
            ax.set_yscale("log")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        path = out / f"{metric}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def write_report(results: Path, out: Path | None = None, reference: Path | None = None,
                 in_distribution: tuple[int, int] = (5, 10), title: str = "Heuristic benchmark",
                 command: str | None = None, machine: str | None = None, solved_by_config: str | None = None) -> Path:
    """Write report.md, CSVs and plots for RESULTS/runs.jsonl; returns the report's path. With
    `solved_by_config`, time and length also on the problems that configuration solved;
    UnknownConfiguration if no run has that configuration."""
    out = out or results
    out.mkdir(parents=True, exist_ok=True)
    runs, unreadable = read_runs(results / "runs.jsonl")
    if unreadable:
        print(f"{results / 'runs.jsonl'}: {unreadable} line(s) could not be read and are left out", file=sys.stderr)
    latest = {(r["problem"], r["config"]): r for r in runs}  # a pair rerun after an error: its last line
    runs = [r for r in latest.values() if r.get("size") is not None]
    configs = sorted({r["config"] for r in runs}, key=config_order)
    if solved_by_config is not None and solved_by_config not in configs:
        raise UnknownConfiguration(f"no runs of configuration '{solved_by_config}' (there are: {', '.join(configs)})")
    sizes = sorted({r["size"] for r in runs})
    lo, hi = in_distribution
    splits = [("In-distribution", [n for n in sizes if lo <= n <= hi]),
              ("Out-of-distribution", [n for n in sizes if not lo <= n <= hi])]
    lines = [f"# {title}", ""]
    commands = results / "commands.txt"
    if commands.exists():
        lines += [f"Runs: `{c}`  " for c in dict.fromkeys(commands.read_text().splitlines())]
    if command:
        lines += [f"Report: `{command}`  "]
    if machine:
        lines += [f"Machine: {machine}  "]
    limits = sorted({r["time_limit"] for r in runs})
    inside = [n for n in sizes if lo <= n <= hi]
    lines += [f"{len(runs)} runs, time limit {', '.join(f'{l:g}' for l in limits)} s, sizes "
              f"{', '.join(map(str, sizes))}" + (f" (in-distribution: {lo}-{hi})." if inside else
                                                   f" (none in the in-distribution range {lo}-{hi})."), ""]
    for split, split_sizes in splits:
        if not split_sizes:
            continue
        for metric, (name, _) in METRICS.items():
            rows = table(runs, metric, split_sizes, configs)
            note = [NOTES[metric], ""] if metric in NOTES else []
            lines += [f"## {split}: {name}", ""] + note + markdown_table(rows, metric, configs) + [""]
            with open(out / f"{split.lower()}-{metric}.csv", "w", newline="") as f:
                w = csv.writer(f)
                w.writerow(["size"] + [f"{c} {stat}" for c in configs for stat in
                                       (("ratio",) if metric == "coverage" else ("mean", "std"))])
                for row in rows:
                    w.writerow([row[0]] + [x for v in row[1:] for x in
                                           ((v,) if metric == "coverage" else (v if v else ("", "")))])
        split_runs = [r for r in runs if r["size"] in split_sizes]
        subsets = [(commonly_solved(split_runs), "every configuration solved", "")]
        if solved_by_config is not None:
            subsets.append((solved_by(split_runs, solved_by_config), f"{solved_by_config} solved",
                            " (Tables 5.7 / 5.8 layout)"))
        for subset, which, layout in subsets:
            if not 0 < len(subset) < len(split_runs):
                if layout:  # asked for: say why there is no table
                    lines += [f"## {split}: on the problems {which}", "",
                              f"{'All' if subset else 'None'} of this split's problems: "
                              + ("the tables above are that layout." if subset else "no table."), ""]
                continue
            problems = len({r["problem"] for r in subset})
            for metric in ("time", "length"):
                rows = table(subset, metric, split_sizes, configs)
                lines += [f"## {split}: {METRICS[metric][0]}, on the problems {which}", "",
                          f"{problems} problems" + (f"{layout}. {NOTES[metric]}" if layout else "."), ""]
                lines += markdown_table(rows, metric, configs) + [""]
    if reference is not None:
        ref = load_reference(reference)
        ref_lines, csv_rows = reference_comparison(runs, ref, configs)
        lines += [f"## Against the reference planner ({reference.name})", ""] + ref_lines + [""]
        with open(out / "reference.csv", "w", newline="") as f:
            csv.writer(f).writerows([["config", "reference_config", "solved", "runs", "length_over_optimal",
                                      "expanded_over_reference", "search_time_over_reference"]] + csv_rows)
    for p in _plots(runs, sizes, configs, out):
        lines += [f"![{p.stem}]({p.name})", ""]
    report = out / "report.md"
    report.write_text("\n".join(lines))
    return report
