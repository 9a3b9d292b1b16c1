"""benchmarks/skills/demo_probe.py: the control embedding's spread tells a collapsed backbone; the
demonstration read-out tells what the tokens hold."""
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from benchmarks.skills.demo_probe import READOUT_RIDGE, demo_readout, embedding_spread, fresh_network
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
    assert spread(fresh_network(net, seed=0)) == pytest.approx(fresh)  # rebuilt, not a copy of `net`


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
    noise = np.random.default_rng(1).normal(0, 1, (64, 64, 64))  # far more features than demonstrations
    assert max(demo_readout(noise, variation)) < 0.45  # the held-out label is not read back from itself


def test_the_readout_is_the_refit_without_each_demonstration():
    objects, places = np.repeat(np.arange(4), 4), np.tile(np.arange(4), 4)
    variation = np.array([f"pick-place/o{o}/p{p}" for o, p in zip(objects, places)])
    tokens = np.random.default_rng(2).normal(0, 1, (16, 5, 6))
    tokens[np.arange(16), :, objects] += 1.0
    x = tokens.reshape(16, -1)
    x = (x - x.mean(0)) / (x.std(0) + 1e-8)
    expected = []
    for labels in (objects, places):
        y, right = np.eye(4)[labels], 0
        for i in range(16):
            rest = np.arange(16) != i
            xr, mean_x, mean_y = x[rest], x[rest].mean(0), y[rest].mean(0)
            kernel = (xr - mean_x) @ (xr - mean_x).T / x.shape[1]
            alpha = np.linalg.solve(kernel + READOUT_RIDGE * np.eye(15), y[rest] - mean_y)
            pred = (x[i] - mean_x) @ (xr - mean_x).T / x.shape[1] @ alpha + mean_y
            right += int(pred.argmax() == labels[i])
        expected.append(right / 16)
    assert demo_readout(tokens, variation) == pytest.approx(tuple(expected))
    assert 0.25 < expected[0] < 1  # the case is neither trivial nor hopeless
