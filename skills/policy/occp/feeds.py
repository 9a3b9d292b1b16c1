"""What the behaviour-cloning loop (`skills.policy.occp.train`) trains and on what: a feed gives
the parameters to optimise, the batches of an epoch, a batch's loss and the validation loss.

- `FrameFeed`: the whole network on the rendered frames. A batch is `demos_per_batch`
  demonstrations with `steps_per_demo` samples each, each demonstration's tokens computed once.
- `EmbeddingFeed`: only some control modules (`PolicyTrainConfig.modules`), the backbone and
  the other modules frozen. The control embedding z of every sample is computed once, before
  the first epoch's clock starts, with `demos_per_sample` random demonstrations of its
  variation (validation samples with one), so an epoch costs a pass of the control modules' MLPs only (a second or two
  against about 3 minutes of a whole-network epoch on the pick-place data on this CPU): many
  epochs of the small modules fit where one of the network would. This is how the pick-place
  policy's placing module was refitted to stop over the right bin (benchmarks/skills/README.md).

Both are deterministic for the configuration's seed.
"""
from __future__ import annotations

import numpy as np
import torch

from perception.pixels import channels_first
from skills.demo_groups import make_groups


def batch_of(steps, groups, boxes: np.ndarray) -> dict:
    """The tensors `PolicyNet.loss` takes, for `groups`; `boxes` (N, 2, 4) are the inputs the
    variant sees (ground truth or detector), NaN (out of view, not detected) as 0. `episode`,
    `step` and `group` (the index of a sample's group) are what the auxiliary losses pair by."""
    idx = np.concatenate([g for _, g in groups])
    return {"images": channels_first(steps.images[idx]),
            "demos": channels_first(steps.demos[[d for d, _ in groups]]),
            "per_demo": torch.tensor([len(g) for _, g in groups]),
            "boxes": torch.from_numpy(np.nan_to_num(boxes[idx], nan=0.0)),
            "proprio": torch.from_numpy(steps.proprio[idx]),
            "placing": torch.from_numpy(steps.placing[idx]),
            "actions": torch.from_numpy(steps.actions[idx]),
            "episode": torch.from_numpy(steps.episode[idx]), "step": torch.from_numpy(steps.step[idx]),
            "group": torch.repeat_interleave(torch.arange(len(groups)), torch.tensor([len(g) for _, g in groups]))}


