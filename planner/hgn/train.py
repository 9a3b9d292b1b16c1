"""Training STRIPS-HGN: eq. 5.1 loss, Adam with weight decay, plateau decay, early stopping.

Deterministic for a seed: weights are initialised from it and each epoch's
shuffle is drawn from (seed, epoch), so a resumed run continues exactly where
it stopped. After every epoch the training state (weights, optimiser,
scheduler, counters) is written to OUT/.train-state/state.safetensors (planner.train_state),
and the best model so far (lowest validation loss) to OUT/ as a checkpoint.
"""
from __future__ import annotations

import random
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch

from planner.hgn.batching import collate
from planner.hgn.checkpoint import save_model
from planner.hgn.data import Sample
from planner.hgn.hypergraph import build_hypergraph, max_arities
from planner.hgn.model import HGNConfig, STRIPSHGN, hgn_loss
from planner.train_state import load_training_state, save_training_state


@dataclass
class TrainConfig:
    epochs: int = 60
    batch_size: int = 32
    lr: float = 1e-3
    weight_decay: float = 2.5e-4
    plateau_factor: float = 0.5
    plateau_patience: int = 4
    early_stop_patience: int = 10
    val_fraction: float = 0.1
    hidden: int = 32
    steps: int = 10
    seed: int = 0


def training_metadata(train_blocks: list[int], per_size: int, seed: int, labels: str, label_time_limit: float,
                      problems_solved: int, states: int, code_version: str, init_from: str | None = None) -> dict:
    """What a STRIPS-HGN checkpoint records about its data beside the hyper-parameters."""
    from planner.hgn.data import LABEL_SOURCES

    data = {"generator": "domains.blocksworld.generator (uniform states)", "train_blocks": train_blocks,
            "per_size": per_size, "seed": seed, "labels": labels,
            "label_planner": f"fast-downward {LABEL_SOURCES[labels]}", "label_time_limit_s": label_time_limit,
            "problems_solved": problems_solved, "states": states}
    if init_from:
        data["init_from"] = str(init_from)
    return {"domain": "blocksworld", "code_version": code_version, "data": data}


def split_problems(problems: list[str], fraction: float, seed: int) -> tuple[set, set]:
    """Validation problems are a seeded random `fraction` of the problems (at least one)."""
    order = sorted(problems)
    random.Random(seed).shuffle(order)
    n_val = max(1, round(len(order) * fraction)) if len(order) > 1 else 0
    return set(order[n_val:]), set(order[:n_val])


def _featurise(tasks, samples, arities):
    graphs = {name: build_hypergraph(t, *arities) for name, t in tasks.items()}
    feats = [graphs[s.problem].node_features(s.state[None], tasks[s.problem].n_facts)[0] for s in samples]
    return [(graphs[s.problem], f) for s, f in zip(samples, feats)], torch.tensor([s.label for s in samples])


def evaluate(model, items, targets, batch_size=256) -> dict:
    model.eval()
    losses, errors = [], []
    with torch.no_grad():
        for i in range(0, len(items), batch_size):
            out = model(collate(items[i:i + batch_size]))
            y = targets[i:i + batch_size]
            losses.append(hgn_loss(out, y).item() * len(y))
            errors.append((out[-1].clamp(min=0) - y).abs())
    err = torch.cat(errors)
    return {"loss": sum(losses) / len(items), "mae": err.mean().item()}


def train(tasks: dict, samples: list[Sample], cfg: TrainConfig, out_dir: str | Path, metadata: dict,
          resume: bool = True, progress: bool = True, init_from: str | Path | None = None) -> dict:
    """Train on `samples` (of `tasks`), writing the best model to `out_dir`; returns the summary.

    `init_from` starts from another checkpoint's weights (same architecture) instead of the seed's.
    """
    from tqdm import tqdm
    out = Path(out_dir)
    torch.manual_seed(cfg.seed)
    arities = tuple(max(a) for a in zip(*(max_arities(t) for t in tasks.values())))
    train_names, val_names = split_problems(list(tasks), cfg.val_fraction, cfg.seed)
    tr = [s for s in samples if s.problem in train_names]
    va = [s for s in samples if s.problem in val_names]
    tr_items, tr_y = _featurise(tasks, tr, arities)
    va_items, va_y = _featurise(tasks, va, arities)
    model = STRIPSHGN(HGNConfig(max_senders=arities[0], max_receivers=arities[1], hidden=cfg.hidden, steps=cfg.steps))
    if init_from is not None:
        from planner.hgn.checkpoint import CheckpointError, load_model
        start, _ = load_model(init_from)
        if start.config != model.config:
            raise CheckpointError(f"--init-from model {start.config} differs from the one to train {model.config}",
                                  str(init_from))
        model.load_state_dict(start.state_dict())
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    sched = torch.optim.lr_scheduler.ReduceLROnPlateau(opt, factor=cfg.plateau_factor, patience=cfg.plateau_patience)
    info = {"epoch": 0, "best_val": float("inf"), "bad_epochs": 0, "history": []}
    state_dir = out / ".train-state"
    if resume:
        info = load_training_state(state_dir, model, opt, sched) or info
    bar = tqdm(range(info["epoch"], cfg.epochs), initial=info["epoch"], total=cfg.epochs, disable=not progress,
               desc="train-gnn", unit="epoch")
    for epoch in bar:
        if info["bad_epochs"] >= cfg.early_stop_patience:
            break
        model.train()
        order = np.random.default_rng([cfg.seed, epoch]).permutation(len(tr_items))
        total = 0.0
        for i in range(0, len(order), cfg.batch_size):
            idx = order[i:i + cfg.batch_size]
            loss = hgn_loss(model(collate([tr_items[j] for j in idx])), tr_y[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += loss.item() * len(idx)
        val = evaluate(model, va_items, va_y) if va_items else {"loss": total / len(order), "mae": float("nan")}
        sched.step(val["loss"])
        info["history"].append({"epoch": epoch + 1, "train_loss": total / len(order), "val_loss": val["loss"],
                                "val_mae": val["mae"], "lr": opt.param_groups[0]["lr"]})
        if val["loss"] < info["best_val"]:
            info["best_val"], info["bad_epochs"] = val["loss"], 0
            summary = {"epochs_trained": epoch + 1, "best_val_loss": val["loss"], "best_val_mae": val["mae"],
                       "train_samples": len(tr), "val_samples": len(va),
                       "train_problems": len(train_names), "val_problems": len(val_names)}
            save_model(model, out, {**metadata, "training": {**asdict(cfg), **summary}})
        else:
            info["bad_epochs"] += 1
        info["epoch"] = epoch + 1
        save_training_state(state_dir, model, opt, sched, info)
        bar.set_postfix(train=f"{total / len(order):.3f}", val=f"{val['loss']:.3f}", mae=f"{val['mae']:.2f}")
    return {"best_val_loss": info["best_val"], "epochs": info["epoch"], "history": info["history"]}
