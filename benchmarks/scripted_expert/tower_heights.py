"""Scripted expert: success per tower height. Six cubes; a tower of H-1 cubes on a random slot and
the rest on the table; the command stacks one of the table cubes on the tower's top, so a
success builds a tower of H (2-6). Success means the thesis' success (the cube rests on its
place) and the whole tower standing afterwards (the ground-truth facts hold every `on` of it).

    python benchmarks/scripted_expert/tower_heights.py --episodes 20 --seed 0
"""
from __future__ import annotations

import argparse
import json
import platform
import random
from pathlib import Path

import mujoco
import numpy as np

from domains.blocksworld.tabletop import COLOURS, SLOT_NAMES
from perception.ground_truth import ground_truth_facts
from skills.commands import Command
from skills.episodes import execute_command
from skills.sim import make_env

REPO = Path(__file__).resolve().parents[2]
HEIGHTS = range(2, 7)


def one_episode(env, height: int, rng: random.Random) -> dict:
    """Build the scene for `height`, run the expert; its outcome and whether the tower stands."""
    cubes = list(env.cubes)
    rng.shuffle(cubes)
    tower, rest = cubes[:height - 1], cubes[height - 1:]
    slots = rng.sample(SLOT_NAMES, 1 + len(rest))
    env.set_scene([tower] + [[c] for c in rest], slots)
    env.reset()
    pick = rest[0]
    outcome = execute_command(env, Command("blocks", pick, tower[-1]))
    built = tower + [pick]
    standing = {f"(on {a} {b})" for b, a in zip(built, built[1:])} <= ground_truth_facts(env)
    return {"success": bool(outcome.success), "standing": bool(standing)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=20, help="episodes per tower height")
    ap.add_argument("--robot", default="ur5e")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "scripted_expert" / "results")
    opts = ap.parse_args()
    env = make_env("blocks", robot=opts.robot, cubes=list(COLOURS), seed=opts.seed)
    rng = random.Random(opts.seed)
    rows, sim_errors = [], 0
    try:
        for height in HEIGHTS:
            results = []
            while len(results) < opts.episodes:
                try:
                    results.append(one_episode(env, height, rng))
                except mujoco.FatalError:  # MuJoCo 3.9's box-box contact overflow: a fresh scene
                    sim_errors += 1
            rows.append({"height": height, "episodes": len(results),
                         "success": float(np.mean([r["success"] and r["standing"] for r in results])),
                         "placed": float(np.mean([r["success"] for r in results]))})
            print(rows[-1], flush=True)
    finally:
        env.close()
    command = f"python benchmarks/scripted_expert/tower_heights.py --episodes {opts.episodes} --seed {opts.seed}"
    lines = ["# Scripted expert: success per tower height", "", f"Command: `{command}`  ",
             f"Machine: {platform.machine()}, robot {opts.robot}, 6 cubes; {sim_errors} MuJoCo aborts redrawn.", "",
             "| tower height built | episodes | cube placed | placed and tower standing |", "|---|---|---|---|"]
    lines += [f"| {r['height']} | {r['episodes']} | {100 * r['placed']:.0f}% | {100 * r['success']:.0f}% |" for r in rows]
    opts.out.mkdir(parents=True, exist_ok=True)
    (opts.out / "tower_heights.md").write_text("\n".join(lines) + "\n")
    (opts.out / "tower_heights.json").write_text(json.dumps({"command": command, "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
