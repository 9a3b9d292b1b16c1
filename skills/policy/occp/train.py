"""Behaviour cloning of the MOSAIC / OCCP policies: the mixture's negative log-likelihood (eq. 3.6),
AdamW, gradient-norm clipping, warm-up and cosine decay, the control modules' inputs standardised
by the training samples' statistics, the validation split by whole agent episodes (or, with `holdout_variations`,
whole variations: the thesis' Table 3.12). What is trained and how batches are made is the feed's
(`skills.policy.occp.feeds`): the whole network on rendered frames, or, with `modules`, only
those control modules on the frozen backbone's control embeddings; MOSAIC's auxiliary losses
(`skills.policy.occp.auxiliary`) are added where the configuration weights them (the history's
training and validation losses stay behaviour cloning's, the auxiliary part is logged beside).
Deterministic for a seed and
resumable after a kill: the state goes to OUT/.train-state/ after every epoch and the best model
to OUT/ (with `holdout_variations` the last epoch's: `skills.demo_groups.writes_model`).
"""
from __future__ import annotations

import time
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch

from planner.train_state import load_training_state, save_training_state, warmup_cosine
from skills.demo_groups import split_episodes, writes_model
from skills.policy.occp.auxiliary import MosaicAuxiliary
from skills.policy.occp.checkpoint import save_policy
from skills.policy.occp.config import PolicyConfig, PolicyTrainConfig
from skills.policy.occp.data import PolicySteps
from skills.policy.occp.feeds import EmbeddingFeed, FrameFeed
from skills.policy.occp.model import PolicyNet


def train(steps: PolicySteps, boxes: np.ndarray, model_cfg: PolicyConfig, cfg: PolicyTrainConfig, out_dir: Path,
          metadata: dict, resume: bool = True, progress: bool = True, start: PolicyNet | None = None,
          backbone: PolicyNet | None = None) -> dict:
    """Train on `steps` with input `boxes`, writing the best model to `out_dir`; returns the summary.
    `start` (a policy of `model_cfg`) gives the initial weights, or `backbone` (a policy of any
    variant with `model_cfg`'s backbone shapes) those of the backbone alone, the control modules
    fresh; a resumed state overrides them. With `cfg.modules`, only those modules train, on the
    frozen backbone of `start` or `backbone`.
    ValueError for `cfg.modules` without either, naming a module the variant does not have, or,
    on a `backbone` alone, leaving out one of the (fresh) modules, or `cfg.modules` with auxiliary
    losses. CheckpointError for a saved state of other auxiliary weights."""
    from tqdm import tqdm

    if cfg.modules and ((start is None and backbone is None) or not set(cfg.modules) <= set(model_cfg.modules)):
        raise ValueError(f"training only the modules {cfg.modules} needs a trained policy or backbone "
                         f"(this variant has {list(model_cfg.modules)})")
    if cfg.modules and start is None and set(cfg.modules) != set(model_cfg.modules):
        raise ValueError(f"fresh control modules on a frozen backbone: train all of {list(model_cfg.modules)}, "
                         f"not {cfg.modules}")
    if cfg.modules and cfg.auxiliary:
        raise ValueError("the auxiliary losses train the backbone: they do not go with training only some modules")
    out = Path(out_dir)
    torch.manual_seed(cfg.seed)
    model = PolicyNet(model_cfg)
    if start is not None:
        model.load_state_dict(start.state_dict())
    elif backbone is not None:
        model.backbone.load_state_dict(backbone.backbone.state_dict())
    train_idx, val_idx = split_episodes(steps, cfg)
    if not (cfg.modules and start is not None):  # a refit keeps the statistics the start was trained with
        model.standardise_inputs(torch.from_numpy(np.nan_to_num(boxes[train_idx], nan=0.0)),
                                 torch.from_numpy(steps.proprio[train_idx]), keep_outputs=start is not None)
    info = {"epoch": 0, "best_val": float("inf"), "history": [], "train_seconds": 0.0}
    aux = MosaicAuxiliary.of(model, cfg)
    state = model if aux is None else torch.nn.ModuleDict({"policy": model, "aux": aux})  # what resuming restores
    feed = (EmbeddingFeed(model, steps, boxes, cfg, train_idx, val_idx, progress) if cfg.modules
            else FrameFeed(model, steps, boxes, cfg, train_idx, val_idx, aux))
    opt = torch.optim.AdamW(feed.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    sched = warmup_cosine(opt, cfg.warmup_steps, max(1, feed.batches_per_epoch * cfg.epochs))
    if resume:
        info = load_training_state(out / ".train-state", state, opt, sched) or info
        _check_auxiliary(info, cfg, out / ".train-state")
    for epoch in range(info["epoch"], cfg.epochs):
        model.train()
        torch.manual_seed(cfg.seed * 100_003 + epoch)
        batches = feed.epoch(epoch)  # an EmbeddingFeed's embeddings are made here, before the epoch's clock
        began, total, bc_total, seen = time.perf_counter(), 0.0, 0.0, 0
        bar = tqdm(batches, desc=f"train-policy epoch {epoch + 1}/{cfg.epochs}", unit="batch",
                   disable=not progress)
        for batch in bar:
            loss, n, bc = feed.loss(batch)
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(feed.parameters(), cfg.grad_clip)
            opt.step()
            sched.step()
            feed.after_step()
            total, bc_total, seen = total + loss.item() * n, bc_total + bc.item() * n, seen + n
            bar.set_postfix(loss=f"{total / seen:.3f}", sps=f"{seen / (time.perf_counter() - began):.1f}")
        seconds = time.perf_counter() - began
        model.eval()
        val = feed.val_loss()
        train_bc = bc_total / max(seen, 1)
        val = train_bc if val is None else val
        info["train_seconds"] += seconds
        info["history"].append({"epoch": epoch + 1, "train_loss": train_bc, "val_loss": val,
                                "samples_per_second": seen / seconds, "lr": opt.param_groups[0]["lr"],
                                **({"train_auxiliary_loss": (total - bc_total) / max(seen, 1)} if aux else {})})
        written, info["best_val"] = writes_model(val, info["best_val"], cfg), min(val, info["best_val"])
        if written:
            summary = {"epochs_trained": epoch + 1, "val_loss": val, "best_val_loss": info["best_val"],
                       "train_samples": len(train_idx), "val_samples": len(val_idx),
                       "samples_per_second": seen / seconds}
            save_policy(model, out, {**metadata, "training": {**asdict(cfg), **summary}})
        info["epoch"], info["auxiliary_weights"] = epoch + 1, [cfg.inverse_weight, cfg.contrastive_weight]
        save_training_state(out / ".train-state", state, opt, sched, info)
    return {"best_val_loss": info["best_val"], "epochs": info["epoch"], "history": info["history"],
            "train_seconds": info["train_seconds"]}


def _check_auxiliary(info: dict, cfg: PolicyTrainConfig, path: Path) -> None:
    """CheckpointError if the resumed state was trained with other auxiliary-loss weights (a state
    from before the weights were recorded had none)."""
    from planner.errors import CheckpointError

    saved, asked = info.get("auxiliary_weights", [0.0, 0.0]), [cfg.inverse_weight, cfg.contrastive_weight]
    if info["epoch"] and saved != asked:
        raise CheckpointError(f"the training state was made with --inverse-weight {saved[0]:g} --contrastive-weight "
                              f"{saved[1]:g}, not {asked[0]:g} / {asked[1]:g}: give those or --no-resume", str(path))
