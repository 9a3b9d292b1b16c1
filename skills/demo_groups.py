"""Training batches of demonstration-conditioned models (the detector, the policies): samples of
agent episodes, each group of them with one demonstration of their command variation; the
validation split, and which epoch's model a trainer keeps.

Both functions take any sample set with `episode`, `variation` (per sample) and
`demo_variation` (per demonstration) arrays, and a training configuration with `seed`,
`val_fraction` and `holdout_variations`. Deterministic for a seed and an rng.
"""
from __future__ import annotations

import numpy as np


def split_episodes(samples, cfg) -> tuple[np.ndarray, np.ndarray]:
    """(train, validation) sample indices: held-out variations, else a seeded fraction of whole
    episodes (one episode alone is trained on, not held out)."""
    if cfg.holdout_variations:
        val = np.isin(samples.variation, cfg.holdout_variations)
    else:
        episodes = np.unique(samples.episode)
        count = min(len(episodes) - 1, max(1, round(len(episodes) * cfg.val_fraction)))
        val = np.isin(samples.episode, np.random.default_rng(cfg.seed).choice(episodes, count, replace=False))
    return np.flatnonzero(~val), np.flatnonzero(val)


def make_groups(samples, indices: np.ndarray, per_demo: int, rng, windows: bool = False) -> list[tuple[int, np.ndarray]]:
    """Shuffled (demonstration, samples) groups: each variation's samples of `indices` in chunks of
    `per_demo`, each chunk with a random demonstration of that variation (samples of a variation
    without any demonstration are left out). A chunk holds random samples of the variation, or,
    with `windows`, the samples of one episode in step order (`samples.step`; consecutive steps
    where `indices` holds them all), each episode cut every `per_demo` from a random offset (so
    its first and last chunks may be shorter, and an epoch's count of chunks varies a little)."""
    groups = []
    for v in np.unique(samples.variation[indices]):
        demos = np.flatnonzero(samples.demo_variation == v)
        if not len(demos):
            continue
        mine = indices[samples.variation[indices] == v]
        chunks = _windows(samples, mine, per_demo, rng) if windows else _chunks(rng.permutation(mine), per_demo)
        groups += [(int(rng.choice(demos)), chunk) for chunk in chunks]
    return [groups[i] for i in rng.permutation(len(groups))]


def _chunks(indices: np.ndarray, size: int) -> list[np.ndarray]:
    return [indices[i:i + size] for i in range(0, len(indices), size)]


def _windows(samples, indices: np.ndarray, size: int, rng) -> list[np.ndarray]:
    """Each episode's samples of `indices` in step order, cut every `size` from a random offset."""
    ordered = indices[np.lexsort((samples.step[indices], samples.episode[indices]))]
    episodes = np.split(ordered, np.flatnonzero(np.diff(samples.episode[ordered])) + 1)
    return [w for ep in episodes for w in np.split(ep, np.arange(int(rng.integers(0, size)), len(ep), size))
            if len(w)]


def writes_model(val_loss: float, best_so_far: float, cfg) -> bool:
    """Whether a trainer writes this epoch's model to OUT: where its validation loss is the lowest
    so far, or, with held-out variations, every epoch (so the last one stays): those variations are
    the generalisation test, and an epoch chosen by its loss on them would be tuned to the test."""
    return val_loss < best_so_far or bool(cfg.holdout_variations)
