"""MOSAIC's two auxiliary losses (Zhao et al. 2022), added to behaviour cloning when the training
configuration weights them (`PolicyTrainConfig.inverse_weight`, `.contrastive_weight`; MOSAIC
weights both 1). They are there to shape the backbone, so they need the whole network in training
(`FrameFeed`), and they need consecutive samples: with either weight on, a batch's groups are windows of
consecutive policy steps of one agent episode (`skills.demo_groups.make_groups(windows=True)`),
as MOSAIC trains on windows of 7 consecutive frames.

- Inverse dynamics: from the control embeddings of steps t and t + 1 of a window, an MLP makes an
  embedding that the sample's own control module (with t's box and proprioception) turns into
  the action mixture; the loss is the NLL of the expert's action at t. The control module is
  shared with behaviour cloning, as MOSAIC shares its action head; in the variants whose control
  modules gate z (all but `mosaic`, see `ControlModule`) the inverse embedding passes the same
  gate, so the loss reaches the backbone as far as the gate has opened.
- Temporal contrast (InfoNCE, as MOSAIC's ATC-style module): a sample's control embedding,
  projected and passed through a predictor, must pick out, among every sample of the batch, the
  momentum (EMA) backbone's projected embedding of a random step of its own window (possibly
  itself) seen under a strong augmentation (a random shift of up to 1/16 of the image, brightness
  and contrast jitter); scores are bilinear (a learned W), the loss their cross-entropy. Other
  copies of the positive's frame (mosaic-cod's grasp-phase samples appear twice,
  `data.grasp_for_both_modules`) are left out of its negatives.
  MOSAIC contrasts two levels (the encoder's features before and after attention); here only the
  control embedding after attention is contrasted, and the target projection follows the online
  one by EMA too.

The target backbone is updated after every optimiser step (`update_target`). Only the parts of
a weighted loss are built; everything here is saved in the training state, nothing in the
policy's checkpoint.
"""
from __future__ import annotations

import copy

import torch
from torch import nn
from torch.nn import functional as F

from skills.policy import mixture

PROJECTION = 128   # dimension of the contrasted projections
HIDDEN = 256
MOMENTUM = 0.999   # EMA rate of the target backbone per optimiser step
SHIFT = 16         # the strong view's random shift: up to image size / SHIFT pixels each way
JITTER = 0.2       # brightness and contrast factors drawn from [1 - JITTER, 1 + JITTER]


