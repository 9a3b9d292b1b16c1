"""STRIPS-HGN (Shen, Trevizan and Thiébaux, ICAPS 2020): a hypergraph network heuristic.

Encode-process-decode over a batch of hypergraphs stored as one disjoint
union (a PyTorch Geometric `Batch`, see `planner.hgn.batching`): nodes and
hyperedges of all graphs are concatenated, sender / receiver indices are offset
per graph, `batch` and `edge_attr_batch` say which graph each belongs to. Message passing is gather
(node latents of each hyperedge's senders and receivers, padded to the
model's arities), update (MLPs), scatter-add (hyperedge latents onto their
receivers; node and edge latents onto their graph).

One core step, repeated M times with shared weights:
  edge   e' = MLP([e0, e, v_senders..., v_receivers..., u0, u])
  node   v' = MLP([v0, v, sum of e' over hyperedges receiving v, u0, u])
  global u' = MLP([u0, u, sum v', sum e'])
and after every step a decoder MLP(u') gives that step's estimate h_t.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from torch import nn

from planner.hgn.pyg import Batch, scatter

GLOBAL_SCALE = 0.01  # #nodes and #hyperedges are in the hundreds


@dataclass
class HGNConfig:
    max_senders: int
    max_receivers: int
    hidden: int = 32
    steps: int = 10

    def to_dict(self) -> dict:
        return asdict(self)


def mlp(n_in: int, hidden: int, n_out: int | None = None) -> nn.Sequential:
    n_out = hidden if n_out is None else n_out
    layers = [nn.Linear(n_in, hidden), nn.ReLU(), nn.Linear(hidden, n_out)]
    if n_out == hidden:
        layers.append(nn.ReLU())
    return nn.Sequential(*layers)


def scatter_sum(values: torch.Tensor, index: torch.Tensor, size: int) -> torch.Tensor:
    """Rows of `values` summed into `size` rows by `index` (PyG's scatter)."""
    return scatter(values, index, dim=0, dim_size=size, reduce="sum")


class STRIPSHGN(nn.Module):
    def __init__(self, config: HGNConfig):
        super().__init__()
        self.config = config
        h, s, r = config.hidden, config.max_senders, config.max_receivers
        self.encode_node, self.encode_edge, self.encode_global = mlp(2, h), mlp(3, h), mlp(2, h)
        self.edge_block = mlp(2 * h + (s + r) * h + 2 * h, h)
        self.node_block = mlp(2 * h + h + 2 * h, h)
        self.global_block = mlp(2 * h + 2 * h, h)
        self.decoder = mlp(h, h, 1)

    def forward(self, g: Batch, steps: int | None = None) -> torch.Tensor:
        """Estimates after each core step, shape (steps, graphs); raw (may be < 0).

        `g` is a PyG batch of `planner.hgn.batching.HypergraphData`."""
        steps = self.config.steps if steps is None else steps
        n_nodes, n_graphs = g.x.shape[0], g.u.shape[0]
        v0, e0 = self.encode_node(g.x), self.encode_edge(g.edge_attr)
        u0 = self.encode_global(g.u * GLOBAL_SCALE)
        v, e, u = v0, e0, u0
        pad = v0.new_zeros((1, v0.shape[1]))
        recv_edge = torch.arange(g.receivers.shape[0], device=v0.device).unsqueeze(1).expand_as(g.receivers)
        recv_edge, recv_node = recv_edge[g.receiver_mask], g.receivers[g.receiver_mask]
        senders = torch.where(g.sender_mask, g.senders, n_nodes)  # padding reads the zero row
        receivers = torch.where(g.receiver_mask, g.receivers, n_nodes)
        node_graph, edge_graph = g.batch, g.edge_attr_batch
        outputs = []
        for _ in range(steps):
            table = torch.cat([v, pad])
            u_edge = torch.cat([u0, u], 1)[edge_graph]
            e = self.edge_block(torch.cat([e0, e, table[senders].flatten(1), table[receivers].flatten(1), u_edge], 1))
            incoming = scatter_sum(e[recv_edge], recv_node, n_nodes)
            v = self.node_block(torch.cat([v0, v, incoming, torch.cat([u0, u], 1)[node_graph]], 1))
            u = self.global_block(torch.cat([u0, u, scatter_sum(v, node_graph, n_graphs),
                                             scatter_sum(e, edge_graph, n_graphs)], 1))
            outputs.append(self.decoder(u).squeeze(1))
        return torch.stack(outputs)


def hgn_loss(outputs: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
    """Eq. 5.1: squared error of every step's output, averaged over steps and samples."""
    return ((outputs - targets.unsqueeze(0)) ** 2).mean()
