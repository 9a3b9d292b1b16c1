"""Demonstration clips: what a conditioned detector or policy is shown of a command.

A clip is `frames` front-camera images spread evenly over a scripted demonstrator (Panda)
episode, first and last step included, resized to `size` pixels: (T, size, size, 3) uint8.
Episodes run without a camera and only the clip's frames are rendered, from the stored states.
"""
from __future__ import annotations

import numpy as np

DEMONSTRATOR = "panda"


def frame_indices(length: int, count: int) -> np.ndarray:
    """`count` step indices spread evenly over an episode of `length` steps, first and last included."""
    return np.unique(np.linspace(0, length - 1, count).round().astype(int))


def render_clip(env, states, frames: int, size: int) -> np.ndarray:
    """The clip of an episode given by its simulator `states`, rendered in `env` (then resized)."""
    from skills.replay import resize

    images = []
    for t in frame_indices(len(states), frames):
        env.restore_state(states[t])
        images.append(resize(env.camera_image("front", depth=False)["rgb"], size))
    return np.stack(images)


def demonstrate(variation: str, cubes=None, seed: int = 0, frames: int = 4, size: int = 64,
                camera_size: int = 128) -> np.ndarray:
    """A fresh clip of `variation` performed by the scripted Panda on a random scene (of `cubes`
    for blocks) drawn from `seed`."""
    from skills.episodes import run_episode_retrying
    from skills.sim import make_env

    env_name = variation.split("/")[0]
    extra = {"cubes": list(cubes)} if env_name == "blocks" and cubes else {}
    env = make_env(env_name, robot=DEMONSTRATOR, camera_size=camera_size, seed=seed, **extra)
    try:
        episode, _, _ = run_episode_retrying(env, variation, seed, render=False)
        return render_clip(env, episode.steps["states"], frames, size)
    finally:
        env.close()
