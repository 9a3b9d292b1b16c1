"""Noise injected into the executed actions of a scripted collection (DART, Laskey et al. 2017).

A behaviour-cloned policy drifts off the expert's path and has never seen how the expert
recovers from there. Collecting with the expert's arm actions perturbed while the dataset
keeps the expert's own (clean) actions as the labels shows it: the states are off the nominal
path and their labels are the expert's corrections. The noise is Gaussian on the arm's six
dimensions (not the gripper), drawn afresh every `hold` control steps and held in between, as a
policy acting every `hold` steps would err; executed actions are clipped to [-1, 1].
"""
from __future__ import annotations

import numpy as np

HOLD_STEPS = 4  # the learned policies' action repeat (PolicyConfig.action_repeat)


class ActionNoise:
    """`perturb(action)` is the action to execute: `action` plus the current noise on the arm."""

    def __init__(self, sigma: float, seed: int, hold: int = HOLD_STEPS):
        if not sigma >= 0:
            raise ValueError(f"action noise must be >= 0, got {sigma}")
        self.sigma, self.hold = float(sigma), int(hold)
        self.rng = np.random.default_rng(np.random.SeedSequence(seed % 2**63, spawn_key=(1,)))  # apart from the scene's
        self.steps = 0
        self.noise: np.ndarray | None = None

    def perturb(self, action: np.ndarray) -> np.ndarray:
        if self.sigma == 0:
            return action
        if self.steps % self.hold == 0:
            self.noise = self.rng.normal(0.0, self.sigma, len(action) - 1)
        self.steps += 1
        executed = np.array(action, dtype=np.float64)
        executed[:-1] = np.clip(executed[:-1] + self.noise, -1.0, 1.0)
        return executed
