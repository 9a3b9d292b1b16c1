"""The delete-relaxation hypergraph of a STRIPS task (STRIPS-HGN's input).

Nodes are facts; each operator is a hyperedge whose senders are its
preconditions and whose receivers are its add effects. Node features are
``[in state, in goal]`` (only the first column depends on the state), hyperedge
features ``[cost, |pre|, |add|]``, global features ``[#nodes, #hyperedges]``.
Sender and receiver lists are padded with -1 to fixed widths (the domain's
maximum arities), so an edge block can concatenate their embeddings in order.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.task import Task


class ArityError(ValueError):
    """A task has operators with more preconditions or add effects than a model supports."""


@dataclass(frozen=True, eq=False)
class Hypergraph:
    n_nodes: int
    senders: np.ndarray     # (E, max_senders) int64, -1 = padding
    receivers: np.ndarray   # (E, max_receivers) int64, -1 = padding
    edge_features: np.ndarray   # (E, 3) float32
    goal: np.ndarray        # (N,) float32, 1 for goal facts
    global_features: np.ndarray  # (2,) float32

    @property
    def n_edges(self) -> int:
        return self.senders.shape[0]

    def node_features(self, states: np.ndarray, n_facts: int) -> np.ndarray:
        """(B, N, 2) features of a batch of bitset states."""
        bits = np.unpackbits(np.ascontiguousarray(states).astype("<u8").view(np.uint8).reshape(len(states), -1),
                             axis=1, bitorder="little")[:, :n_facts]
        out = np.empty((len(states), self.n_nodes, 2), dtype=np.float32)
        out[:, :, 0] = bits
        out[:, :, 1] = self.goal
        return out


def _padded(task: Task, ptr: np.ndarray, idx: np.ndarray, width: int, what: str) -> np.ndarray:
    counts = np.diff(ptr)
    if len(counts) and counts.max() > width:
        raise ArityError(f"task {task.name} has an operator with {counts.max()} {what}; "
                         f"the model supports at most {width}")
    out = np.full((task.n_ops, width), -1, dtype=np.int64)
    cols = np.arange(len(idx)) - np.repeat(ptr[:-1], counts)
    out[np.repeat(np.arange(task.n_ops), counts), cols] = idx
    return out


def max_arities(task: Task) -> tuple[int, int]:
    """(most preconditions, most add effects) of any operator."""
    pre = int(np.diff(task.pre_ptr).max()) if task.n_ops else 0
    add = int(np.diff(task.add_ptr).max()) if task.n_ops else 0
    return pre, add


def build_hypergraph(task: Task, max_senders: int | None = None, max_receivers: int | None = None) -> Hypergraph:
    """The hypergraph of `task`, padded to the given arities (default: the task's own)."""
    own_s, own_r = max_arities(task)
    max_senders = own_s if max_senders is None else max_senders
    max_receivers = own_r if max_receivers is None else max_receivers
    senders = _padded(task, task.pre_ptr, task.pre_idx, max_senders, "preconditions")
    receivers = _padded(task, task.add_ptr, task.add_idx, max_receivers, "add effects")
    edge_features = np.stack([task.cost, np.diff(task.pre_ptr), np.diff(task.add_ptr)], axis=1).astype(np.float32)
    goal = np.zeros(task.n_facts, dtype=np.float32)
    goal[task.goal] = 1.0
    return Hypergraph(task.n_facts, senders, receivers, edge_features.reshape(-1, 3), goal,
                      np.array([task.n_facts, task.n_ops], dtype=np.float32))