class MosaicAuxiliary(nn.Module):
    """The inverse model, the contrastive heads and the target (EMA) backbone of a policy."""

    def __init__(self, policy, inverse_weight: float, contrastive_weight: float):
        super().__init__()
        e = policy.config.control_dim
        self.inverse_weight, self.contrastive_weight = inverse_weight, contrastive_weight
        self.repeat = policy.config.action_repeat
        if inverse_weight:
            self.inverse = nn.Sequential(nn.Linear(2 * e, HIDDEN), nn.ReLU(inplace=True), nn.Linear(HIDDEN, e),
                                         nn.LayerNorm(e))
        if contrastive_weight:
            self.project = nn.Sequential(nn.Linear(e, HIDDEN), nn.ReLU(inplace=True),
                                         nn.Linear(HIDDEN, PROJECTION), nn.LayerNorm(PROJECTION))
            self.predict = nn.Linear(PROJECTION, PROJECTION)
            self.bilinear = nn.Parameter(torch.eye(PROJECTION))
            self.target_backbone = copy.deepcopy(policy.backbone).requires_grad_(False)
            self.target_project = copy.deepcopy(self.project).requires_grad_(False)

    @classmethod
    def of(cls, policy, cfg) -> "MosaicAuxiliary | None":
        """The losses `cfg` (a `PolicyTrainConfig`) weights for `policy`; None where both are off."""
        return cls(policy, cfg.inverse_weight, cfg.contrastive_weight) if cfg.auxiliary else None

    def trainable(self) -> list[nn.Parameter]:
        """The parameters the optimiser updates (the target copies follow by EMA)."""
        return [p for p in self.parameters() if p.requires_grad]

    def loss(self, policy, batch: dict, z: torch.Tensor) -> torch.Tensor:
        """The weighted sum of the two losses on a batch (`feeds.batch_of` with `episode`, `step`
        and `group`) whose control embeddings are `z`."""
        total = z.new_zeros(())
        if self.inverse_weight:
            total = total + self.inverse_weight * self.inverse_loss(policy, batch, z)
        if self.contrastive_weight:
            total = total + self.contrastive_weight * self.contrastive_loss(batch, z)
        return total

    def inverse_loss(self, policy, batch: dict, z: torch.Tensor) -> torch.Tensor:
        """NLL of the action at t from the embeddings of t and t + 1 (0 where no sample has a successor)."""
        now, then = successor_pairs(batch, self.repeat)
        if not len(now):
            return z.new_zeros(())
        h = self.inverse(torch.cat([z[now], z[then]], 1))
        pick = lambda key: None if batch.get(key) is None else batch[key][now]
        params = policy.control_params(h, pick("boxes"), pick("proprio"), pick("placing"))
        return mixture.nll(params, batch["actions"][now], policy.config.bins)

    def contrastive_loss(self, batch: dict, z: torch.Tensor) -> torch.Tensor:
        """InfoNCE of each sample against the target embedding of a random step of its window."""
        with torch.no_grad():
            tokens = self.target_backbone.demo_tokens(strong_view(batch["demos"].flatten(0, 1))
                                                      .view_as(batch["demos"]))
            tokens = tokens.repeat_interleave(batch["per_demo"], dim=0)
            keys = self.target_project(self.target_backbone(strong_view(batch["images"]), tokens))
        queries = self.predict(self.project(z))
        positive = window_positives(batch["group"])
        logits = (queries @ self.bilinear @ keys.T).masked_fill(other_copies(batch, positive), float("-inf"))
        logits = logits - logits.max(1, keepdim=True).values.detach()
        return F.cross_entropy(logits, positive)

    @torch.no_grad()
    def update_target(self, policy) -> None:
        """Move the target backbone and projection towards the online ones by (1 - MOMENTUM)."""
        if not self.contrastive_weight:
            return
        for target, online in ((self.target_backbone, policy.backbone), (self.target_project, self.project)):
            for t, o in zip(target.parameters(), online.parameters()):
                t.lerp_(o, 1 - MOMENTUM)


def successor_pairs(batch: dict, repeat: int) -> tuple[torch.Tensor, torch.Tensor]:
    """(i, j) index pairs of the batch where sample j is the next policy step of sample i's episode
    in the same group (the first such j where a step appears twice)."""
    same = (batch["group"][:, None] == batch["group"][None]) & (batch["episode"][:, None] == batch["episode"][None])
    follows = same & (batch["step"][None] == batch["step"][:, None] + repeat)
    now = torch.nonzero(follows.any(1)).flatten()
    return now, follows[now].int().argmax(1)


def window_positives(group: torch.Tensor) -> torch.Tensor:
    """For each sample, a uniformly drawn sample of its own group (itself included), by torch's RNG."""
    same = (group[:, None] == group[None]).float()
    return torch.multinomial(same, 1).squeeze(1)


def other_copies(batch: dict, positive: torch.Tensor) -> torch.Tensor:
    """(B, B) bool: entry (i, j) where sample j shows the frame of i's positive (same episode and
    step) and is not that positive itself."""
    frame = batch["episode"] * (batch["step"].max() + 1) + batch["step"]  # one id per (episode, step)
    return (frame[positive][:, None] == frame[None]) & (torch.arange(len(frame))[None] != positive[:, None])


def strong_view(images: torch.Tensor) -> torch.Tensor:
    """(B, 3, S, S) in [0, 1] -> the same images shifted by a random offset (edge pixels repeated)
    and brightness / contrast jittered, per image, by torch's RNG."""
    b, _, s, _ = images.shape
    pad = max(1, s // SHIFT)
    padded = F.pad(images, (pad,) * 4, mode="replicate")
    dx, dy = torch.randint(0, 2 * pad + 1, (2, b))
    window = torch.arange(s)
    rows, cols = (dy[:, None] + window)[:, None, :, None], (dx[:, None] + window)[:, None, None, :]
    shifted = padded[torch.arange(b)[:, None, None, None], torch.arange(images.shape[1])[None, :, None, None],
                     rows, cols]
    factor = lambda: 1 + JITTER * (2 * torch.rand(b, 1, 1, 1) - 1)
    mean = shifted.mean((1, 2, 3), keepdim=True)
    return ((shifted - mean) * factor() + mean * factor()).clamp(0, 1)
