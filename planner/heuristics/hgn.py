"""The learned STRIPS-HGN heuristic: `--heuristic hgn --model PATH [--hgn-steps M]`.

All states of one call are scored in one batched forward pass that reuses the
task's hypergraph structure (only node features differ between states). The
network's raw output is clamped to >= 0 here, at inference (training uses the
raw output, so no gradient is lost to a ReLU); goal states score 0.
"""
from __future__ import annotations

import numpy as np

from planner.errors import PlanningInputError
from planner.hgn.checkpoint import CheckpointError, load_model
from planner.hgn.hypergraph import ArityError, build_hypergraph
from planner.task import Task


class HGNHeuristic:
    def __init__(self, task: Task, model: str | None = None, steps: int | None = None):
        import torch

        from planner.hgn.batching import TaskBatcher
        if model is None:
            raise PlanningInputError("the hgn heuristic needs --model PATH (a STRIPS-HGN checkpoint folder)")
        self.net, self.config = load_model(model)
        trained = self.net.config.steps
        self.steps = trained if steps is None else int(steps)
        if not 1 <= self.steps <= trained:
            raise CheckpointError(f"--hgn-steps {self.steps} outside the trained range 1..{trained}", str(model))
        try:
            self.hypergraph = build_hypergraph(task, self.net.config.max_senders, self.net.config.max_receivers)
        except ArityError as e:
            raise CheckpointError(f"model does not fit this task: {e}", str(model))
        self.task = task
        self.batcher = TaskBatcher(self.hypergraph)
        self.goal_mask = task.pack(task.goal)
        self._torch = torch

    def __call__(self, states: np.ndarray) -> np.ndarray:
        states = np.atleast_2d(states)
        feats = self.hypergraph.node_features(states, self.task.n_facts)
        with self._torch.inference_mode():
            out = self.net(self.batcher(feats), steps=self.steps)[-1]
        h = out.clamp(min=0).double().numpy()
        h[np.all((states & self.goal_mask) == self.goal_mask, axis=1)] = 0.0
        return h
