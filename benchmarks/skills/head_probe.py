"""How fast the mixture-of-logistics head learns, without images: an MLP control head (the
policies' own: 2 x 256 hidden, 3 logistics per action dimension) on the ground-truth boxes,
proprioception and the placing flag of the policy samples, trained with the behaviour-cloning NLL
at several learning rates and batch sizes (optionally with noise inputs standing in for an
uninformative control embedding, gated or not); prints the validation NLL and the R^2 of the mixture's
mode per action dimension. This is the probe that set `PolicyTrainConfig`'s learning rate and batch.

    python benchmarks/skills/head_probe.py --data runs/cod-pick-place/ur5e.hdf5 runs/cod-pick-place/panda.hdf5 \
        --env pick-place --runs 5e-4:32 2e-3:32 2e-3:64 2e-3:128 2e-3:64:128 2e-3:64:128:gated --steps 2700

It reads the frames cache `tamp train-policy` writes (rendering them first if missing).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch
from torch import nn


class Head(nn.Module):
    """The control head on [gate * noise, x]: `noise` N(0, 1) inputs per sample stand in for an
    uninformative control embedding; `gated` scales them by a learned scalar that starts at 0."""

    def __init__(self, inputs: int, outputs: int, noise: int, gated: bool):
        super().__init__()
        self.noise = noise
        self.gate = nn.Parameter(torch.zeros(1)) if gated else None
        self.net = nn.Sequential(nn.Linear(inputs + noise, 256), nn.ReLU(), nn.Linear(256, 256), nn.ReLU(),
                                 nn.Linear(256, outputs * 9))

    def forward(self, x):
        z = torch.randn(len(x), self.noise)
        return self.net(torch.cat([z if self.gate is None else self.gate * z, x], 1))


def probe(x: torch.Tensor, y: torch.Tensor, lr: float, batch: int, steps: int, noise: int = 0, gated: bool = False,
          standardise: bool = False, seed: int = 0) -> tuple[float, np.ndarray]:
    """(validation NLL, R^2 of the mode per dimension) of a head trained on 90% of the samples;
    `standardise`: inputs scaled to zero mean and unit variance over the training samples."""
    from skills.policy import mixture

    order = torch.randperm(len(x), generator=torch.Generator().manual_seed(seed))
    cut = int(0.9 * len(x))
    train, val = order[:cut], order[cut:]
    if standardise:
        x = (x - x[train].mean(0)) / x[train].std(0).clamp_min(1e-6)
    torch.manual_seed(seed)
    head = Head(x.shape[1], y.shape[1], noise, gated)
    opt = torch.optim.AdamW(head.parameters(), lr=lr, weight_decay=1e-4)
    draw = torch.Generator().manual_seed(seed + 1)
    for _ in range(steps):
        b = train[torch.randint(len(train), (batch,), generator=draw)]
        loss = mixture.nll(head(x[b]).view(batch, y.shape[1], 9), y[b])
        opt.zero_grad()
        loss.backward()
        opt.step()
    with torch.no_grad():
        params = head(x[val]).view(len(val), y.shape[1], 9)
        mode = mixture.mode(params)
        r2 = 1 - ((mode - y[val]) ** 2).mean(0) / y[val].var(0)
        return mixture.nll(params, y[val]).item(), r2.numpy()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", type=Path, nargs="+", required=True)
    ap.add_argument("--env", required=True)
    ap.add_argument("--runs", nargs="+", default=["5e-4:32", "2e-3:32", "2e-3:64", "2e-3:128"],
                    metavar="LR:BATCH[:NOISE[:gated]][:norm]", help="NOISE: that many N(0, 1) inputs added; "
                    "gated: scaled by a learned scalar from 0; norm: inputs standardised")
    ap.add_argument("--steps", type=int, default=2700)
    ap.add_argument("--cache", type=Path, default=Path("runs/policy-frames"))
    args = ap.parse_args()
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.data import load

    torch.set_num_threads(1)
    c = PolicyConfig()
    steps = load(args.data, args.env, args.cache, c.image_size, c.action_repeat, c.demo_frames, c.demo_size)
    x = torch.from_numpy(np.c_[np.nan_to_num(steps.boxes.reshape(len(steps), -1)), steps.proprio,
                               steps.placing[:, None]].astype(np.float32))
    y = torch.from_numpy(steps.actions)
    print(f"{len(steps)} samples; {args.steps} steps per run")
    print("| lr | batch | noise inputs | val NLL | R^2 of the mode: x, y, z, rx, ry, rz, gripper |\n|---|---|---|---|---|")
    for run in args.runs:
        lr, batch, *rest = run.split(":")
        flags = {f for f in rest if not f.isdigit()}
        noise, gated, norm = int(next((f for f in rest if f.isdigit()), 0)), "gated" in flags, "norm" in flags
        nll, r2 = probe(x, y, float(lr), int(batch), args.steps, noise, gated, norm)
        print(f"| {lr} | {batch} | {noise}{' gated' if gated else ''}{' standardised' if norm else ''} | {nll:.2f} | "
              f"{', '.join(f'{v:.2f}' for v in r2)} |", flush=True)


if __name__ == "__main__":
    main()
