"""The MOSAIC backbone and the control modules of MOSAIC, MOSAIC-CTOD and MOSAIC-COD (OCCP).

One residual encoder turns agent frames (stride 16: 8 x 8 tokens at 128 px) and demonstration
frames (4 x 4 tokens each at 64 px) into tokens; learned position (and frame) embeddings; `layers`
pre-norm self-attention layers relate all of them; the control embedding z is a linear map of the
agent tokens, each first projected to `SPATIAL_DIM` channels, flattened in image order (a mean over
tokens would discard where things are, which is what reaching needs), and normalised
(`PolicyConfig.embedding_norm`); with `demo_in_control` the last demonstration frame's tokens,
read out the same way, are concatenated to it (MOSAIC's
`concat_demo_act`). A control module is an MLP from [z, box, proprioception] (as the variant has
them) to the parameters of a discretised logistic mixture per action dimension (`skills.policy.mixture`).
The demonstration's tokens are computed once per skill (`demo_tokens`) and reused every step.
"""
from __future__ import annotations

import torch
from torch import nn

from perception.cod.model import IMAGE_MEAN, IMAGE_STD, ResidualBlock, norm
from skills.policy import mixture
from skills.policy.occp.config import ACTION_DIM, PROPRIO_DIM, STRIDE, PolicyConfig

SPATIAL_DIM = 8  # channels per agent token in the flattened read-out
MIN_STD = 1e-2  # the smallest input spread standardisation divides by (boxes and joints vary by more)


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


class BatchEmbeddingNorm(nn.BatchNorm1d):
    """A BatchNorm of the control embedding's features; a training batch of one sample (no spread
    to take) is normalised by the running statistics, as at test."""

    def forward(self, x):
        if self.training and len(x) == 1:
            return nn.functional.batch_norm(x, self.running_mean, self.running_var, self.weight, self.bias,
                                            False, 0.0, self.eps)
        return super().forward(x)


def embedding_norm(c: PolicyConfig) -> nn.Module:
    """The control embedding's normalisation (`PolicyConfig.embedding_norm`)."""
    return nn.LayerNorm(c.embedding) if c.embedding_norm == "layer" else BatchEmbeddingNorm(c.embedding)


