"""STRIPS-HGN inputs as PyTorch Geometric data: one `HypergraphData` per (task, state), batched
by PyG's disjoint-union collation (`Batch.from_data_list`).

A hypergraph is stored as PyG attributes: `x` (N, 2) node features, `edge_attr` (E, 3)
hyperedge features, `u` (1, 2) global features, `senders` (E, S) and `receivers` (E, R) node
indices with `sender_mask` / `receiver_mask` marking the real (non-padding) slots. PyG offsets
`senders` and `receivers` by the node count of the graphs before them; `batch` says which graph
each node belongs to and `edge_attr_batch` which graph each hyperedge belongs to.

`collate` joins samples of different tasks (training); `TaskBatcher` scores many states of one
task (search): only the node features change between states, so the batch of B copies of the
task's structure is collated once per batch size and cached, and each call swaps in new `x`.
"""
from __future__ import annotations

import numpy as np
import torch
from planner.hgn.pyg import Batch, Data

from planner.hgn.hypergraph import Hypergraph

FOLLOW = ["edge_attr"]  # PyG builds `edge_attr_batch`, the graph of every hyperedge


class HypergraphData(Data):
    """A PyG `Data` whose sender / receiver indices are offset by the node count when batched."""

    def __inc__(self, key, value, *args, **kwargs):
        if key in ("senders", "receivers"):
            return self.num_nodes
        return super().__inc__(key, value, *args, **kwargs)


def hypergraph_data(hg: Hypergraph, node_features: np.ndarray) -> HypergraphData:
    """The PyG data of `hg` with node features (N, 2) of one state."""
    return HypergraphData(
        x=torch.from_numpy(np.ascontiguousarray(node_features, dtype=np.float32)),
        edge_attr=torch.from_numpy(hg.edge_features), u=torch.from_numpy(hg.global_features[None]),
        senders=torch.from_numpy(np.maximum(hg.senders, 0)), sender_mask=torch.from_numpy(hg.senders >= 0),
        receivers=torch.from_numpy(np.maximum(hg.receivers, 0)), receiver_mask=torch.from_numpy(hg.receivers >= 0))


def collate(samples: list[tuple[Hypergraph, np.ndarray]]) -> Batch:
    """One PyG `Batch` of (hypergraph, node features (N, 2)) pairs, in order."""
    return Batch.from_data_list([hypergraph_data(hg, f) for hg, f in samples], follow_batch=FOLLOW)


class TaskBatcher:
    """Builds the PyG `Batch` of B states of one task from their (B, N, 2) node features."""

    MAX_CACHED = 64

    def __init__(self, hg: Hypergraph):
        self.hg = hg
        self._cache: dict[int, Batch] = {}

    def _structure(self, b: int) -> Batch:
        if b not in self._cache:
            one = hypergraph_data(self.hg, np.zeros((self.hg.n_nodes, 2), np.float32))
            self._cache[b] = Batch.from_data_list([one] * b, follow_batch=FOLLOW)
            if len(self._cache) > self.MAX_CACHED:
                self._cache.pop(next(iter(self._cache)))
        return self._cache[b]

    def __call__(self, node_features: np.ndarray) -> Batch:
        batch = self._structure(node_features.shape[0])
        batch.x = torch.from_numpy(np.ascontiguousarray(node_features, dtype=np.float32).reshape(-1, 2))
        return batch
