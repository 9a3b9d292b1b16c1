"""Blind heuristic: 0 on goal states, the cheapest operator cost elsewhere (as Fast Downward)."""
from __future__ import annotations

import numpy as np

from planner.task import Task


class Blind:
    def __init__(self, task: Task):
        self.goal_mask = task.pack(task.goal)
        self.step = float(task.cost.min()) if task.n_ops else 0.0

    def __call__(self, states: np.ndarray) -> np.ndarray:
        states = np.atleast_2d(states)
        at_goal = np.all((states & self.goal_mask) == self.goal_mask, axis=1)
        return np.where(at_goal, 0.0, self.step)
