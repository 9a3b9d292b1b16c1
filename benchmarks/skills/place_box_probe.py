"""Where a detector-fed blocks policy's place box points, rollout by rollout: the eval-skill
scenes and demonstrations of `--seed` (the first `--episodes` of each variation, the same
rollouts as `run.py`'s), each rollout's outcome and the place box the policy was fed at its last
policy step (the held box, with `place_box` "held") against the ground truth at the start: IoU
with the place the expert would take, and, for a free-slot command, the best IoU with any slot
free at the start (each of them counts as a success). Then per place kind (cube or free slot):
rollouts, picked, success, place wrong, and how often the box was on the expert's place or on a
free one.

    python benchmarks/skills/place_box_probe.py --policy runs/occp-blocks-held --episodes 5 --workers 2
"""
from __future__ import annotations

import argparse
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np


def probe_part(policy_dir: str, variations: list[str], cubes: list[str], episodes: int, seed: int) -> list[dict]:
    """One row per rollout of `variations`, in this process (one thread)."""
    import torch

    from skills.policy import make_policy
    from skills.sim import make_env
    from skills.sim.camera import box_iou
    from skills.skill_eval import evaluate_skill
    from tamp.arguments import plugin_context

    torch.set_num_threads(1)
    policy = make_policy("occp", plugin_context(argparse.Namespace(seed=seed, env="blocks"), Path(policy_dir)))
    env = make_env("blocks", robot="ur5e", cubes=cubes)
    truth, rows, reset = {}, [], policy.reset

    def resetting(env, command) -> None:
        reset(env, command)
        boxes = env.ground_truth_boxes("front") / env.camera_size
        names = env.object_names()
        truth["place"], truth["kind"] = policy._true_boxes(env.camera_size)[1], command.place_kind
        truth["free"] = [boxes[names.index(s)] for s in env.free_slots()] if command.place_kind == "slot" else []

    def iou(box, other) -> float:
        return float("nan") if np.isnan(box).any() or np.isnan(other).any() else box_iou(box, other)

    def after(variation, repeat, episode, o) -> None:
        fed = policy.last_boxes[1]
        rows.append({"variation": variation, "episode": episode, "kind": truth["kind"],
                     "picked": bool(o.picked), "success": bool(o.success), "place_wrong": bool(o.place_wrong),
                     "iou_expert": iou(fed, truth["place"]),
                     "iou_free": max((iou(fed, f) for f in truth["free"]), default=float("nan"))})

    policy.reset = resetting
    try:
        evaluate_skill(policy, env, variations, episodes, 1, seed, after_episode=after)
    finally:
        env.close()
    return rows


def summary(rows: list[dict]) -> list[str]:
    """Per place kind: rollouts, picked, success, place wrong, box on the expert's / a free place."""
    lines = ["| place | rollouts | picked | success | place wrong | box on the expert's place | box on a free slot |",
             "|---|---|---|---|---|---|---|"]
    for kind in ("cube", "slot"):
        mine = [r for r in rows if r["kind"] == kind]
        if not mine:
            continue
        count = lambda test: sum(1 for r in mine if test(r))
        free = str(count(lambda r: r["iou_free"] > 0.5)) if kind == "slot" else "-"
        lines.append(f"| {kind} | {len(mine)} | {count(lambda r: r['picked'])} | {count(lambda r: r['success'])} | "
                     f"{count(lambda r: r['place_wrong'])} | {count(lambda r: r['iou_expert'] > 0.5)} | {free} |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--policy", type=Path, default=Path("checkpoints/occp-blocks"))
    parser.add_argument("--variations", default="all", help="'all' or comma-separated 1-based indices or keys")
    parser.add_argument("--cubes", default="red,green,blue,yellow", help="the scene's cubes")
    parser.add_argument("--episodes", type=int, default=5, help="per variation")
    parser.add_argument("--seed", type=int, default=0, help="as eval-skill's --seed")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()

    from skills.policy.occp.checkpoint import load_policy
    from tamp.arguments import variations_and_cubes

    variations, cubes = variations_and_cubes("blocks", args.variations, args.cubes)
    load_policy(args.policy, "blocks")  # a policy of the other env fails here
    chunks = [list(c) for c in np.array_split(np.array(variations, dtype=object), args.workers) if len(c)]
    with ProcessPoolExecutor(len(chunks), mp_context=multiprocessing.get_context("spawn")) as pool:
        parts = list(pool.map(probe_part, [str(args.policy)] * len(chunks), chunks, [cubes] * len(chunks),
                              [args.episodes] * len(chunks), [args.seed] * len(chunks)))
    rows = [r for part in parts for r in part]
    print("| variation | episode | picked | success | place wrong | IoU with the expert's place | best IoU with a free slot |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['variation']} | {r['episode']} | {'yes' if r['picked'] else '-'} | {'yes' if r['success'] else '-'} | "
              f"{'yes' if r['place_wrong'] else '-'} | {r['iou_expert']:.2f} | {r['iou_free']:.2f} |")
    print()
    print("\n".join(summary(rows)))


if __name__ == "__main__":
    main()
