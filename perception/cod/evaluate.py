"""COD evaluation with the thesis' metrics (Tables 2.1-2.4) on fresh scripted-expert rollouts.

Per frame and per class (target, target-place): the top-scoring predicted box of that class is
a true positive if its IoU with a ground-truth box of that class is >= 0.5 (a command to put a
cube on any free slot has every free slot as a true place), a false positive otherwise; no predicted box is a false negative. Precision@0.5 = TP / (TP + FP), Recall@0.5 =
TP / (TP + FN), IoU avg = the mean IoU of the top-scoring box with the ground truth over the
frames where one is predicted. False positives are also counted by phase (reaching: until the
object is lifted; placing: after). The same scores are kept apart for each episode's first frame
(`first_frame`), the arm at home: what a rollout's first policy step is fed, before the agent's
own arm can show which object it goes for. A detector with command heads is also scored on
reading each episode's demonstration (`command_read_right`: episodes whose pick, whose place
its heads name).
"""
from __future__ import annotations

import random
import time
from dataclasses import dataclass, field

import numpy as np
import torch

from perception.cod.config import COD_CLASSES
from perception.pixels import channels_first

SCORED = ("target", "target-place")


@dataclass
class ClassScore:
    tp: int = 0
    fp: int = 0
    fn: int = 0
    ious: list[float] = field(default_factory=list)
    fp_reaching: int = 0
    fp_placing: int = 0

    def add(self, predicted, truths, reaching: bool) -> None:
        """One frame: `predicted` the top-scoring box of the class or None, `truths` its true boxes
        (K, 4), the best-overlapping of which counts."""
        if predicted is None:
            self.fn += 1
            return
        from skills.sim.camera import box_iou

        iou = max(box_iou(predicted, truth) for truth in truths)
        self.ious.append(iou)
        if iou >= 0.5:
            self.tp += 1
        else:
            self.fp += 1
            self.fp_reaching += reaching
            self.fp_placing += not reaching

    def summary(self) -> dict:
        return {"precision@0.5": self.tp / max(self.tp + self.fp, 1), "recall@0.5": self.tp / max(self.tp + self.fn, 1),
                "iou_avg": float(np.mean(self.ious)) if self.ious else 0.0, "frames": self.tp + self.fp + self.fn,
                "false_positives_reaching": self.fp_reaching, "false_positives_placing": self.fp_placing}


def top_boxes(detection: dict, classes) -> dict[str, np.ndarray]:
    """Class name -> the top-scoring box of that class in a torchvision detection dict."""
    return {name: box for name, (box, _) in top_detections(detection, classes).items()}


def top_detections(detection: dict, classes) -> dict[str, tuple[np.ndarray, float]]:
    """Class name -> (box, score) of the top-scoring detection of that class."""
    out = {}
    for box, label, score in zip(detection["boxes"], detection["labels"], detection["scores"]):
        name = classes[int(label) - 1]
        if name not in out:  # detections come sorted by score
            out[name] = (box.numpy(), float(score))
    return out


def score_frames(model, images: np.ndarray, boxes, labels, reaching, embedding, scores: dict,
                 first: dict | None = None) -> tuple[float, list]:
    """Detect on agent frames (N, S, S, 3) uint8 and add each frame to `scores`, the first frame
    to `first` too (where given); (seconds spent detecting, each frame's top box per class)."""
    classes = model.config.classes
    start = time.perf_counter()
    detections = [model.detect(channels_first(img)[None], embedding)[0]
                  for img in images]
    seconds = time.perf_counter() - start
    tops = [top_boxes(det, classes) for det in detections]
    for frame in zip(tops, boxes, labels, reaching):
        _add_frame(scores, *frame)
    if first is not None and len(tops):
        _add_frame(first, tops[0], boxes[0], labels[0], reaching[0])
    return seconds, tops


def _add_frame(scores: dict, top: dict, frame_boxes, frame_labels, reaching) -> None:
    """Score one frame's top boxes (class name -> box) into `scores` (class name -> ClassScore)."""
    for name, score in scores.items():
        rows = np.flatnonzero(frame_labels == COD_CLASSES.index(name))
        if len(rows):
            score.add(top.get(name), frame_boxes[rows], bool(reaching))


