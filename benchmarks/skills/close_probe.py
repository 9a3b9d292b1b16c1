"""How well a trained OCCP policy's reaching module separates "close" from "open" on the held-out
validation samples of its training data: per threshold on the mixture's mass above 0, how many
samples it would close on and how many of those the expert closed on, and the threshold with the
best F1 score. (On these samples, the expert's own states, 0.5 is about the best; the policy's
failure to close happens on its own states, a centimetre off the expert's grasp point, which is
why the reaching module's close is drawn from its mass instead: skills/policy/learned.py.)

    python benchmarks/skills/close_probe.py --policy checkpoints/occp-pick-place \
        --data runs/occp-pick-place-data/ur5e-noise-0.hdf5 runs/occp-pick-place-data/ur5e-noise-1.hdf5 \
        runs/occp-pick-place-data/panda.hdf5
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch

GRID = np.round(np.arange(0.02, 0.51, 0.04), 2)


def close_mass(model, steps, boxes: np.ndarray, idx: np.ndarray, per_batch: int = 64) -> np.ndarray:
    """The gripper's mixture mass above 0 for samples `idx`, each conditioned on the first
    demonstration of its variation (the trainer's batches: `feeds.batch_of`)."""
    from skills.policy import mixture
    from skills.policy.occp.feeds import batch_of

    first = {v: int(np.flatnonzero(steps.demo_variation == v)[0]) for v in set(steps.variation[idx])}
    out = []
    with torch.no_grad():
        for start in range(0, len(idx), per_batch):
            b = batch_of(steps, [(first[steps.variation[i]], np.array([i])) for i in idx[start:start + per_batch]],
                         boxes)
            params = model.control_params(model.embed(b), b["boxes"], b["proprio"], b["placing"])
            out.append(mixture.mass_above(params)[:, -1].numpy())
    return np.concatenate(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--policy", type=Path, required=True)
    ap.add_argument("--data", type=Path, nargs="+", required=True)
    ap.add_argument("--cache", type=Path, default=Path("runs/policy-frames"))
    args = ap.parse_args()
    from perception.cod.checkpoint import load_detector
    from skills.demo_groups import split_episodes
    from skills.policy.occp import data
    from skills.policy.occp.boxes import detector_boxes
    from skills.policy.occp.checkpoint import load_policy
    from skills.policy.occp.config import PolicyTrainConfig

    net, config = load_policy(args.policy, None)
    c = net.config
    steps = data.load(args.data, config["env"], args.cache, c.image_size, c.action_repeat, c.demo_frames, c.demo_size)
    _, val = split_episodes(steps, PolicyTrainConfig())  # the training run's validation episodes (seed 0)
    held = steps.take(val, steps.placing[val])
    boxes = held.boxes if c.gt_boxes else detector_boxes(held, load_detector(config["cod"], config["env"])[0])
    held, boxes = data.grasp_for_both_modules(held, boxes)
    reach = np.flatnonzero(~held.placing)
    mass, closes = close_mass(net, held, boxes, reach), held.actions[reach, -1] > 0
    print(f"{len(reach)} validation samples of the reaching module, {closes.sum()} of them 'close'")
    print("| threshold | closes | of which the expert's | F1 |\n|---|---|---|---|")
    for t in GRID:
        predicted = mass > t
        tp = int((predicted & closes).sum())
        print(f"| {t:.2f} | {predicted.sum()} | {tp} | {2 * tp / max(predicted.sum() + closes.sum(), 1):.3f} |")


if __name__ == "__main__":
    main()
