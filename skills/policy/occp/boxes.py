"""The boxes a policy variant is fed: the ground truth (-gt-bb) or the detector's top `target` and
`target-place` boxes, normalised to the image size; NaN where there is none (the trainer and the
policy feed zeros)."""
from __future__ import annotations

import numpy as np
import torch

BOX_CLASSES = ("target", "target-place")


def detected_boxes(detector, image: np.ndarray, embedding: torch.Tensor) -> np.ndarray:
    """(2, 4) [target, place] of one (S, S, 3) uint8 frame, from the detector conditioned on
    `embedding` (its demonstration's, made once per skill)."""
    from perception.cod.evaluate import top_boxes

    tensor = torch.from_numpy(np.ascontiguousarray(image)).permute(2, 0, 1)[None].float() / 255
    with torch.inference_mode():
        top = top_boxes(detector.detect(tensor, embedding)[0], detector.config.classes)
    return np.stack([top.get(name, np.full(4, np.nan)) for name in BOX_CLASSES]).astype(np.float32) / image.shape[0]


def detector_boxes(steps, detector, progress=None) -> np.ndarray:
    """(N, 2, 4) detected boxes of every sample of `steps`, the detector conditioned on one
    demonstration of the sample's variation (the first; embedded once per variation)."""
    embeddings = {}
    out = np.full((len(steps), 2, 4), np.nan, np.float32)
    for i, (image, variation) in enumerate(zip(steps.images, steps.variation)):
        if variation not in embeddings:
            demos = np.flatnonzero(steps.demo_variation == variation)
            if not len(demos):
                from skills.errors import DatasetError
                raise DatasetError(f"no successful demonstration of {variation} among the datasets")
            clip = steps.demos[int(demos[0])]
            with torch.inference_mode():
                embeddings[variation] = detector.embed_demo(
                    torch.from_numpy(clip).permute(0, 3, 1, 2)[None].float() / 255)[0]
        out[i] = detected_boxes(detector, image, embeddings[variation])
        if progress:
            progress(1)
    return out
