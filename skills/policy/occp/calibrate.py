"""The reaching module's gripper-close threshold, calibrated on the validation samples.

The reaching module closes the gripper once in a skill (the enable signal then hands over for
good), and its samples hold few "close" labels (the first close and the grasp phase against the
whole approach), so its mixture rarely puts more than half its mass on closing, even where the
expert would close: the arm then waits at the object for ever. The threshold on the mass above 0
at which the policy closes is chosen instead as the one with the best F1 score of "close"
against the expert's labels on the held-out validation samples of the reaching module (never on
evaluation rollouts); the placing module keeps 0.5.
"""
from __future__ import annotations

import numpy as np
import torch

from skills.policy import mixture

GRID = np.round(np.arange(0.02, 0.51, 0.02), 2)


def close_probabilities(model, steps, boxes: np.ndarray, idx: np.ndarray, per_batch: int = 64) -> np.ndarray:
    """The mixture's mass above 0 of the gripper dimension for samples `idx` (their own modules)."""
    out = []
    with torch.no_grad():
        for start in range(0, len(idx), per_batch):
            i = idx[start:start + per_batch]
            tokens = []
            for v in steps.variation[i]:  # a demonstration of the sample's variation (the first one)
                tokens.append(int(np.flatnonzero(steps.demo_variation == v)[0]))
            demos = torch.from_numpy(steps.demos[tokens]).float().div_(255).permute(0, 1, 4, 2, 3).contiguous()
            images = torch.from_numpy(steps.images[i]).float().div_(255).permute(0, 3, 1, 2).contiguous()
            params = model(images, model.backbone.demo_tokens(demos),
                           torch.from_numpy(np.nan_to_num(boxes[i], nan=0.0)), torch.from_numpy(steps.proprio[i]),
                           torch.from_numpy(steps.placing[i]))
            out.append(mixture.mass_above(params)[:, -1].numpy())
    return np.concatenate(out) if out else np.zeros(0)


def best_threshold(probabilities: np.ndarray, closes: np.ndarray) -> tuple[float, float]:
    """(threshold of GRID with the best F1 of `probabilities > threshold` against `closes`, that F1);
    (0.5, 0.0) without any close to find."""
    closes = np.asarray(closes, bool)
    if not closes.any():
        return 0.5, 0.0
    scores = []
    for t in GRID:
        predicted = probabilities > t
        tp = float((predicted & closes).sum())
        scores.append(2 * tp / max(predicted.sum() + closes.sum(), 1))
    best = int(np.argmax(scores))
    return float(GRID[best]), float(scores[best])
