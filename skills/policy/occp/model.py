"""The MOSAIC backbone and the control modules of MOSAIC, MOSAIC-CTOD and MOSAIC-COD (OCCP).

One residual encoder turns agent frames (stride 16: 8 x 8 tokens at 128 px) and demonstration
frames (4 x 4 tokens each at 64 px) into tokens; learned position (and frame) embeddings; `layers`
pre-norm self-attention layers relate all of them; the control embedding z is a linear map of the
agent tokens, each first projected to `SPATIAL_DIM` channels, flattened in image order (a mean over
tokens would discard where things are, which is what reaching needs). A control module is an MLP from [z, box, proprioception] (as the variant has them)
to the parameters of a discretised logistic mixture per action dimension (`skills.policy.mixture`).
The demonstration's tokens are computed once per skill (`demo_tokens`) and reused every step.
"""
from __future__ import annotations

import torch
from torch import nn

from perception.cod.model import IMAGE_MEAN, IMAGE_STD, ResidualBlock, norm
from skills.policy import mixture
from skills.policy.occp.config import ACTION_DIM, PROPRIO_DIM, PolicyConfig

STRIDE = 16
SPATIAL_DIM = 8  # channels per agent token in the flattened read-out


class FrameEncoder(nn.Module):
    """(B, 3, S, S) in [0, 1] -> (B, (S / 16)^2, E) tokens: a stride-2 stem, three residual stages
    (widths w, 2w, 4w), a 1x1 projection to E."""

    def __init__(self, width: int, embedding: int):
        super().__init__()
        self.register_buffer("mean", torch.tensor(IMAGE_MEAN).view(1, 3, 1, 1), persistent=False)
        self.register_buffer("std", torch.tensor(IMAGE_STD).view(1, 3, 1, 1), persistent=False)
        self.net = nn.Sequential(
            nn.Conv2d(3, width, 3, 2, 1, bias=False), norm(width), nn.ReLU(inplace=True),
            ResidualBlock(width, width, 2), ResidualBlock(width, 2 * width, 2), ResidualBlock(2 * width, 4 * width, 2),
            nn.Conv2d(4 * width, embedding, 1))

    def forward(self, x):
        return self.net((x - self.mean) / self.std).flatten(2).transpose(1, 2)


class ControlBackbone(nn.Module):
    """Agent frame + demonstration tokens -> control embedding z (B, E)."""

    def __init__(self, c: PolicyConfig):
        super().__init__()
        e = c.embedding
        self.encoder = FrameEncoder(c.width, e)
        self.agent_tokens = (c.image_size // STRIDE) ** 2
        self.agent_pos = nn.Parameter(0.02 * torch.randn(self.agent_tokens, e))
        self.demo_pos = nn.Parameter(0.02 * torch.randn(c.demo_frames, (c.demo_size // STRIDE) ** 2, e))
        layer = nn.TransformerEncoderLayer(e, c.heads, 2 * e, dropout=0.0, batch_first=True, norm_first=True)
        self.attention = nn.TransformerEncoder(layer, c.layers, enable_nested_tensor=False)
        self.token_proj = nn.Linear(e, SPATIAL_DIM)
        self.readout = nn.Linear(self.agent_tokens * SPATIAL_DIM, e)
        self.out_norm = nn.LayerNorm(e)

    def demo_tokens(self, clips: torch.Tensor) -> torch.Tensor:
        """(B, T, 3, s, s) demonstration frames -> (B, T * n, E) tokens (once per skill)."""
        b, t = clips.shape[:2]
        tokens = self.encoder(clips.flatten(0, 1)).view(b, t, -1, self.demo_pos.shape[-1]) + self.demo_pos
        return tokens.flatten(1, 2)

    def forward(self, images: torch.Tensor, demo_tokens: torch.Tensor) -> torch.Tensor:
        tokens = torch.cat([self.encoder(images) + self.agent_pos, demo_tokens], dim=1)
        agent = self.token_proj(self.attention(tokens)[:, :self.agent_tokens])
        return self.out_norm(self.readout(agent.flatten(1)))


class ControlModule(nn.Module):
    """[z, box?, proprioception?] -> (B, ACTION_DIM, 3K) mixture parameters. The control embedding
    enters scaled by a learned gate that starts at 0 (as in ReZero): early in training z varies
    little with the scene, and fed at full scale it slowed the fit of the box and proprioception
    inputs (benchmarks/skills/README.md); the gate opens as far as z helps. (`mosaic`, with z as
    its only input, has no gate.)"""

    def __init__(self, c: PolicyConfig, box: bool):
        super().__init__()
        inputs = c.embedding + (4 if box else 0) + (PROPRIO_DIM if c.proprio else 0)
        self.z_gate = nn.Parameter(torch.zeros(1)) if inputs > c.embedding else None  # mosaic: z is all it has
        self.net = nn.Sequential(nn.Linear(inputs, c.hidden), nn.ReLU(inplace=True),
                                 nn.Linear(c.hidden, c.hidden), nn.ReLU(inplace=True),
                                 nn.Linear(c.hidden, ACTION_DIM * 3 * c.mixtures))

    def forward(self, z, *extra):
        x = torch.cat([z if self.z_gate is None else self.z_gate * z, *extra], 1)
        return self.net(x).view(len(x), ACTION_DIM, -1)


class PolicyNet(nn.Module):
    """The variant's backbone and control modules; `forward` gives the mixture parameters of the
    action of each sample: boxes (B, 2, 4) are [target, place] normalised to the image size,
    `placing` (B,) says which module of mosaic-cod acts (see `enable.py`)."""

    def __init__(self, config: PolicyConfig):
        super().__init__()
        self.config = config
        self.backbone = ControlBackbone(config)
        self.control = nn.ModuleDict({name: ControlModule(config, box=config.base != "mosaic")
                                      for name in config.modules})

    def forward(self, images, demo_tokens, boxes=None, proprio=None, placing=None) -> torch.Tensor:
        c = self.config
        z = self.backbone(images, demo_tokens)
        extra = [proprio] if c.proprio else []
        if c.base == "mosaic":
            return self.control["control"](z, *extra)
        if c.base == "mosaic-ctod":
            return self.control["control"](z, boxes[:, 0], *extra)
        reach = self.control["reach"](z, boxes[:, 0], *extra)
        place = self.control["place"](z, boxes[:, 1], *extra)
        return torch.where(placing.view(-1, 1, 1), place, reach)

    def loss(self, batch: dict) -> torch.Tensor:
        """Behaviour cloning (eq. 3.6): the negative log-likelihood of the expert's actions."""
        tokens = self.backbone.demo_tokens(batch["demos"]).repeat_interleave(batch["per_demo"], dim=0)
        params = self(batch["images"], tokens, batch.get("boxes"), batch.get("proprio"), batch.get("placing"))
        return mixture.nll(params, batch["actions"], self.config.bins)
