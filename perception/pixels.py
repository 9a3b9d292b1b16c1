"""Camera frames as the networks take them."""
from __future__ import annotations

import numpy as np
import torch


def channels_first(pixels: np.ndarray) -> torch.Tensor:
    """uint8 frames (..., S, S, 3) -> float (..., 3, S, S) in [0, 1], contiguous (a channels-last
    batch of 3 crashes torch 2.14's CPU convolution backward)."""
    return (torch.from_numpy(np.ascontiguousarray(pixels)).float() / 255).movedim(-1, -3).contiguous()
