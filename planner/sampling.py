"""States of a task reached by random walks from its initial state (test and benchmark inputs)."""
from __future__ import annotations

import numpy as np

from planner.successors import successors
from planner.task import Task


def random_walk_states(task: Task, n: int, seed: int = 0, max_length: int = 30) -> np.ndarray:
    """(n, n_words) bitset states: each the end of a walk of a uniform random length in
    [0, max_length) from the initial state, one uniformly chosen applicable operator per step
    (a walk stops early at a state without successors). Deterministic for a seed."""
    rng = np.random.default_rng(seed)
    pre, add, dele = task.masks()
    ops = np.empty(task.n_ops, np.int64)
    succ = np.empty((task.n_ops, task.n_words), np.uint64)
    out = []
    for _ in range(n):
        state = task.initial_state()
        for _ in range(rng.integers(0, max_length)):
            k = successors(state, pre, add, dele, ops, succ)
            if k == 0:
                break
            state = succ[rng.integers(k)].copy()
        out.append(state)
    return np.stack(out)