class FrameFeed:
    """The whole network, batches of (demonstration, samples) groups of rendered frames; with
    `aux` (`skills.policy.occp.auxiliary.MosaicAuxiliary`) the groups of training batches are
    windows of consecutive steps and its losses are added to behaviour cloning (validation
    stays behaviour cloning alone)."""

    def __init__(self, model, steps, boxes, cfg, train_idx, val_idx, aux=None):
        self.model, self.steps, self.boxes, self.cfg, self.train_idx, self.aux = \
            model, steps, boxes, cfg, train_idx, aux
        self.val_groups = make_groups(steps, val_idx, cfg.steps_per_demo, np.random.default_rng([cfg.seed, 10**6]))
        self.batches_per_epoch = -(-len(self._groups(np.random.default_rng(0))) // cfg.demos_per_batch)

    def _groups(self, rng) -> list:
        return make_groups(self.steps, self.train_idx, self.cfg.steps_per_demo, rng, windows=self.aux is not None)

    def parameters(self):
        return list(self.model.parameters()) + (self.aux.trainable() if self.aux is not None else [])

    def epoch(self, epoch: int) -> list:
        groups = self._groups(np.random.default_rng([self.cfg.seed, epoch]))
        return [groups[i:i + self.cfg.demos_per_batch] for i in range(0, len(groups), self.cfg.demos_per_batch)]

    def loss(self, chunk, aux: bool = True) -> tuple[torch.Tensor, int, torch.Tensor]:
        """(the mean loss the batch is trained on, its samples, the behaviour-cloning part of that
        loss); `aux=False`: behaviour cloning alone."""
        batch, n = batch_of(self.steps, chunk, self.boxes), sum(len(g) for _, g in chunk)
        z = self.model.embed(batch)
        bc = self.model.bc_loss(z, batch)
        return (bc + self.aux.loss(self.model, batch, z) if aux and self.aux is not None else bc), n, bc

    def after_step(self) -> None:
        if self.aux is not None:
            self.aux.update_target(self.model)

    def val_loss(self) -> float | None:
        """The mean validation loss; None without validation samples."""
        if not self.val_groups:
            return None
        total, count = 0.0, 0
        with torch.no_grad():
            for i in range(0, len(self.val_groups), self.cfg.demos_per_batch):
                loss, n, _ = self.loss(self.val_groups[i:i + self.cfg.demos_per_batch], aux=False)
                total, count = total + loss.item() * n, count + n
        return total / count


class EmbeddingFeed:
    """The control modules `cfg.modules` on control embeddings of the frozen backbone; batches of
    `demos_per_batch * steps_per_demo` shuffled (sample, demonstration) pairs. The embeddings are
    computed on first use, so a resumed run makes them with the backbone of its saved state. Every
    sample counts in the loss, those of a frozen module with a constant share (as in the start
    policy's validation loss, which stays comparable)."""

    def __init__(self, model, steps, boxes, cfg, train_idx, val_idx, progress: bool = True):
        self.model, self.steps, self.boxes, self.cfg, self.progress = model, steps, boxes, cfg, progress
        self.batch = cfg.demos_per_batch * cfg.steps_per_demo
        for name, module in model.control.items():
            module.requires_grad_(name in cfg.modules)
        model.backbone.requires_grad_(False)
        draws = [[cfg.seed, 2 * 10**6 + k] for k in range(cfg.demos_per_sample)]
        self.train_groups = [g for d in draws for g in make_groups(steps, train_idx, cfg.steps_per_demo,
                                                                   np.random.default_rng(d))]
        self.val_groups = make_groups(steps, val_idx, cfg.steps_per_demo, np.random.default_rng([cfg.seed, 10**6]))
        self.pairs = sum(len(g) for _, g in self.train_groups)
        self.batches_per_epoch = -(-self.pairs // self.batch)
        self._train = self._val = None

    def _embed(self, groups) -> dict[str, torch.Tensor]:
        """z and the other inputs and labels of the samples of `groups` ({} for none)."""
        from tqdm import tqdm

        parts, per = [], self.cfg.demos_per_batch
        self.model.eval()
        with torch.no_grad():
            for i in tqdm(range(0, len(groups), per), desc="control embeddings (backbone frozen)", unit="batch",
                          disable=not self.progress or not groups):
                b = batch_of(self.steps, groups[i:i + per], self.boxes)
                parts.append({"z": self.model.embed(b),
                              **{k: b[k] for k in ("boxes", "proprio", "placing", "actions")}})
        return {k: torch.cat([p[k] for p in parts]) for k in parts[0]} if parts else {}

    def parameters(self):
        return [p for name in self.cfg.modules for p in self.model.control[name].parameters()]

    def epoch(self, epoch: int) -> list:
        if self._train is None:
            self._train = self._embed(self.train_groups)
        order = torch.from_numpy(np.random.default_rng([self.cfg.seed, epoch]).permutation(self.pairs))
        return [order[i:i + self.batch] for i in range(0, self.pairs, self.batch)]

    def loss(self, idx, part: dict | None = None) -> tuple[torch.Tensor, int, torch.Tensor]:
        """As `FrameFeed.loss` (behaviour cloning is all there is)."""
        d = {k: v[idx] for k, v in (self._train if part is None else part).items()}
        bc = self.model.bc_loss(d["z"], d)
        return bc, len(d["z"]), bc

    def after_step(self) -> None:
        pass

    def val_loss(self) -> float | None:
        if not self.val_groups:
            return None
        if self._val is None:
            self._val = self._embed(self.val_groups)
        with torch.no_grad():
            return self.loss(slice(None), self._val)[0].item()
