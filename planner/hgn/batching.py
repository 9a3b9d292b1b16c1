"""Disjoint-union batches of hypergraphs (see model.GraphBatch).

`collate` joins samples of different tasks (training); `TaskBatcher` scores
many states of one task (search), reusing the task's structure: only the
node features change between states, so the tiled index tensors are built
once per batch size and cached.
"""
from __future__ import annotations

import numpy as np
import torch

from planner.hgn.hypergraph import Hypergraph
from planner.hgn.model import GraphBatch


def _offset(idx: np.ndarray, offset: int) -> np.ndarray:
    return np.where(idx >= 0, idx + offset, -1)


def collate(samples: list[tuple[Hypergraph, np.ndarray]]) -> GraphBatch:
    """Batch (hypergraph, node features (N, 2)) pairs into one GraphBatch."""
    nodes, edges, glob, send, recv, ng, eg = [], [], [], [], [], [], []
    offset = 0
    for i, (hg, feats) in enumerate(samples):
        nodes.append(feats)
        edges.append(hg.edge_features)
        glob.append(hg.global_features)
        send.append(_offset(hg.senders, offset))
        recv.append(_offset(hg.receivers, offset))
        ng.append(np.full(hg.n_nodes, i))
        eg.append(np.full(hg.n_edges, i))
        offset += hg.n_nodes
    cat = lambda xs, dtype: torch.from_numpy(np.concatenate(xs).astype(dtype))
    return GraphBatch(cat(nodes, np.float32), cat(edges, np.float32), torch.from_numpy(np.stack(glob)),
                      cat(send, np.int64), cat(recv, np.int64), cat(ng, np.int64), cat(eg, np.int64))


class TaskBatcher:
    """Builds GraphBatches of B states of one task from their (B, N, 2) node features."""

    def __init__(self, hg: Hypergraph):
        self.hg = hg
        self._cache: dict[int, tuple] = {}

    def _structure(self, b: int):
        if b not in self._cache:
            hg = self.hg
            offsets = (np.arange(b) * hg.n_nodes)[:, None, None]
            tile = lambda idx: torch.from_numpy(np.where(idx[None] >= 0, idx[None] + offsets, -1).reshape(-1, idx.shape[1]))
            self._cache[b] = (
                torch.from_numpy(np.tile(hg.edge_features, (b, 1))),
                torch.from_numpy(np.tile(hg.global_features, (b, 1))),
                tile(hg.senders), tile(hg.receivers),
                torch.arange(b).repeat_interleave(hg.n_nodes), torch.arange(b).repeat_interleave(hg.n_edges))
            if len(self._cache) > 64:
                self._cache.pop(next(iter(self._cache)))
        return self._cache[b]

    def __call__(self, node_features: np.ndarray) -> GraphBatch:
        b = node_features.shape[0]
        edges, glob, send, recv, ng, eg = self._structure(b)
        return GraphBatch(torch.from_numpy(node_features.reshape(-1, 2)), edges, glob, send, recv, ng, eg)
