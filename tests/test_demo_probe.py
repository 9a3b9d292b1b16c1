"""benchmarks/skills/demo_probe.py: the control embedding's spread tells a collapsed backbone; the
demonstration read-out tells what the tokens hold."""
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from benchmarks.skills.demo_probe import demo_readout, embedding_spread, fresh_network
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
    spread = lambda model: embedding_spread(model, samples, demo_idx, demo_tokens(model, samples), seed=0)
    fresh = spread(fresh_network(net, seed=0))
    assert spread(net) == pytest.approx(fresh)  # the reference is a network of the same seed
    assert fresh > 0.05
    with torch.no_grad():
        net.backbone.readout.weight.zero_()  # z = LayerNorm(bias): one embedding for every input
    assert spread(net) == pytest.approx(0.0, abs=1e-6)


def demo_tokens(net, samples):
    from perception.pixels import channels_first

    with torch.no_grad():
        return net.backbone.demo_tokens(channels_first(samples.demos))


def test_the_readout_tells_what_the_tokens_hold():
    objects, places = np.repeat(np.arange(4), 16), np.tile(np.repeat(np.arange(4), 4), 4)  # 4 x 4 variations, 4 each
    variation = np.array([f"pick-place/o{o}/p{p}" for o, p in zip(objects, places)])
    tokens = np.random.default_rng(0).normal(0, 1, (64, 4, 4))
    tokens[np.arange(64), 0, objects] += 6  # the first token holds the object, none the place
    obj, place = demo_readout(tokens, variation)
    assert obj > 0.95 and place < 0.5  # chance: 0.25
    tokens[np.arange(64), 1, places] += 6
    assert min(demo_readout(tokens, variation)) > 0.95
