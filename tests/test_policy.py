"""The OCCP / MOSAIC control heads: the discretised logistic mixture's likelihood and sampling."""
import math

import pytest
import torch

from skills.policy import mixture


def params(logits, means, log_scales):
    """(1, D, 3K) parameters from per-dimension lists."""
    return torch.tensor([[[*l, *m, *s] for l, m, s in zip(logits, means, log_scales)]], dtype=torch.float64)


def sigmoid(x):
    return 1 / (1 + math.exp(-x))


def test_one_logistic_gives_the_cdf_mass_of_the_bin():
    p = params([[0.0]], [[0.2]], [[math.log(0.5)]])
    half = 1 / 255
    for a in (0.0, 0.2, -0.6):
        expected = sigmoid((a + half - 0.2) / 0.5) - sigmoid((a - half - 0.2) / 0.5)
        got = mixture.log_prob(p, torch.tensor([[a]], dtype=torch.float64)).exp().item()
        assert got == pytest.approx(expected, rel=1e-9)
    assert mixture.log_prob(p, torch.tensor([[-1.0]], dtype=torch.float64)).exp().item() == \
        pytest.approx(sigmoid((-1 + half - 0.2) / 0.5), rel=1e-9)
    assert mixture.log_prob(p, torch.tensor([[1.0]], dtype=torch.float64)).exp().item() == \
        pytest.approx(1 - sigmoid((1 - half - 0.2) / 0.5), rel=1e-9)


def test_the_bins_sum_to_one_and_the_mixture_weights_its_components():
    torch.manual_seed(0)
    p = torch.randn(1, 3, 3 * 4, dtype=torch.float64)
    centres = torch.linspace(-1, 1, 256, dtype=torch.float64)
    total = sum(mixture.log_prob(p, c.repeat(1, 3)).exp() for c in centres)
    assert torch.allclose(total, torch.ones(1, 3, dtype=torch.float64), atol=1e-9)
    two = params([[math.log(0.25), math.log(0.75)]], [[-0.5, 0.5]], [[-2.0, -2.0]])
    a = torch.tensor([[0.5]], dtype=torch.float64)
    one = lambda m: mixture.log_prob(params([[0.0]], [[m]], [[-2.0]]), a).exp()
    assert mixture.log_prob(two, a).exp().item() == pytest.approx((0.25 * one(-0.5) + 0.75 * one(0.5)).item())


def test_the_loss_is_the_mean_negative_log_likelihood_summed_over_dimensions():
    p = torch.randn(5, 7, 3 * 2)
    a = torch.rand(5, 7) * 2 - 1
    assert mixture.nll(p, a).item() == pytest.approx(-mixture.log_prob(p, a).sum(1).mean().item(), rel=1e-6)


def test_samples_follow_the_weights_and_the_mode_is_the_heaviest_mean():
    p = params([[math.log(0.2), math.log(0.8)]], [[-0.5, 0.5]], [[-6.0, -6.0]]).float().expand(20_000, 1, 6)
    draws = mixture.sample(p, torch.Generator().manual_seed(1))
    share_high = (draws > 0).float().mean().item()
    assert share_high == pytest.approx(0.8, abs=0.02)
    assert draws[draws > 0].mean().item() == pytest.approx(0.5, abs=0.01)
    assert mixture.mode(p[:1]).item() == pytest.approx(0.5)
    assert draws.min() >= -1 and draws.max() <= 1
