"""The action distribution of the MOSAIC / OCCP control heads: per action dimension, a mixture of
K discretised logistics over [-1, 1] (PixelCNN++'s, as MOSAIC uses it; the thesis' eq. 3.6).

An action value a in [-1, 1] falls into one of `bins` equal bins of width 2 / (bins - 1); its
probability under component i is the logistic CDF mass of that bin, sigma((a + w/2 - mu_i) / s_i)
- sigma((a - w/2 - mu_i) / s_i), with the two edge bins taking all the mass below -1 and above 1.
The behaviour-cloning loss is -log sum_i alpha_i P_i(a), summed over dimensions.

Parameters come as one tensor (..., D, 3K): mixture logits, means, log scales.
"""
from __future__ import annotations

import math

import torch
import torch.nn.functional as F

LOG_SCALE_MIN = -7.0


def split(params: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(logits, means, log scales), each (..., D, K), from (..., D, 3K)."""
    logits, means, log_scales = params.chunk(3, dim=-1)
    return logits, means, log_scales.clamp(min=LOG_SCALE_MIN)


def log_prob(params: torch.Tensor, actions: torch.Tensor, bins: int = 256) -> torch.Tensor:
    """log P(actions) per dimension, (..., D), of actions (..., D) in [-1, 1]."""
    logits, means, log_scales = split(params)
    x = actions.clamp(-1, 1).unsqueeze(-1) - means
    inv = torch.exp(-log_scales)
    half = 1.0 / (bins - 1)
    upper, lower = inv * (x + half), inv * (x - half)
    log_cdf_upper = F.logsigmoid(upper)                 # log sigma(upper): the mass below -1 + w/2
    log_one_minus_cdf_lower = -F.softplus(lower)        # log (1 - sigma(lower)): the mass above 1 - w/2
    mass = torch.sigmoid(upper) - torch.sigmoid(lower)
    # where the bin's mass underflows, its log from the density at the bin centre times the width
    mid = inv * x
    log_density = mid - log_scales - 2 * F.softplus(mid) + math.log(2 * half)
    log_mass = torch.where(mass > 1e-5, torch.log(mass.clamp(min=1e-12)), log_density)
    a = actions.clamp(-1, 1).unsqueeze(-1)
    log_p = torch.where(a < -0.999, log_cdf_upper, torch.where(a > 0.999, log_one_minus_cdf_lower, log_mass))
    return torch.logsumexp(log_p + F.log_softmax(logits, dim=-1), dim=-1)


def nll(params: torch.Tensor, actions: torch.Tensor, bins: int = 256) -> torch.Tensor:
    """The behaviour-cloning loss: mean over the batch of -log P(action), summed over dimensions."""
    return -log_prob(params, actions, bins).sum(-1).mean()


def sample(params: torch.Tensor, generator: torch.Generator | None = None) -> torch.Tensor:
    """Actions (..., D) drawn from the mixture (a component, then a logistic), clipped to [-1, 1]."""
    logits, means, log_scales = split(params)
    shape = logits.shape
    choice = torch.multinomial(F.softmax(logits, -1).reshape(-1, shape[-1]), 1, generator=generator).reshape(shape[:-1])
    pick = lambda t: t.gather(-1, choice.unsqueeze(-1)).squeeze(-1)
    u = torch.rand(shape[:-1], generator=generator).clamp(1e-5, 1 - 1e-5)
    return (pick(means) + torch.exp(pick(log_scales)) * (torch.log(u) - torch.log1p(-u))).clamp(-1, 1)


def mode(params: torch.Tensor) -> torch.Tensor:
    """The mean of each dimension's most probable component, clipped to [-1, 1] (a rollout's arm
    action by default, `mean` the other rule; its gripper command comes from `mass_above`)."""
    logits, means, _ = split(params)
    return means.gather(-1, logits.argmax(-1, keepdim=True)).squeeze(-1).clamp(-1, 1)


def mean(params: torch.Tensor) -> torch.Tensor:
    """Each dimension's component means weighted by the components' probabilities, clipped to
    [-1, 1] (the mixture's expectation up to the clipping of its tails at the edges). Where the
    expert's labels split between two actions in one state (holding at a waypoint, or leaving it)
    the mode keeps the heavier one for good and the mean moves by their weighted sum."""
    logits, means, _ = split(params)
    return (F.softmax(logits, dim=-1) * means).sum(-1).clamp(-1, 1)


def mass_above(params: torch.Tensor, threshold: float = 0.0) -> torch.Tensor:
    """P(action > threshold) per dimension, (..., D): the mixture's mass above it (a binary
    command such as the gripper's is decided by this, not by the mode)."""
    logits, means, log_scales = split(params)
    above = torch.sigmoid((means - threshold) * torch.exp(-log_scales))
    return (F.softmax(logits, dim=-1) * above).sum(-1)
