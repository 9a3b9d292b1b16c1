"""Behaviour-cloning samples for the MOSAIC / OCCP policies from the simulation's episode datasets.

The policy acts every `repeat` control steps (see `PolicyConfig.action_repeat`), so an agent
(UR5e) episode of T steps gives ceil(T / repeat) samples, one per policy step t = 0, repeat, ...:
the front image rendered from the stored state at t, the ground-truth [target, place] boxes
normalised to the image size (the -gt-bb input; a detector's boxes are added by the trainer),
proprioception (joint positions, gripper joint positions, end-effector position), which module
acts (`enable.placing_labels`: placing from the step after the expert's first gripper close),
and the action label: the mean of the expert's arm actions over the `repeat` steps (repeating
it moves the arm as the expert did) and the expert's gripper command at the last of them.
Failed expert episodes are left out. Demonstrator (Panda) episodes give one clip each, as for the detector. Frames are rendered
once and cached (`skills.render_cache`).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from skills.policy.occp.enable import placing_labels, reaching_also
from skills.render_cache import ByRobot, cached_all

AGENT_ROBOT, DEMO_ROBOT = "ur5e", "panda"
RENDER_VERSION = {"occp-steps": 2}
# an agent dataset's samples do not depend on the demonstration frames, nor a demonstrator's clips on the action repeat
RENDER_DEPENDS = ByRobot(AGENT_ROBOT, ("image_size", "repeat"), ("image_size", "demo_frames", "demo_size"))
PROPRIO_KEYS = ("robot0_joint_pos", "robot0_gripper_qpos", "robot0_eef_pos")


@dataclass
class PolicySteps:
    """Arrays of one or more datasets (see `load`)."""

    images: np.ndarray          # (N, S, S, 3) uint8 front frames at the policy steps
    boxes: np.ndarray           # (N, 2, 4) float32 [target, place] ground truth / image size; NaN out of view
    proprio: np.ndarray         # (N, 15) float32
    actions: np.ndarray         # (N, 7) float32 labels in [-1, 1]
    placing: np.ndarray         # (N,) bool: the placing module acts
    phase: np.ndarray           # (N,) int8 the expert's phase (skills.scripted.PHASES) at the sample's step
    episode: np.ndarray         # (N,) int64 global agent-episode id
    step: np.ndarray            # (N,) int64 control step of the sample in its episode
    variation: np.ndarray       # (N,) str
    demos: np.ndarray           # (M, T, s, s, 3) uint8 demonstration clips
    demo_variation: np.ndarray  # (M,) str

    def __len__(self) -> int:
        return len(self.images)

    def take(self, idx: np.ndarray, placing: np.ndarray) -> PolicySteps:
        """The samples `idx` (repeats allowed), acted on by the modules `placing`; same demonstrations."""
        per_sample = {k: getattr(self, k)[idx] for k in ("images", "boxes", "proprio", "actions", "phase",
                                                          "episode", "step", "variation")}
        return PolicySteps(placing=np.asarray(placing, bool), demos=self.demos, demo_variation=self.demo_variation,
                           **per_sample)


def grasp_for_both_modules(steps: PolicySteps, boxes: np.ndarray) -> tuple[PolicySteps, np.ndarray]:
    """`steps` and their input `boxes` with each grasp-phase sample added once more for the reaching
    module (`enable.reaching_also`), for the variants with a module switch (mosaic-cod). A copy
    keeps its episode, so it falls on the same side of the validation split; validation losses
    count it twice too."""
    again = np.flatnonzero(reaching_also(steps.placing, steps.phase))
    idx = np.concatenate([np.arange(len(steps)), again])
    placing = np.concatenate([steps.placing, np.zeros(len(again), bool)])
    return steps.take(idx, placing), boxes[idx]


def step_labels(actions: np.ndarray, repeat: int) -> tuple[np.ndarray, np.ndarray]:
    """(policy-step starts, their action labels (K, 7)) of an episode's per-step expert actions."""
    actions = np.asarray(actions, np.float32)
    starts = np.arange(0, len(actions), repeat)
    labels = np.stack([np.r_[actions[t:t + repeat, :-1].mean(0), actions[min(t + repeat, len(actions)) - 1, -1]]
                       for t in starts])
    return starts, labels


