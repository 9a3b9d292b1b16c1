"""benchmarks/skills/demo_probe.py: the control embedding's spread tells a collapsed backbone."""
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from benchmarks.skills.demo_probe import embedding_spread
from conftest import TINY_POLICY
from skills.policy.occp.config import PolicyConfig
from skills.policy.occp.model import PolicyNet


def test_the_spread_is_zero_for_a_backbone_that_ignores_its_inputs_and_the_fresh_reference_is_seeded():
    torch.manual_seed(0)
    net = PolicyNet(PolicyConfig(variant="mosaic", embedding_norm="layer", **TINY_POLICY)).eval()
    rng = np.random.default_rng(0)
    samples = SimpleNamespace(images=rng.integers(0, 256, (8, 32, 32, 3), dtype=np.uint8),
                              demos=rng.integers(0, 256, (2, 2, 16, 16, 3), dtype=np.uint8))
    demo_idx = np.array([0, 1, 0, 1, 0, 1, -1, -1])  # -1: no demonstration, left out
    spread, fresh = embedding_spread(net, samples, demo_idx, seed=0)
    assert spread == pytest.approx(fresh)  # the reference is a network of the same seed
    assert fresh > 0.05
    with torch.no_grad():
        net.backbone.readout.weight.zero_()  # z = LayerNorm(bias): one embedding for every input
    collapsed, fresh_again = embedding_spread(net, samples, demo_idx, seed=0)
    assert collapsed == pytest.approx(0.0, abs=1e-6)
    assert fresh_again == pytest.approx(fresh)
