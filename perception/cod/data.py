"""COD training data from the simulation's episode datasets: agent frames with their labelled boxes,
demonstration clips, paired by command variation.

Datasets are collected without images (`tamp collect --no-render`); the frames the detector uses
are rendered here from the stored simulator states (a few per episode: cheaper than rendering
every step) and cached per source dataset in `cache/<name>-<settings hash>.npz`
(skills/render_cache.py: written atomically, plain arrays, no pickles, keyed on the settings of
that dataset's robot), so a killed run re-renders at most the datasets it was on.

Per agent episode: `agent_frames` frames spread evenly over the episode, each with the boxes of
every object and place in view and their class (target / no-target / target-place /
no-target-place; CTOD keeps the movable objects only) and the phase (reaching until the object is
lifted, then placing). Per successful demonstrator episode: `demo_frames` frames spread evenly
from the first step to the last, resized to `demo_size`.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from perception.cod.config import COD_CLASSES
from skills.render_cache import ByRobot, cached_all

AGENT_ROBOT, DEMO_ROBOT = "ur5e", "panda"  # skills.demonstrations.DEMONSTRATOR
REACHING_PHASES = ("approach", "descend", "grasp")  # the skill's reaching part; the rest is placing
MAX_BOXES = 16
LABELS_VERSION = 3  # 2: every free slot is a slot command's target place; 3: free at the episode's start
RENDER_DEPENDS = ByRobot(AGENT_ROBOT, ("image_size", "agent_frames"), ("image_size", "demo_frames", "demo_size"))
MIN_BOX_SIDE = 2.0  # pixels: smaller projected boxes (far out of view, clipped) are dropped


@dataclass
class FrameSet:
    """Arrays of one or more datasets (see `load`)."""

    images: np.ndarray        # (N, S, S, 3) uint8 agent frames
    boxes: np.ndarray         # (N, MAX_BOXES, 4) float32 pixels, NaN rows unused
    labels: np.ndarray        # (N, MAX_BOXES) int8 index into COD_CLASSES, -1 unused
    episode: np.ndarray       # (N,) int64 global agent-episode id
    reaching: np.ndarray      # (N,) bool: the frame is in the reaching phase
    variation: np.ndarray     # (N,) str variation key of the frame's command
    demos: np.ndarray         # (M, T, s, s, 3) uint8 demonstration clips
    demo_variation: np.ndarray  # (M,) str

    def __len__(self) -> int:
        return len(self.images)


def render_dataset(path: Path, image_size: int, agent_frames: int, demo_frames: int, demo_size: int,
                   progress=None) -> dict[str, np.ndarray]:
    """Render the frames of one dataset (agent or demonstrator episodes, by its robot)."""
    from skills import dataset
    from skills.collect import make_env_from_args

    info = dataset.summary(path)
    args = dict(info["env_args"], camera_size=image_size)
    env = make_env_from_args(args)
    env.reset()
    out: dict[str, list] = {}
    for index in range(info["episodes"]):
        episode = dataset.read_episode(path, index)
        add_episode(out, env, args["robot"], index, episode["states"], episode["phases"], episode["attrs"],
                    image_size, agent_frames, demo_frames, demo_size)
        if progress:
            progress(1)
    env.close()
    arrays = {k: np.asarray(v) for k, v in out.items()}
    arrays["robot"], arrays["env"] = np.asarray(args["robot"]), np.asarray(args["env"])
    return arrays


def add_episode(out: dict, env, robot: str, index: int, states, phases, attrs: dict, image_size: int,
                agent_frames: int, demo_frames: int, demo_size: int) -> None:
    """Render one episode's frames from its states into the lists of `out` (keys as in FrameSet):
    an agent episode adds frames with boxes, a demonstrator episode one clip."""
    from skills.demonstrations import frame_indices, render_clip
    from skills.scripted import PHASES

    if robot != AGENT_ROBOT:
        if not attrs.get("success", True):
            return  # a failed demonstration shows no command
        out.setdefault("demos", []).append(render_clip(env, states, demo_frames, demo_size))
        out.setdefault("demo_variation", []).append(attrs["variation"])
        return
    reaching = [PHASES.index(p) for p in REACHING_PHASES]
    names = episode_labels(env, states[0], attrs)
    for t in frame_indices(len(states), agent_frames):
        env.restore_state(states[t])
        boxes, labels = _labelled_boxes(env.ground_truth_boxes("front"), names, image_size)
        for key, value in (("images", env.camera_image("front", depth=False)["rgb"]), ("boxes", boxes),
                           ("labels", labels), ("reaching", int(phases[t]) in reaching), ("episode", index),
                           ("variation", attrs["variation"])):
            out.setdefault(key, []).append(value)


def episode_labels(env, first_state, attrs: dict) -> list[str]:
    """The box labels of an episode: its own, except that a command to put a cube on any free
    slot has every slot free at the episode's start as its target place (the demonstration
    cannot tell which one the expert happened to take, and any one does). Restores `first_state`."""
    _, _, place = attrs["variation"].split("/")
    if place != "slot":
        return list(attrs["labels"])
    env.restore_state(first_state)
    free = set(env.free_slots())
    return ["target-place" if name in free else label if not name.startswith("slot") else "no-target-place"
            for name, label in zip(env.object_names(), attrs["labels"])]


def _labelled_boxes(boxes: np.ndarray, labels: list[str], size: int) -> tuple[np.ndarray, np.ndarray]:
    """Boxes clipped to the image, those still at least MIN_BOX_SIDE wide and high, padded to MAX_BOXES."""
    out_boxes = np.full((MAX_BOXES, 4), np.nan, np.float32)
    out_labels = np.full(MAX_BOXES, -1, np.int8)
    k = 0
    for box, label in zip(boxes, labels):
        if np.isnan(box).any():
            continue
        box = np.clip(box, 0, size)
        if min(box[2] - box[0], box[3] - box[1]) < MIN_BOX_SIDE or k == MAX_BOXES:
            continue
        out_boxes[k], out_labels[k] = box, COD_CLASSES.index(label)
        k += 1
    return out_boxes, out_labels


def check_datasets(paths: list[Path], env: str) -> int:
    """Episodes in `paths` to render; DatasetError for a missing or foreign file or one of another env."""
    from skills.dataset import summary
    from skills.errors import DatasetError

    episodes = 0
    for path in paths:
        info = summary(path)
        if info["env_args"]["env"] != env:
            raise DatasetError(f"{path}: a {info['env_args']['env']} dataset, not {env}")
        episodes += info["episodes"]
    return episodes


def load(paths: list[Path], env: str, cache: Path, image_size: int, agent_frames: int, demo_frames: int,
         demo_size: int, progress=None, workers: int = 1) -> FrameSet:
    """The frames of all `paths` (agent and demonstrator datasets of `env`), episodes numbered globally;
    datasets not rendered yet are rendered in `workers` processes (`cached_all`).

    Raises DatasetError for a dataset of another env, and when no agent or no demonstrator
    episodes are among them."""
    from skills.errors import DatasetError

    settings = dict(image_size=image_size, agent_frames=agent_frames, demo_frames=demo_frames, demo_size=demo_size)
    check_datasets(paths, env)
    agent, demo = [], []
    for arrays in cached_all(paths, cache, settings, render_dataset, {"labels": LABELS_VERSION}, progress, workers,
                             RENDER_DEPENDS):
        (agent if str(arrays["robot"]) == AGENT_ROBOT else demo).append(arrays)
    agent = [a for a in agent if "images" in a]
    demo = [d for d in demo if "demos" in d]  # a dataset of failed demonstrations only adds none
    if not agent or not demo:
        raise DatasetError(f"need {AGENT_ROBOT} (agent) episodes and successful {DEMO_ROBOT} (demonstrator) "
                           f"episodes of {env}; got {len(agent)} and {len(demo)} datasets with any")
    offsets = np.cumsum([0] + [int(a["episode"].max()) + 1 for a in agent[:-1]])
    cat = lambda key, parts: np.concatenate([p[key] for p in parts])
    return FrameSet(cat("images", agent), cat("boxes", agent), cat("labels", agent),
                    np.concatenate([a["episode"] + o for a, o in zip(agent, offsets)]),
                    cat("reaching", agent), cat("variation", agent).astype(str),
                    cat("demos", demo), cat("demo_variation", demo).astype(str))
