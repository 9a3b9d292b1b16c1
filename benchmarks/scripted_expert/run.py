"""Scripted expert: success rate per env and robot, and collection throughput with rendering.

Success: `--episodes` random commands per (env, robot), variations cycled evenly,
collected without images (rendering does not change the physics). Throughput:
`--throughput-episodes` per (env, robot) collected as `tamp collect` does by
default (front camera 128x128 RGB + depth every step), with `--workers` processes.
Datasets go to RUNS/ (not committed); the table to RESULTS/table.md.

    python benchmarks/scripted_expert/run.py --episodes 100 --throughput-episodes 20 --workers 2
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from skills import dataset
from skills.collect import collect, env_args
from skills.commands import variations

REPO = Path(__file__).resolve().parents[2]
METRICS = ("reached", "picked", "success", "reached_wrong", "picked_wrong", "success_wrong_object",
           "place_wrong")


def outcomes(path: Path) -> list[dict]:
    with dataset.open_dataset(path) as f:
        return [dict(json.loads(g.attrs["outcome"]), sim_errors=int(g.attrs["sim_errors"]))
                for g in f["data"].values()]


def timed_collect(path: Path, args: dict, episodes: int, workers: int, seed: int) -> float | None:
    """Seconds to collect `path` from nothing; None when (part of) it was there already."""
    start = time.perf_counter()
    result = collect(path, args, variations(args["env"]), episodes, workers, seed)
    if result.get("already") or result["skipped"]:
        return None
    return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--throughput-episodes", type=int, default=20)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--runs", type=Path, default=REPO / "runs" / "scripted-expert")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "scripted_expert" / "results")
    opts = ap.parse_args()
    opts.runs.mkdir(parents=True, exist_ok=True)
    opts.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for env in ("blocks", "pick-place"):
        for robot in ("ur5e", "panda"):
            plain = env_args(env, robot, 128, True, False, ["red", "green", "blue", "yellow"], render=False)
            path = opts.runs / f"{env}-{robot}-success.hdf5"
            timed_collect(path, plain, opts.episodes, opts.workers, opts.seed)
            outs = outcomes(path)
            rendered = dict(plain, render=True)
            tpath = opts.runs / f"{env}-{robot}-rendered.hdf5"
            seconds = timed_collect(tpath, rendered, opts.throughput_episodes, opts.workers, opts.seed + 1)
            touts = outcomes(tpath)
            row = {"env": env, "robot": robot, "episodes": len(outs),
                   **{m: float(np.mean([o[m] for o in outs])) for m in METRICS},
                   "sim_errors": int(sum(o["sim_errors"] for o in outs + touts)),
                   "steps_mean": float(np.mean([o["steps"] for o in outs])),
                   "steps_std": float(np.std([o["steps"] for o in outs])),
                   "rendered_episodes": len(touts),
                   "rendered_success": float(np.mean([o["success"] for o in touts])),
                   "episodes_per_minute": None if seconds is None else 60 * len(touts) / seconds,
                   "rendered_mb_per_episode": tpath.stat().st_size / 1e6 / len(touts)}
            rows.append(row)
            print(json.dumps(row), flush=True)
    (opts.out / "results.json").write_text(json.dumps(rows, indent=1))
    write_table(rows, opts)


def write_table(rows: list[dict], opts) -> None:
    machine = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    lines = [
        "# Scripted expert: success and collection throughput", "",
        f"Command: `python benchmarks/scripted_expert/run.py --episodes {opts.episodes} "
        f"--throughput-episodes {opts.throughput_episodes} --workers {opts.workers} --seed {opts.seed}`  ",
        f"Machine: {machine}, CPU only, MuJoCo software rendering (EGL / Mesa)  ",
        f"Success: {opts.episodes} random commands per env and robot, variations cycled evenly, no images. "
        f"Throughput: {opts.throughput_episodes} episodes rendered as `tamp collect` stores them "
        f"(front camera 128x128 RGB + depth every step), {opts.workers} worker processes. "
        "'sim errors': tries MuJoCo aborted (box-box contact overflow), rerun on a fresh scene.", "",
        "| env | robot | episodes | reached | picked | success | reached wrong | picked wrong | "
        "success wrong obj. | place wrong | steps (mean ± std) | rendered: success | episodes / min | MB / episode "
        "| sim errors |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        rate = "n/a (resumed)" if r["episodes_per_minute"] is None else f"{r['episodes_per_minute']:.1f}"
        lines.append(
            f"| {r['env']} | {r['robot']} | {r['episodes']} | "
            + " | ".join(f"{100 * r[m]:.1f}%" for m in METRICS)
            + f" | {r['steps_mean']:.0f} ± {r['steps_std']:.0f} | {100 * r['rendered_success']:.0f}% "
            f"({r['rendered_episodes']}) | {rate} | {r['rendered_mb_per_episode']:.2f} | {r['sim_errors']} |")
    (opts.out / "table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
