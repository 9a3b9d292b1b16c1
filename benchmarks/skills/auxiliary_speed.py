"""What MOSAIC's auxiliary losses cost a whole-network training step of a policy at the shipped
sizes (128 px agent frames, 4 x 64 px demonstration frames, 8 demonstrations x 8 steps a batch):
the median seconds of 6 steps (after 2 warm-up steps) with behaviour cloning alone, with the
inverse-dynamics loss, and with both (`skills/policy/occp/auxiliary.py`). Random inputs: only
the time is measured.

    python benchmarks/skills/auxiliary_speed.py [--variant mosaic-p]
"""
from __future__ import annotations

import argparse
import time

import torch

from skills.policy.occp.auxiliary import MosaicAuxiliary
from skills.policy.occp.config import VARIANTS, PolicyConfig, PolicyTrainConfig
from skills.policy.occp.model import PolicyNet

DEMOS, STEPS = 8, 8


def batch() -> dict:
    n = DEMOS * STEPS
    return {"images": torch.rand(n, 3, 128, 128), "demos": torch.rand(DEMOS, 4, 3, 64, 64),
            "per_demo": torch.full((DEMOS,), STEPS), "proprio": torch.randn(n, 15),
            "placing": torch.zeros(n, dtype=torch.bool), "boxes": torch.rand(n, 2, 4),
            "actions": torch.rand(n, 7) * 2 - 1, "group": torch.arange(n) // STEPS,
            "episode": torch.arange(n) // STEPS, "step": (torch.arange(n) % STEPS) * 4}


def seconds_per_step(variant: str, inverse: float, contrastive: float, b: dict) -> float:
    net = PolicyNet(PolicyConfig(variant=variant))
    aux = MosaicAuxiliary.of(net, PolicyTrainConfig(inverse_weight=inverse, contrastive_weight=contrastive))
    opt = torch.optim.AdamW(list(net.parameters()) + (aux.trainable() if aux else []), lr=1e-3)
    times = []
    for _ in range(8):
        began = time.perf_counter()
        z = net.embed(b)
        loss = net.bc_loss(z, b) + (aux.loss(net, b, z) if aux else 0)
        opt.zero_grad()
        loss.backward()
        opt.step()
        if aux:
            aux.update_target(net)
        times.append(time.perf_counter() - began)
    return sorted(times[2:])[3]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--variant", default="mosaic-p", choices=list(VARIANTS))
    args = ap.parse_args()
    torch.manual_seed(0)
    b = batch()
    for label, inverse, contrastive in (("behaviour cloning", 0, 0), ("+ inverse", 1, 0),
                                        ("+ inverse + contrastive", 1, 1)):
        s = seconds_per_step(args.variant, inverse, contrastive, b)
        print(f"{label}: {s:.3f} s a step of {DEMOS * STEPS} samples ({DEMOS * STEPS / s:.0f} samples/s), "
              f"{torch.get_num_threads()} threads")


if __name__ == "__main__":
    main()
