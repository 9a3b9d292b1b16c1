"""STRIPS-HGN scoring speed: states per second, batched versus one state at a time.

Scores random-walk states of the reference 10-block problems with the shipped
model at M = 1 and M = 10 message-passing steps, in batches of 1 (one state
per forward pass), of the successor count of an expansion, and larger, and
writes RESULTS/table.md.

    python benchmarks/hgn_speed/run.py --model checkpoints/hgn-blocksworld-opt --blocks 10
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]


def rate(h, states, batch, min_time=2.0):
    """States per second scoring `states` in chunks of `batch`."""
    h(states[:batch])  # warm-up
    done, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < min_time:
        for i in range(0, len(states), batch):
            h(states[i:i + batch])
        done += len(states)
    return done / (time.perf_counter() - t0)


def main():
    from planner import load_task
    from planner.heuristics import make_heuristic
    from planner.sampling import random_walk_states
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", type=Path, default=REPO / "checkpoints" / "hgn-blocksworld-opt")
    ap.add_argument("--problems", type=Path, default=REPO.parent / "shared" / "reference" / "blocksworld" / "problems")
    ap.add_argument("--blocks", type=int, default=10)
    ap.add_argument("--batches", default="1,10,32,128")
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = ap.parse_args()
    import torch
    problems = sorted(args.problems.glob(f"bw-{args.blocks:02d}-*.pddl"))[:3]
    batches = [int(b) for b in args.batches.split(",")]
    rows = []
    for steps in (1, 10):
        rates = {b: [] for b in batches}
        for p in problems:
            task = load_task(args.problems / "domain.pddl", p)
            h = make_heuristic("hgn", task, model=args.model, steps=steps)
            states = random_walk_states(task, 256, seed=0, max_length=40)
            for b in batches:
                rates[b].append(rate(h, states, b))
        rows.append((steps, {b: float(np.mean(r)) for b, r in rates.items()}))
        print(f"HGN_{steps}: " + ", ".join(f"batch {b}: {r:,.0f} states/s" for b, r in rows[-1][1].items()), flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    lines = ["# STRIPS-HGN scoring speed", "",
             f"Command: `python benchmarks/hgn_speed/run.py {' '.join(sys.argv[1:])}`  ",
             f"Machine: {platform.machine()}, {os.cpu_count()} cores, torch {torch.__version__} "
             f"({torch.get_num_threads()} threads), CPU only.  ",
             f"Model: `{args.model.relative_to(REPO) if args.model.is_relative_to(REPO) else args.model}`; "
             f"states: 256 random-walk states of each of {', '.join(p.stem for p in problems)} "
             f"({args.blocks} blocks); states/s = states scored / wall time, mean over the problems.", "",
             "| model | " + " | ".join(f"batch {b} (states/s)" for b in batches) + " |",
             "|---|" + "---|" * len(batches)]
    for steps, r in rows:
        lines.append(f"| HGN_{steps} | " + " | ".join(f"{r[b]:,.0f}" for b in batches) + " |")
    (args.out / "table.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out / 'table.md'}")


if __name__ == "__main__":
    main()
