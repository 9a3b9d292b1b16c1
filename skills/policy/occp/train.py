"""Behaviour cloning of the MOSAIC / OCCP policies: the mixture's negative log-likelihood (eq. 3.6),
AdamW, gradient-norm clipping, warm-up and cosine decay, the control modules' inputs standardised
by the training samples' statistics, the validation split by whole agent episodes (or, with `holdout_variations`,
whole variations: the thesis' Table 3.12). A batch holds `demos_per_batch` demonstrations and,
for each, `steps_per_demo` samples of its variation from other episodes; each demonstration's
tokens are computed once for its samples. Deterministic for a seed and resumable after a kill:
the state goes to OUT/.train-state/ after every epoch and the best model to OUT/.
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch

from planner.train_state import load_training_state, save_training_state, warmup_cosine
from skills.demo_groups import make_groups, split_episodes
from skills.policy.occp.checkpoint import save_policy
from skills.policy.occp.config import PolicyConfig, PolicyTrainConfig
from skills.policy.occp.data import PolicySteps
from skills.policy.occp.model import PolicyNet


def batch_of(steps: PolicySteps, groups, boxes: np.ndarray) -> dict:
    """The tensors `PolicyNet.loss` takes, for `groups`; `boxes` (N, 2, 4) are the inputs the
    variant sees (ground truth or detector), NaN (out of view, not detected) as 0."""
    idx = np.concatenate([g for _, g in groups])
    image = lambda a: torch.from_numpy(a).float().div_(255)
    # contiguous: a channels-last batch of 3 crashes torch 2.14's CPU convolution backward
    return {"images": image(steps.images[idx]).permute(0, 3, 1, 2).contiguous(),
            "demos": image(steps.demos[[d for d, _ in groups]]).permute(0, 1, 4, 2, 3).contiguous(),
            "per_demo": torch.tensor([len(g) for _, g in groups]),
            "boxes": torch.from_numpy(np.nan_to_num(boxes[idx], nan=0.0)),
            "proprio": torch.from_numpy(steps.proprio[idx]),
            "placing": torch.from_numpy(steps.placing[idx]),
            "actions": torch.from_numpy(steps.actions[idx])}


def mean_loss(model: PolicyNet, steps: PolicySteps, groups, boxes, per_batch: int) -> float:
    total, count = 0.0, 0
    with torch.no_grad():
        for i in range(0, len(groups), per_batch):
            chunk = groups[i:i + per_batch]
            n = sum(len(g) for _, g in chunk)
            total += model.loss(batch_of(steps, chunk, boxes)).item() * n
            count += n
    return total / max(count, 1)


def train(steps: PolicySteps, boxes: np.ndarray, model_cfg: PolicyConfig, cfg: PolicyTrainConfig, out_dir: Path,
          metadata: dict, resume: bool = True, progress: bool = True, start: PolicyNet | None = None) -> dict:
    """Train on `steps` with input `boxes`, writing the best model to `out_dir`; returns the summary.
    `start` (a policy of `model_cfg`) gives the initial weights; a resumed state overrides them."""
    from tqdm import tqdm

    out = Path(out_dir)
    torch.manual_seed(cfg.seed)
    model = PolicyNet(model_cfg)
    if start is not None:
        model.load_state_dict(start.state_dict())
    train_idx, val_idx = split_episodes(steps, cfg)
    model.standardise_inputs(torch.from_numpy(np.nan_to_num(boxes[train_idx], nan=0.0)),
                             torch.from_numpy(steps.proprio[train_idx]), keep_outputs=start is not None)
    batches = math.ceil(len(make_groups(steps, train_idx, cfg.steps_per_demo, np.random.default_rng(0)))
                        / cfg.demos_per_batch)
    total_steps = max(1, batches * cfg.epochs)
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    sched = warmup_cosine(opt, cfg.warmup_steps, total_steps)
    info = {"epoch": 0, "best_val": float("inf"), "history": [], "train_seconds": 0.0}
    if resume:
        info = load_training_state(out / ".train-state", model, opt, sched) or info
    val_groups = make_groups(steps, val_idx, cfg.steps_per_demo, np.random.default_rng([cfg.seed, 10**6]))
    for epoch in range(info["epoch"], cfg.epochs):
        model.train()
        torch.manual_seed(cfg.seed * 100_003 + epoch)
        groups = make_groups(steps, train_idx, cfg.steps_per_demo, np.random.default_rng([cfg.seed, epoch]))
        began, total, seen = time.perf_counter(), 0.0, 0
        bar = tqdm(range(0, len(groups), cfg.demos_per_batch), desc=f"train-policy epoch {epoch + 1}/{cfg.epochs}",
                   unit="batch", disable=not progress)
        for i in bar:
            chunk = groups[i:i + cfg.demos_per_batch]
            loss = model.loss(batch_of(steps, chunk, boxes))
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), cfg.grad_clip)
            opt.step()
            sched.step()
            n = sum(len(g) for _, g in chunk)
            total, seen = total + loss.item() * n, seen + n
            bar.set_postfix(loss=f"{total / seen:.3f}", sps=f"{seen / (time.perf_counter() - began):.1f}")
        seconds = time.perf_counter() - began
        model.eval()
        val = mean_loss(model, steps, val_groups, boxes, cfg.demos_per_batch) if val_groups else total / max(seen, 1)
        info["train_seconds"] += seconds
        info["history"].append({"epoch": epoch + 1, "train_loss": total / max(seen, 1), "val_loss": val,
                                "samples_per_second": seen / seconds, "lr": opt.param_groups[0]["lr"]})
        if val < info["best_val"]:
            info["best_val"] = val
            summary = {"epochs_trained": epoch + 1, "best_val_loss": val, "train_samples": len(train_idx),
                       "val_samples": len(val_idx), "samples_per_second": seen / seconds}
            save_policy(model, out, {**metadata, "training": {**asdict(cfg), **summary}})
        info["epoch"] = epoch + 1
        save_training_state(out / ".train-state", model, opt, sched, info)
    return {"best_val_loss": info["best_val"], "epochs": info["epoch"], "history": info["history"],
            "train_seconds": info["train_seconds"]}
