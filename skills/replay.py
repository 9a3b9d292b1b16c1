"""Replay a dataset episode from its simulator states and write a video with ground-truth boxes."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from skills import dataset

LABEL_COLOURS = {"target": (255, 40, 40), "no-target": (255, 200, 0),
                 "target-place": (40, 220, 40), "no-target-place": (80, 140, 255)}


def draw_box(image: np.ndarray, box, colour, label: str | None = None, thickness: int = 1) -> None:
    """Outline an [x1, y1, x2, y2] pixel box in place, `label` written beside it (NaN boxes skipped)."""
    import cv2

    if np.isnan(np.asarray(box, dtype=float)).any():
        return
    h, w = image.shape[:2]
    x1, y1 = int(np.clip(np.floor(box[0]), 0, w - 1)), int(np.clip(np.floor(box[1]), 0, h - 1))
    x2, y2 = int(np.clip(np.ceil(box[2]) - 1, 0, w - 1)), int(np.clip(np.ceil(box[3]) - 1, 0, h - 1))
    cv2.rectangle(image, (x1, y1), (x2, y2), tuple(int(c) for c in colour), thickness)
    if label:
        scale = max(0.25, h / 640)
        (tw, th), _ = cv2.getTextSize(label, cv2.FONT_HERSHEY_SIMPLEX, scale, 1)
        tx = min(x2 + 2, w - tw) if x2 + 2 + tw <= w else max(0, x1 - tw - 2)  # right of the box, else left
        cv2.putText(image, label, (tx, min(h - 1, max(th, y1 + th))), cv2.FONT_HERSHEY_SIMPLEX, scale,
                    tuple(int(c) for c in colour), 1, cv2.LINE_AA)


def draw_boxes(image: np.ndarray, boxes, labels, captions=None) -> np.ndarray:
    """A copy of `image` with each box outlined in its label's colour (1 px per 128 px of height)
    and its caption (default: its label) written beside it."""
    image = np.ascontiguousarray(image).copy()
    for box, label, caption in zip(boxes, labels, labels if captions is None else captions):
        draw_box(image, box, LABEL_COLOURS[label], caption, max(1, image.shape[0] // 128))
    return image


def resize(image: np.ndarray, size: int) -> np.ndarray:
    """`image` scaled to size x size pixels (area averaging when shrinking)."""
    import cv2

    if image.shape[:2] == (size, size):
        return image
    method = cv2.INTER_AREA if size < image.shape[0] else cv2.INTER_LINEAR
    return cv2.resize(image, (size, size), interpolation=method)


def replay_frames(path: Path, index: int, camera: str = "front", size: int | None = None,
                  boxes: bool = True, stride: int = 1) -> list[np.ndarray]:
    """Frames of episode `index` re-rendered from every `stride`-th state, boxes drawn in their label colours."""
    from skills.collect import make_env_from_args

    episode = dataset.read_episode(path, index)
    args = dict(episode["env_args"])
    if size:
        args["camera_size"] = size
    env = make_env_from_args(args)
    env.reset()
    labels = episode["attrs"]["labels"]
    frames = []
    for state in episode["states"][::stride]:
        env.restore_state(state)
        frame = env.camera_image(camera, depth=False)["rgb"]
        frames.append(draw_boxes(frame, env.ground_truth_boxes(camera), labels) if boxes else frame)
    env.close()
    return frames


def write_video(frames: list[np.ndarray], out: Path, fps: int = 20) -> Path:
    """MP4 (or GIF, by the suffix) of the frames."""
    import imageio.v2 as imageio

    out.parent.mkdir(parents=True, exist_ok=True)
    if out.suffix.lower() == ".gif":
        imageio.mimsave(out, frames, duration=1000 / fps, loop=0)
    else:
        imageio.mimsave(out, frames, fps=fps, macro_block_size=1)
    return out
