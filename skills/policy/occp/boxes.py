"""The boxes a policy variant is fed: the ground truth (-gt-bb) or the detector's top `target` and
`target-place` boxes, normalised to the image size; NaN where there is none (the trainer and the
policy feed zeros). The detector's place box follows one of `config.PLACE_BOX_RULES`, the same in
training and at test: "each-step", the box of every frame; "held" (`HeldPlaceBox`), the most
confident one of the frames seen while the reaching module acts, kept from the grasp on (the place
does not move during a skill, and the arm carrying the object passes in front of it). At test
only, "truth" feeds the simulator's box of the place instead (a diagnosis: the detector's target
box with a perfect place box)."""
from __future__ import annotations

import hashlib
import sys
from pathlib import Path

import numpy as np
import torch

from perception.pixels import channels_first

BOX_CLASSES = ("target", "target-place")


class HeldPlaceBox:
    """One skill's held place box: call it with each frame's detected place box, its score and
    whether the placing module acts; it returns the box to feed (NaN until a place box has been
    detected while reaching, and then for good if none was)."""

    def __init__(self):
        self.box, self.score = np.full(4, np.nan, np.float32), 0.0

    def __call__(self, box: np.ndarray, score: float, placing: bool) -> np.ndarray:
        if not placing and score > self.score:
            self.box, self.score = np.array(box, np.float32), float(score)
        return self.box.copy()


def scored_boxes(detector, image: np.ndarray, embedding: torch.Tensor) -> tuple[np.ndarray, np.ndarray]:
    """(2, 4) [target, place] boxes of one (S, S, 3) uint8 frame, from the detector conditioned on
    `embedding` (its demonstration's, made once per skill), and their (2,) scores (0 where none)."""
    from perception.cod.evaluate import top_detections

    tensor = channels_first(image)[None]
    with torch.inference_mode():
        top = top_detections(detector.detect(tensor, embedding)[0], detector.config.classes)
    none = (np.full(4, np.nan), 0.0)
    boxes = np.stack([top.get(name, none)[0] for name in BOX_CLASSES]).astype(np.float32) / image.shape[0]
    return boxes, np.array([top.get(name, none)[1] for name in BOX_CLASSES], np.float32)


def detector_boxes(steps, detector, progress=None, place_box: str = "each-step",
                   cache: Path | None = None) -> np.ndarray:
    """(N, 2, 4) detected boxes of every sample of `steps`, the detector conditioned on one
    demonstration of the sample's variation (the first; embedded once per variation), the place
    box by the rule `place_box`. With `cache` (a folder), each frame's boxes and scores are kept in
    `cache/boxes-<key>.npz` (see `_boxes_key`): the same detector on the same samples detects once."""
    file = cache / f"boxes-{_boxes_key(steps, detector)}.npz" if cache is not None else None
    cached = _cached_boxes(file, len(steps))
    if cached is not None:
        out, scores = cached
        if progress:
            progress(len(steps))
    else:
        out, scores = _detect_all(steps, detector, progress)
        if file is not None:
            from planner.files import write_npz_atomic

            cache.mkdir(parents=True, exist_ok=True)
            write_npz_atomic(file, {"boxes": out, "scores": scores})
    if place_box == "held":
        out = out.copy()
        out[:, 1] = held_place_boxes(out[:, 1], scores[:, 1], steps)
    return out


def _cached_boxes(file: Path | None, n: int) -> tuple[np.ndarray, np.ndarray] | None:
    """(boxes, scores) of `n` samples from `file`, or None where there is none that reads right."""
    if file is None or not file.exists():
        return None
    try:
        with np.load(file, allow_pickle=False) as f:
            boxes, scores = f["boxes"], f["scores"]
    except (OSError, ValueError, KeyError):  # a torn or foreign file: detected again
        return None
    return (boxes, scores) if boxes.shape == (n, 2, 4) and scores.shape == (n, 2) else None


def _detect_all(steps, detector, progress=None) -> tuple[np.ndarray, np.ndarray]:
    """(N, 2, 4) boxes and (N, 2) scores of every sample of `steps` (see `detector_boxes`)."""
    embeddings = {}
    out = np.full((len(steps), 2, 4), np.nan, np.float32)
    scores = np.zeros((len(steps), 2), np.float32)
    for i, (image, variation) in enumerate(zip(steps.images, steps.variation)):
        if variation not in embeddings:
            demos = np.flatnonzero(steps.demo_variation == variation)
            if not len(demos):
                from skills.errors import DatasetError
                raise DatasetError(f"no successful demonstration of {variation} among the datasets")
            clip = steps.demos[int(demos[0])]
            with torch.inference_mode():
                embeddings[variation] = detector.embed_demo(channels_first(clip)[None])[0]
        out[i], scores[i] = scored_boxes(detector, image, embeddings[variation])
        if progress:
            progress(1)
    return out, scores


def _boxes_key(steps, detector) -> str:
    """Hash over what the boxes depend on: the detector's weights and configuration, the samples'
    frames and variations, the demonstrations and theirs, the torch and torchvision versions and
    the source of the detection code (this module, the detector's model and its read-out)."""
    import torchvision

    import perception.cod.evaluate
    import perception.cod.model

    digest = hashlib.sha256(f"{detector.config} {torch.__version__} {torchvision.__version__}".encode())
    for module in (sys.modules[__name__], perception.cod.model, perception.cod.evaluate):
        digest.update(Path(module.__file__).read_bytes())
    for name, tensor in sorted(detector.state_dict().items()):
        digest.update(name.encode())
        digest.update(tensor.detach().cpu().contiguous().numpy().tobytes())
    for array in (steps.images, steps.demos):
        digest.update(str(array.shape).encode())
        digest.update(memoryview(np.ascontiguousarray(array)).cast("B"))
    for names in (steps.variation, steps.demo_variation):
        digest.update("\n".join(map(str, names)).encode() + b"\0")
    return digest.hexdigest()[:16]


def held_place_boxes(boxes: np.ndarray, scores: np.ndarray, steps) -> np.ndarray:
    """(N, 4) the held place box of each sample of `steps`, from every sample's detected place box
    (N, 4) and score (N,), episode by episode in the order of their steps."""
    out = np.array(boxes, np.float32)
    for episode in np.unique(steps.episode):
        rows = np.flatnonzero(steps.episode == episode)
        hold = HeldPlaceBox()
        for i in rows[np.argsort(steps.step[rows], kind="stable")]:
            out[i] = hold(boxes[i], scores[i], steps.placing[i])
    return out


def off_place(steps, boxes: np.ndarray, min_iou: float = 0.5) -> np.ndarray:
    """(N,) bool: the placing samples of `steps` whose fed place box (`boxes[:, 1]`) is not on the
    place the expert took (IoU with its ground-truth box at most `min_iou`, no fed box, or the
    place out of view, its ground-truth box NaN). On a free
    slot the expert takes one at random, which the demonstration cannot tell, so the detector
    often boxes another free slot: such a sample's label goes elsewhere than its box says."""
    from skills.sim.camera import box_iou

    off = np.zeros(len(steps.placing), bool)
    for i in np.flatnonzero(steps.placing):
        fed, truth = boxes[i, 1], steps.boxes[i, 1]
        off[i] = bool(np.isnan(fed).any() or np.isnan(truth).any() or box_iou(fed, truth) <= min_iou)
    return off
