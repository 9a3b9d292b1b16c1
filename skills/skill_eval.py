"""Single-step skill evaluation with the thesis' metrics (Tables 3.5-3.12): rollouts of a policy
on fresh scenes (seeds unseen in training) of each chosen variation, `episodes` per variation and
repeat; per repeat the rate of each outcome over all its episodes; reported as mean and standard
deviation over the repeats.
"""
from __future__ import annotations

import time
import zlib

import numpy as np

# the thesis' metric -> the SkillOutcome field it counts
METRICS = {"reaching": "reached", "picking": "picked", "success": "success", "reaching_wrong": "reached_wrong",
           "picking_wrong": "picked_wrong", "success_wrong_object": "success_wrong_object",
           "place_wrong_correct_object": "place_wrong"}


EVAL_SEEDS = 2**31  # collection seeds are seed * 1000003 + i, demonstrations' about 9e8: far below


def episode_seed(seed: int, repeat: int, variation: str, episode: int) -> int:
    """A seed per rollout, apart from the collection and demonstration seeds; a hash of the
    variation's key, not its position, so any split of the variations over processes rolls out
    the same scenes."""
    return EVAL_SEEDS + zlib.crc32(f"{seed}/{repeat}/{variation}/{episode}".encode()) % 2**30


def evaluate_skill(policy, env, variations: list[str], episodes: int, repeats: int, seed: int, progress=None,
                   after_episode=None) -> dict:
    """Rates (fractions) of every metric with `_std`, episodes, simulator aborts and, for a policy
    that counts its compute (`compute_seconds`, `compute_steps`), `policy_steps` and `ms_per_step`.
    `per_repeat` holds each metric's rate per repeat (to merge runs over parts of the variations).
    `after_episode(variation, repeat, episode, outcome)` is called after each rollout."""
    from skills.episodes import run_episode_retrying

    per_repeat = {name: [] for name in METRICS}
    sim_errors, start = 0, time.perf_counter()
    for r in range(repeats):
        outcomes = []
        for variation in variations:
            for e in range(episodes):
                episode, _, errors = run_episode_retrying(env, variation, episode_seed(seed, r, variation, e),
                                                          render=False, policy=policy)
                outcomes.append(episode.outcome)
                sim_errors += errors
                if after_episode:
                    after_episode(variation, r, e, episode.outcome)
                if progress:
                    progress(1)
        for name, field in METRICS.items():
            per_repeat[name].append(float(np.mean([getattr(o, field) for o in outcomes])))
    steps = getattr(policy, "compute_steps", 0)
    result = summarise(per_repeat)
    result.update(episodes=episodes * len(variations) * repeats, repeats=repeats, variations=variations,
                  sim_errors=sim_errors, seconds=time.perf_counter() - start, policy_steps=steps or None,
                  ms_per_step=1000 * policy.compute_seconds / steps if steps else None)
    return result


def summarise(per_repeat: dict[str, list[float]]) -> dict:
    """Each metric's mean and `_std` over the repeats, and the per-repeat rates (`per_repeat`)."""
    result: dict = {"per_repeat": per_repeat}
    for name, rates in per_repeat.items():
        result[name], result[f"{name}_std"] = float(np.mean(rates)), float(np.std(rates))
    return result


def markdown(result: dict, name: str) -> list[str]:
    """The thesis' layout: one row, percentages mean ± std over the repeats."""
    cell = lambda k: f"{100 * result[k]:.1f} ± {100 * result[k + '_std']:.1f}"
    head = ["Reaching", "Picking", "Success", "Reaching Wrong", "Picking Wrong", "Success Wrong Obj.",
            "Place Wrong Correct Obj."]
    return ["| policy | " + " | ".join(head) + " |", "|---|" + "---|" * len(head),
            f"| {name} | " + " | ".join(cell(k) for k in METRICS) + " |"]
