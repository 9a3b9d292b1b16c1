"""Replay a dataset episode from its simulator states and write a video with ground-truth boxes."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from skills import dataset

LABEL_COLOURS = {"target": (255, 40, 40), "no-target": (255, 200, 0),
                 "target-place": (40, 220, 40), "no-target-place": (80, 140, 255)}


def draw_box(image: np.ndarray, box, colour, thickness: int = 1) -> None:
    """Draw the outline of an [x1, y1, x2, y2] box in place (NaN boxes are skipped)."""
    if np.isnan(box).any():
        return
    h, w = image.shape[:2]
    x1, y1 = (int(np.clip(np.floor(v), 0, lim - 1)) for v, lim in ((box[0], w), (box[1], h)))
    x2, y2 = (int(np.clip(np.ceil(v) - 1, 0, lim - 1)) for v, lim in ((box[2], w), (box[3], h)))
    t = thickness
    image[y1:y1 + t, x1:x2 + 1] = colour
    image[max(y2 - t + 1, 0):y2 + 1, x1:x2 + 1] = colour
    image[y1:y2 + 1, x1:x1 + t] = colour
    image[y1:y2 + 1, max(x2 - t + 1, 0):x2 + 1] = colour


def draw_boxes(image: np.ndarray, boxes, labels) -> np.ndarray:
    """A copy of `image` with each box outlined in its label's colour (1 px per 128 px of height)."""
    image = image.copy()
    for box, label in zip(boxes, labels):
        draw_box(image, box, LABEL_COLOURS[label], max(1, image.shape[0] // 128))
    return image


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