class ControlBackbone(nn.Module):
    """Agent frame + demonstration tokens -> control embedding z (B, `PolicyConfig.control_dim`)."""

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
        self.out_norm = embedding_norm(c)
        self.demo_frame_tokens = (c.demo_size // STRIDE) ** 2
        self.demo_readout = (nn.Sequential(nn.Linear(self.demo_frame_tokens * SPATIAL_DIM, e), embedding_norm(c))
                             if c.demo_in_control else None)

    def demo_tokens(self, clips: torch.Tensor) -> torch.Tensor:
        """(B, T, 3, s, s) demonstration frames -> (B, T * n, E) tokens (once per skill)."""
        b, t = clips.shape[:2]
        tokens = self.encoder(clips.flatten(0, 1)).view(b, t, -1, self.demo_pos.shape[-1]) + self.demo_pos
        return tokens.flatten(1, 2)

    def forward(self, images: torch.Tensor, demo_tokens: torch.Tensor) -> torch.Tensor:
        """(B, `control_dim`): the agent tokens' read-out, then (`demo_in_control`) the last
        demonstration frame's."""
        tokens = torch.cat([self.encoder(images) + self.agent_pos, demo_tokens], dim=1)
        attended = self.token_proj(self.attention(tokens))
        z = self.out_norm(self.readout(attended[:, :self.agent_tokens].flatten(1)))
        if self.demo_readout is None:
            return z
        return torch.cat([z, self.demo_readout(attended[:, -self.demo_frame_tokens:].flatten(1))], dim=1)


class ControlModule(nn.Module):
    """[z, box?, proprioception?] -> (B, ACTION_DIM, 3K) mixture parameters. The control embedding
    enters scaled by a learned gate that starts at 0 (as in ReZero): early in training z varies
    little with the scene, and fed at full scale it slowed the fit of the box and proprioception
    inputs (benchmarks/skills/README.md); the gate opens as far as z helps. (`mosaic`, with z as
    its only input, has no gate.) The box and proprioception enter standardised by the training
    samples' statistics (`standardise`; identity until set): the box moves a few hundredths of the
    image between scenes and the end effector a few centimetres, which unscaled inputs let the
    MLP fit slowly and coarsely (the head probe's R^2 of y rose from 0.60 to 0.83)."""

    def __init__(self, c: PolicyConfig, box: bool):
        super().__init__()
        extra = (4 if box else 0) + (PROPRIO_DIM if c.proprio else 0)
        self.z_gate = nn.Parameter(torch.zeros(1)) if extra else None  # mosaic: z is all it has
        self.register_buffer("extra_mean", torch.zeros(extra))
        self.register_buffer("extra_std", torch.ones(extra))
        self.net = nn.Sequential(nn.Linear(c.control_dim + extra, c.hidden), nn.ReLU(inplace=True),
                                 nn.Linear(c.hidden, c.hidden), nn.ReLU(inplace=True),
                                 nn.Linear(c.hidden, ACTION_DIM * 3 * c.mixtures))

    def forward(self, z, *extra):
        if self.z_gate is None:
            return self.net(z).view(len(z), ACTION_DIM, -1)
        x = torch.cat([self.z_gate * z, (torch.cat(extra, 1) - self.extra_mean) / self.extra_std], 1)
        return self.net(x).view(len(x), ACTION_DIM, -1)

    @torch.no_grad()
    def standardise(self, mean: torch.Tensor, std: torch.Tensor, keep_outputs: bool = True) -> None:
        """Standardise the extra inputs by (mean, std) from now on. With `keep_outputs` the first
        layer is rescaled so that the module's outputs do not change (a module trained on other
        statistics trains on); without, a fresh module keeps its initialisation on the
        standardised inputs."""
        if keep_outputs:
            first = self.net[0]
            w = first.weight[:, first.in_features - len(self.extra_std):]  # the extra inputs' columns (a view)
            first.bias += w @ ((mean - self.extra_mean) / self.extra_std)
            w *= std / self.extra_std
        self.extra_mean.copy_(mean)
        self.extra_std.copy_(std)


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
        return self.control_params(self.backbone(images, demo_tokens), boxes, proprio, placing)

    def control_params(self, z, boxes=None, proprio=None, placing=None) -> torch.Tensor:
        """The mixture parameters from control embeddings z (B, `control_dim`): what `forward`
        gives after the backbone."""
        out = {name: self.control[name](z, *extra) for name, extra in self._extras(boxes, proprio).items()}
        if "control" in out:
            return out["control"]
        return torch.where(placing.view(-1, 1, 1), out["place"], out["reach"])

    def _extras(self, boxes, proprio) -> dict[str, list[torch.Tensor]]:
        """Per control module, the inputs besides z: its box (target or place) and proprioception."""
        c = self.config
        p = [proprio] if c.proprio else []
        if c.base == "mosaic":
            return {"control": p}
        if c.base == "mosaic-ctod":
            return {"control": [boxes[:, 0], *p]}
        return {"reach": [boxes[:, 0], *p], "place": [boxes[:, 1], *p]}

    def standardise_inputs(self, boxes: torch.Tensor, proprio: torch.Tensor, keep_outputs: bool = True) -> None:
        """Set each control module's input statistics from these (training) samples (a spread
        below `MIN_STD` counts as `MIN_STD`: a nearly constant input is not blown up); see
        `ControlModule.standardise` for `keep_outputs`."""
        for name, extra in self._extras(boxes, proprio).items():
            if extra:
                x = torch.cat(extra, 1)
                std = x.std(0) if len(x) > 1 else torch.ones(x.shape[1])
                self.control[name].standardise(x.mean(0), std.clamp_min(MIN_STD), keep_outputs)

    def embed(self, batch: dict) -> torch.Tensor:
        """The control embeddings z (B, `control_dim`) of a training batch (`feeds.batch_of`), each
        demonstration's tokens computed once for its samples."""
        tokens = self.backbone.demo_tokens(batch["demos"]).repeat_interleave(batch["per_demo"], dim=0)
        return self.backbone(batch["images"], tokens)

    def loss(self, batch: dict) -> torch.Tensor:
        """Behaviour cloning (eq. 3.6): the negative log-likelihood of the expert's actions."""
        return self.bc_loss(self.embed(batch), batch)

    def bc_loss(self, z: torch.Tensor, batch: dict) -> torch.Tensor:
        """`loss` from the batch's control embeddings z."""
        params = self.control_params(z, batch.get("boxes"), batch.get("proprio"), batch.get("placing"))
        return mixture.nll(params, batch["actions"], self.config.bins)
