"""One pick-and-place episode: a scene that fits the command, a policy (default: the scripted
expert) running the skill, the record.

`run_episode` returns the arrays a dataset stores (observations, actions,
simulator states, phases, ground-truth boxes) and the outcome by the thesis'
metrics. Images are rendered only when `render` is set.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from skills.action_noise import ActionNoise
from skills.checks import EpisodeMonitor, SkillOutcome
from skills.commands import Command
from skills.policy.scripted import ScriptedPolicy
from skills.sim.blocks import TabletopBlocks

MAX_STEPS = 400
SETTLE_STEPS = 10
RETRY_SEED_STRIDE = 1_000_000_007
BOX_LABELS = ("target", "no-target", "target-place", "no-target-place")


@dataclass
class Episode:
    command: Command
    object_names: list[str]
    labels: list[str]  # one of BOX_LABELS per object
    intrinsics: dict[str, list] = field(default_factory=dict)  # camera -> 3x3 K of the rendered images
    steps: dict[str, list] = field(default_factory=dict)  # key -> one entry per step
    outcome: SkillOutcome | None = None

    def arrays(self) -> dict[str, np.ndarray]:
        return {k: np.asarray(v) for k, v in self.steps.items()}


def start_episode(env, variation: str, seed: int) -> Command:
    """Reset `env` to a random scene where the variation's command applies; return that command."""
    env_name, pick, place = variation.split("/")
    rng = np.random.default_rng(seed)
    env.rng = rng  # the env's own scene sampling draws from env.rng
    np.random.seed(seed % 2**32)  # robosuite's initial joint noise draws from the global generator
    if isinstance(env, TabletopBlocks):
        while True:
            towers, slots = env.random_scene()
            tops = [t[-1] for t in towers]
            fits = place in tops if place != "slot" else len(towers) < len(env.fixed_places)
            if pick in tops and fits:
                break
        env.set_scene(towers, slots)
    env.reset()
    if place == "slot":
        free = env.free_slots()
        place = free[int(rng.integers(len(free)))]
    return Command(env_name, pick, place)


def object_labels(env, command: Command) -> list[str]:
    """Semantic box labels: target / no-target for movable objects, target-place / no-target-place for places."""
    labels = []
    for name in env.object_names():
        is_place = name in env.fixed_places or (command.place_kind == "cube" and name == command.place)
        if name == command.pick:
            labels.append("target")
        elif is_place:
            labels.append("target-place" if name == command.place else "no-target-place")
        else:
            labels.append("no-target")
    return labels


def run_episode(env, variation: str, seed: int, render: bool = True, depth: bool = True,
                max_steps: int = MAX_STEPS, policy=None, action_noise: float = 0.0) -> Episode:
    """Run `policy` (default: the scripted expert) on a fresh scene of `variation`; record every step.
    With `action_noise` > 0 the executed arm actions are perturbed (`skills.action_noise`, drawn
    from `seed`) and the recorded actions are the policy's own."""
    command = start_episode(env, variation, seed)
    episode = Episode(command, env.object_names(), object_labels(env, command),
                      intrinsics={c: env.camera_model(c)[0].tolist() for c in env.camera_names} if render else {})
    noise = ActionNoise(action_noise, seed) if action_noise else None
    episode.outcome = execute_command(env, command, policy, episode.steps, render, depth, max_steps, noise)
    return episode


def execute_command(env, command: Command, policy=None, record: dict | None = None, render: bool = False,
                    depth: bool = True, max_steps: int = MAX_STEPS, noise: ActionNoise | None = None) -> SkillOutcome:
    """Run one skill of `policy` (see `skills.policy`; default: the scripted expert) for `command`
    from the env's current state, then let the scene settle; the outcome by the thesis' metrics.

    With `record`, every step's state, proprioception, (rendered) observations, boxes,
    action and phase are appended to it; with `noise`, the env executes `noise.perturb(action)`
    while `record` keeps the policy's action."""
    policy = policy or ScriptedPolicy()
    policy.reset(env, command)
    monitor = EpisodeMonitor(env, command)
    steps = 0
    while not policy.done and steps < max_steps:
        rendered = _record_step(env, record, render, depth) if record is not None else {}
        action, phase = policy.act(observe(env, policy.cameras, rendered))
        if record is not None:
            _append(record, "actions", action)
            _append(record, "phases", phase)
        env.step(noise.perturb(action) if noise is not None else action)
        monitor.update()
        steps += 1
    hold = np.zeros(env.action_dim)
    hold[-1] = -1.0
    for _ in range(SETTLE_STEPS):
        env.step(hold)
    return monitor.finish()


def observe(env, cameras=(), rendered: dict | None = None) -> dict[str, np.ndarray]:
    """What a policy sees now: proprioception and the RGB image of each camera in `cameras`
    (taken from `rendered`, camera -> image, when this step's image was rendered already)."""
    observation = env.proprioception()
    for camera in cameras:
        image = (rendered or {}).get(camera)
        observation[f"{camera}_image"] = image if image is not None else env.camera_image(camera, depth=False)["rgb"]
    return observation


def _record_step(env, record: dict, render: bool, depth: bool) -> dict[str, np.ndarray]:
    """Append this step to `record`; returns the RGB image rendered per camera (empty without `render`)."""
    env.sim.forward()  # positions after mj_step lag qpos by one substep; record the state's own
    _append(record, "states", env.flat_state())
    for key, value in env.proprioception().items():
        _append(record, f"obs/{key}", value)
    images = {}
    if render:
        for camera in env.camera_names:
            frame = env.camera_image(camera, depth=depth)
            images[camera] = frame["rgb"]
            _append(record, f"obs/{camera}_image", frame["rgb"])
            if depth:
                _append(record, f"obs/{camera}_depth", frame["depth"])
            _append(record, f"boxes/{camera}", env.ground_truth_boxes(camera))
            _append(record, f"obs/{camera}_extrinsics", env.camera_model(camera)[1].astype(np.float32))
    return images


def run_episode_retrying(env, variation: str, seed: int, attempts: int = 3, **kwargs) -> tuple[Episode, int, int]:
    """`run_episode`, retried on a fresh scene when MuJoCo aborts the step.

    MuJoCo 3.9's box-box collider can return more contacts than it allows for
    two nearly face-aligned cubes (``mj_narrowphase: collision function returned
    9 contacts``) and raises a FatalError. The episode is then rerun with seed
    ``seed + k * RETRY_SEED_STRIDE``. Returns (episode, seed used, simulator errors).
    """
    import mujoco

    for attempt in range(attempts):
        used = seed + attempt * RETRY_SEED_STRIDE
        try:
            return run_episode(env, variation, used, **kwargs), used, attempt
        except mujoco.FatalError:
            if attempt == attempts - 1:
                raise
    raise AssertionError("unreachable")


def _append(record: dict, key: str, value) -> None:
    record.setdefault(key, []).append(value)