def render_steps(path: Path, image_size: int, repeat: int, demo_frames: int, demo_size: int,
                 progress=None) -> dict[str, np.ndarray]:
    """Render the samples of one dataset (agent episodes) or its clips (demonstrator episodes)."""
    from skills import dataset
    from skills.collect import make_env_from_args
    from skills.demonstrations import render_clip

    info = dataset.summary(path)
    args = dict(info["env_args"], camera_size=image_size)
    env = make_env_from_args(args)
    env.reset()
    out: dict[str, list] = {}
    try:
        for index in range(info["episodes"]):
            ep = dataset.read_episode(path, index)
            attrs = ep["attrs"]
            if args["robot"] != AGENT_ROBOT:
                if attrs.get("success", True):
                    out.setdefault("demos", []).append(render_clip(env, ep["states"], demo_frames, demo_size))
                    out.setdefault("demo_variation", []).append(attrs["variation"])
            elif attrs.get("success", True):  # a failed expert episode is not cloned
                _add_agent_episode(out, env, index, ep, image_size, repeat)
            if progress:
                progress(1)
    finally:
        env.close()
    arrays = {k: np.asarray(v) for k, v in out.items()}
    arrays["robot"], arrays["env"] = np.asarray(args["robot"]), np.asarray(args["env"])
    return arrays


def _add_agent_episode(out: dict, env, index: int, ep: dict, image_size: int, repeat: int) -> None:
    attrs = ep["attrs"]
    command = attrs["command"]
    names = list(attrs["object_names"])
    rows = [names.index(command["pick"]), names.index(command["place"])]
    starts, labels = step_labels(ep["actions"], repeat)
    placing = placing_labels(np.asarray(ep["actions"])[:, -1])
    phases = np.asarray(ep["phases"])
    proprio = np.concatenate([np.asarray(ep[f"obs/{k}"], np.float32) for k in PROPRIO_KEYS], axis=1)
    for t, label in zip(starts, labels):
        env.restore_state(ep["states"][t])
        boxes = env.ground_truth_boxes("front")[rows] / image_size
        for key, value in (("images", env.camera_image("front", depth=False)["rgb"]),
                           ("boxes", boxes.astype(np.float32)), ("proprio", proprio[t]), ("actions", label),
                           ("placing", placing[t]), ("phase", phases[t]), ("episode", index), ("step", t),
                           ("variation", attrs["variation"])):
            out.setdefault(key, []).append(value)


def load(paths: list[Path], env: str, cache: Path, image_size: int, repeat: int, demo_frames: int,
         demo_size: int, progress=None, workers: int = 1) -> PolicySteps:
    """The samples of all `paths` (agent and demonstrator datasets of `env`), episodes numbered
    globally; datasets not rendered yet are rendered in `workers` processes (`cached_all`).
    DatasetError for a dataset of another env, or without agent or demonstrator episodes."""
    from perception.cod.data import check_datasets
    from skills.errors import DatasetError

    settings = dict(image_size=image_size, repeat=repeat, demo_frames=demo_frames, demo_size=demo_size)
    check_datasets(paths, env)
    agent, demo = [], []
    for arrays in cached_all(paths, cache, settings, render_steps, RENDER_VERSION, progress, workers,
                             RENDER_DEPENDS):
        (agent if str(arrays["robot"]) == AGENT_ROBOT else demo).append(arrays)
    agent = [a for a in agent if "images" in a]
    demo = [d for d in demo if "demos" in d]
    if not agent or not demo:
        raise DatasetError(f"need {AGENT_ROBOT} (agent) episodes and successful {DEMO_ROBOT} (demonstrator) "
                           f"episodes of {env}; got {len(agent)} and {len(demo)} datasets with any")
    offsets = np.cumsum([0] + [int(a["episode"].max()) + 1 for a in agent[:-1]])
    cat = lambda key, parts: np.concatenate([p[key] for p in parts])
    return PolicySteps(cat("images", agent), cat("boxes", agent), cat("proprio", agent), cat("actions", agent),
                       cat("placing", agent).astype(bool), cat("phase", agent).astype(np.int8),
                       np.concatenate([a["episode"] + o for a, o in zip(agent, offsets)]), cat("step", agent),
                       cat("variation", agent).astype(str), cat("demos", demo), cat("demo_variation", demo).astype(str))