def evaluate(model, env_name: str, episodes: int, seed: int, agent_frames: int = 8, progress=None,
             samples: list | None = None, variations: list[str] | None = None) -> dict:
    """Fresh episodes (seeds from `seed`, scenes unseen in training), each scored against a fresh
    demonstration of its command; per class metrics (and `first_frame`: the same on each episode's
    first frame), `command_read_right` (with command heads), ms per frame and per demo embedding. Each
    episode's command is drawn from `variations` (pick-place keys; None: every variation of the
    env, for blocks of each episode's random cube set). The first episode's demonstration clip,
    frames and top boxes are appended to `samples` (a list). ValueError for `variations` of blocks."""
    from perception.cod.data import AGENT_ROBOT, add_episode
    from skills.demonstrations import demonstrate
    from skills.episodes import run_episode_retrying
    from skills.sim import make_env

    if variations is not None and env_name == "blocks":
        raise ValueError("a choice of variations is for pick-place: blocks episodes draw their cube sets")
    c = model.config
    rng = random.Random(seed)
    scores = {name: ClassScore() for name in SCORED if name in c.classes}
    first = {name: ClassScore() for name in scores}
    env, env_key = None, None
    detect_s, embed_s, frames = 0.0, 0.0, 0
    heads = bool(c.picks and c.places)
    read_right = np.zeros(2, dtype=int)  # episodes whose pick / place the command heads read right
    try:
        for i in range(episodes):
            cubes = tuple(_cube_set(rng)) if env_name == "blocks" else ()
            if env_key != (cubes or env_name):  # one env at a time: each holds a renderer (hundreds of MB)
                if env is not None:
                    env.close()
                extra = {"cubes": list(cubes)} if cubes else {}
                env, env_key = make_env(env_name, robot=AGENT_ROBOT, camera_size=c.image_size, **extra), cubes or env_name
            variation = draw_variation(rng, env_name, cubes, variations)
            episode_seed = 10_000_019 * (seed + 1) + i
            episode, _, _ = run_episode_retrying(env, variation, episode_seed, render=False)
            out: dict = {}
            add_episode(out, env, AGENT_ROBOT, i, episode.steps["states"], episode.steps["phases"],
                        {"labels": episode.labels, "variation": variation}, c.image_size, agent_frames, 0, 0)
            clip = demonstrate(variation, cubes or None, seed=episode_seed + 1, frames=c.demo_frames,
                               size=c.demo_size, camera_size=c.image_size)
            start = time.perf_counter()
            with torch.inference_mode():
                embedding = model.embed_demo(channels_first(clip)[None])[0]
            embed_s += time.perf_counter() - start
            if heads:
                read_right += _command_read_right(model, embedding, variation)
            seconds, tops = score_frames(model, np.asarray(out["images"]), out["boxes"], np.asarray(out["labels"]),
                                         out["reaching"], embedding, scores, first)
            detect_s += seconds
            if samples is not None and i == 0:
                samples.append({"variation": variation, "demo": clip, "frames": out["images"], "top": tops})
            frames += len(out["images"])
            if progress:
                progress(1)
    finally:
        if env is not None:
            env.close()
    result = {name: s.summary() for name, s in scores.items()}
    result["first_frame"] = {name: s.summary() for name, s in first.items()}
    if heads:
        result["command_read_right"] = {"pick": int(read_right[0]), "place": int(read_right[1])}
    result.update(ms_per_frame=1000 * detect_s / max(frames, 1), ms_per_demo_embedding=1000 * embed_s / max(episodes, 1),
                  episodes=episodes, frames=frames, env=env_name, seed=seed)
    if variations is not None:
        result["variations"] = variations
    return result


def _command_read_right(model, embedding: torch.Tensor, variation: str) -> np.ndarray:
    """(pick right, place right) as 0 / 1: the command heads' reading of a demonstration embedding."""
    from perception.cod.train import command_parts

    with torch.inference_mode():
        pick, place = model.read_command(embedding[None])
    c = model.config
    return np.array([c.picks[int(pick)], c.places[int(place)]]) == np.array(command_parts(variation))


def draw_variation(rng: random.Random, env_name: str, cubes: tuple[str, ...], chosen: list[str] | None) -> str:
    """An episode's command: one of `chosen` (pick-place keys) or, for None, of every variation
    of the env (blocks: of the episode's cube set)."""
    from skills.commands import variations

    if chosen is not None:
        return rng.choice(chosen)
    return rng.choice(variations(env_name, cubes) if cubes else variations(env_name))


def sample_sheet(sample: dict, size: int = 192) -> np.ndarray:
    """One image: the demonstration's frames on the first row, the agent frames with their top
    target and target-place boxes below in rows as wide as the widest (about half of them a
    row), each resized to `size` pixels."""
    from skills.replay import draw_boxes, resize

    demo = [resize(f, size) for f in sample["demo"]]
    shots = []
    for image, top in zip(sample["frames"], sample["top"]):
        scale = size / image.shape[0]
        names = [n for n in SCORED if n in top]
        shots.append(draw_boxes(resize(image, size), [top[n] * scale for n in names], names))
    per_row = max(len(demo), (len(shots) + 1) // 2)
    blank = np.zeros((size, size, 3), np.uint8)
    rows = [demo] + [shots[i:i + per_row] for i in range(0, len(shots), per_row)]
    return np.vstack([np.hstack(r + [blank] * (per_row - len(r))) for r in rows])


def _cube_set(rng: random.Random) -> list[str]:
    from domains.blocksworld.tabletop import COLOURS, MAX_CUBES, MIN_CUBES

    return rng.sample(list(COLOURS), rng.randint(MIN_CUBES, MAX_CUBES))
