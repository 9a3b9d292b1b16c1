"""Training the Conditioned Object Detector: torchvision's Faster R-CNN losses, AdamW, cosine decay.

A batch holds `demos_per_batch` demonstrations and, for each, `frames_per_demo` agent frames of
the same command from other episodes: each demonstration is embedded once and its embedding
reused for its frames. The validation split holds out whole agent episodes (scene
configurations), or, with `holdout_variations`, whole command variations (the thesis'
generalisation test). Deterministic for a seed: each epoch's grouping is drawn from (seed,
epoch), so a resumed run continues exactly where it stopped. After every epoch the training
state goes to OUT/.train-state/ and the best model (lowest validation loss) to OUT/; with
`holdout_variations` the last epoch's (`skills.demo_groups.writes_model`).
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import torch

from perception.cod.checkpoint import save_detector
from perception.cod.config import CODConfig
from perception.cod.data import FrameSet
from perception.cod.model import ConditionedDetector
from perception.pixels import channels_first
from planner.train_state import load_training_state, save_training_state, warmup_cosine
from skills.demo_groups import make_groups, split_episodes, writes_model


@dataclass
class CODTrainConfig:
    epochs: int = 8
    demos_per_batch: int = 4
    frames_per_demo: int = 4
    lr: float = 1e-3
    weight_decay: float = 1e-4
    warmup_steps: int = 100
    command_batch: int = 28  # extra demonstrations per step for the auxiliary command loss only
    command_epochs: int = 0  # passes over the demonstrations on the command loss alone, before detecting
    command_lr: float = 1e-3
    val_fraction: float = 0.1
    holdout_variations: list[str] = field(default_factory=list)
    seed: int = 0


def training_metadata(env: str, datasets, agent_frames_per_episode: int, frames: FrameSet, code_version: str,
                      init_from: str | Path | None = None) -> dict:
    """What a COD checkpoint records about its data beside the hyper-parameters."""
    meta = {"env": env, "code_version": code_version,
            "data": {"datasets": [str(p) for p in datasets], "agent_frames_per_episode": agent_frames_per_episode,
                     "agent_frames": len(frames), "agent_episodes": int(len(np.unique(frames.episode))),
                     "demonstrations": int(len(frames.demos)), "variations": int(len(np.unique(frames.variation)))}}
    if init_from is not None:
        meta["init_from"] = str(init_from)
    return meta


def batch_tensors(frames: FrameSet, groups, classes: int):
    """(images (B, 3, S, S), demos (D, T, 3, s, s), frames per demo, torchvision targets) of groups."""
    idx = np.concatenate([g for _, g in groups])
    images = channels_first(frames.images[idx])
    demos = channels_first(frames.demos[[d for d, _ in groups]])
    counts = torch.tensor([len(g) for _, g in groups])
    targets = []
    for i in idx:
        keep = (frames.labels[i] >= 0) & (frames.labels[i] < classes)
        targets.append({"boxes": torch.from_numpy(frames.boxes[i][keep]),
                        "labels": torch.from_numpy(frames.labels[i][keep].astype(np.int64) + 1)})
    return images, demos, counts, targets


def command_parts(variation: str) -> tuple[str, str]:
    """'blocks/red/green' -> ('red', 'green'): what a command picks and where it places it."""
    _, pick, place = variation.split("/")
    return pick, place


def command_vocabulary(frames: FrameSet) -> tuple[set[str], set[str]]:
    """(what the demonstrations' commands pick, where they place)."""
    parts = [command_parts(v) for v in np.unique(frames.demo_variation)]
    return {p for p, _ in parts}, {q for _, q in parts}


def step_loss(model: ConditionedDetector, frames: FrameSet, groups, extra_demos=()) -> torch.Tensor:
    """Detection losses of a batch of groups, plus the auxiliary command loss of its demonstrations
    and of `extra_demos` (more demonstration indices: embedding a clip is cheap next to detecting,
    and the video encoder learns what a command is from many more clips than the detector sees)."""
    c = model.config
    images, demos, counts, targets = batch_tensors(frames, groups, len(c.classes))
    embedding = model.embed_demo(demos)
    loss = sum(model(images, embedding.repeat_interleave(counts, dim=0), targets).values())
    if c.picks:
        ids = [d for d, _ in groups] + list(extra_demos)
        if len(extra_demos):
            embedding = torch.cat([embedding, model.embed_demo(channels_first(frames.demos[list(extra_demos)]))])
        loss = loss + model.command_loss(embedding, *command_targets(c, frames.demo_variation[ids]))
    return loss


def command_targets(config: CODConfig, variations) -> tuple[torch.Tensor, torch.Tensor]:
    """(pick, place) indices into config.picks / config.places of each variation key."""
    parts = [command_parts(v) for v in variations]
    return (torch.tensor([config.picks.index(p) for p, _ in parts]),
            torch.tensor([config.places.index(q) for _, q in parts]))


def train_commands(model: ConditionedDetector, clips: np.ndarray, variations, cfg: CODTrainConfig,
                   progress: bool = True) -> list[float]:
    """The video encoder and the command heads alone, on the command loss of demonstration
    `clips` (D, T, s, s, 3) of command `variations` (`cfg.command_epochs` passes, batches of 32,
    AdamW at `cfg.command_lr`): they learn what a command picks and where it places from every
    demonstration, before the detector learns to use the embedding. Deterministic for
    `cfg.seed`; returns each pass's mean loss."""
    from tqdm import tqdm

    opt = torch.optim.AdamW(model.video_parameters(), lr=cfg.command_lr, weight_decay=cfg.weight_decay, foreach=True)
    rng = np.random.default_rng([cfg.seed, 2 * 10**6])
    picks, places = command_targets(model.config, variations)
    losses = []
    model.train()
    for epoch in tqdm(range(cfg.command_epochs), desc="train-cod commands", unit="epoch", disable=not progress):
        order, total = rng.permutation(len(clips)), 0.0
        for i in range(0, len(order), 32):
            batch = order[i:i + 32]
            loss = model.command_loss(model.embed_demo(channels_first(clips[batch])), picks[batch], places[batch])
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += loss.item() * len(batch)
        losses.append(total / len(order))
    return losses


def validation_loss(model, frames: FrameSet, indices: np.ndarray, cfg: CODTrainConfig) -> float:
    groups = make_groups(frames, indices, cfg.frames_per_demo, np.random.default_rng([cfg.seed, 10**6]))
    total, count = 0.0, 0
    with torch.no_grad():  # torchvision's detectors give losses in training mode only
        for i in range(0, len(groups), cfg.demos_per_batch):
            chunk = groups[i:i + cfg.demos_per_batch]
            n = sum(len(g) for _, g in chunk)
            total += step_loss(model, frames, chunk).item() * n
            count += n
    return total / max(count, 1)


def train(frames: FrameSet, model_cfg: CODConfig, cfg: CODTrainConfig, out_dir: Path, metadata: dict,
          resume: bool = True, progress: bool = True, start: ConditionedDetector | None = None) -> dict:
    """Train on `frames`, writing the best model to `out_dir`; returns the summary. `start` (a
    detector of config `model_cfg`) gives the initial weights of a run that is not resumed."""
    from tqdm import tqdm

    out = Path(out_dir)
    torch.manual_seed(cfg.seed)
    if not model_cfg.picks:  # the command vocabulary of the auxiliary heads, from the data
        picks, places = command_vocabulary(frames)
        model_cfg = replace(model_cfg, picks=tuple(sorted(picks)), places=tuple(sorted(places)))
    model = ConditionedDetector(model_cfg)
    if start is not None:
        model.load_state_dict(start.state_dict())
    train_idx, val_idx = split_episodes(frames, cfg)
    train_demos = np.flatnonzero(~np.isin(frames.demo_variation, cfg.holdout_variations))
    batches = math.ceil(len(make_groups(frames, train_idx, cfg.frames_per_demo, np.random.default_rng(0)))
                        / cfg.demos_per_batch)
    total_steps = max(1, batches * cfg.epochs)
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay, foreach=True)
    sched = warmup_cosine(opt, cfg.warmup_steps, total_steps)
    info = {"epoch": 0, "best_val": float("inf"), "history": [], "train_seconds": 0.0}
    state_dir = out / ".train-state"
    if resume:
        info = load_training_state(state_dir, model, opt, sched) or info
    if cfg.command_epochs and info["epoch"] == 0 and "command_losses" not in info:  # a kill during it reruns it
        begin = time.perf_counter()
        info["command_losses"] = train_commands(model, frames.demos[train_demos], frames.demo_variation[train_demos],
                                                cfg, progress)
        info["command_seconds"] = time.perf_counter() - begin
        save_training_state(state_dir, model, opt, sched, info)
    for epoch in range(info["epoch"], cfg.epochs):
        model.train()
        torch.manual_seed(cfg.seed * 100_003 + epoch)  # the heads' box sampling: the same after a resume
        rng = np.random.default_rng([cfg.seed, epoch])
        groups = make_groups(frames, train_idx, cfg.frames_per_demo, rng)
        start, total, seen = time.perf_counter(), 0.0, 0
        bar = tqdm(range(0, len(groups), cfg.demos_per_batch), desc=f"train-cod epoch {epoch + 1}/{cfg.epochs}",
                   unit="batch", disable=not progress)
        for i in bar:
            chunk = groups[i:i + cfg.demos_per_batch]
            extra = rng.choice(train_demos, min(cfg.command_batch, len(train_demos)), replace=False)
            loss = step_loss(model, frames, chunk, extra)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            n = sum(len(g) for _, g in chunk)
            total, seen = total + loss.item() * n, seen + n
            bar.set_postfix(loss=f"{total / seen:.3f}", fps=f"{seen / (time.perf_counter() - start):.1f}")
        seconds = time.perf_counter() - start
        val = validation_loss(model, frames, val_idx, cfg) if len(val_idx) else total / max(seen, 1)
        info["train_seconds"] += seconds
        info["history"].append({"epoch": epoch + 1, "train_loss": total / max(seen, 1), "val_loss": val,
                                "frames_per_second": seen / seconds, "lr": opt.param_groups[0]["lr"]})
        written, info["best_val"] = writes_model(val, info["best_val"], cfg), min(val, info["best_val"])
        if written:
            summary = {"epochs_trained": epoch + 1, "val_loss": val, "best_val_loss": info["best_val"],
                       "train_frames": len(train_idx), "val_frames": len(val_idx), "frames_per_second": seen / seconds}
            save_detector(model, out, {**metadata, "training": {**asdict(cfg), **summary}})
        info["epoch"] = epoch + 1
        save_training_state(state_dir, model, opt, sched, info)
    return {"best_val_loss": info["best_val"], "epochs": info["epoch"], "history": info["history"],
            "train_seconds": info["train_seconds"], "command_losses": info.get("command_losses", []),
            "command_seconds": info.get("command_seconds", 0.0)}
