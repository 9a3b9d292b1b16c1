"""A trained MOSAIC / OCCP checkpoint as a skill policy (registered as `occp`; the baselines load
the same way, the variant read from the checkpoint).

Per skill (`reset`): the demonstration of the command is made by the run's `demonstration`
maker (the scripted Panda on a fresh scene) and embedded once, for the policy and for the
detector. Per policy step (every `action_repeat` control steps, the camera is rendered only
then): the front image, proprioception and the boxes the variant sees (the detector's top
target and place boxes, or the ground truth for -gt-bb) give the mixture; the arm's action is
the mixture's mode, or with `arm_action` "mean" its mean (`skills.policy.ARM_ACTIONS`); the
gripper's is close (+1) or open (-1) by `_gripper` (for every variant two one-time events, the
grasp and the release, drawn from the mixture's mass above 0, the release only once the end
effector has risen `release_lift` above the grasp, and then latched),
repeated until the next policy step; the enable signal picks the module (mosaic-cod). The skill
is done once the gripper has been held open after the grasp for `RELEASE_STEPS` policy steps.
The detector is the one the checkpoint was trained with (its `cod` entry, a path relative to
where training ran) unless one is given. With `frames` set to a list, every policy step appends
the image it saw (scaled to `VIDEO_SIZE`) with the boxes it was fed and the active module drawn;
`reset` empties it. The detector's place box follows the rule the checkpoint was trained with
(its `place_box` entry, "each-step" where it has none; `skills.policy.occp.boxes`) unless one is
given.
"""
from __future__ import annotations

import time
import zlib
from pathlib import Path

import numpy as np
import torch

from perception.pixels import channels_first
from skills.policy import ARM_ACTIONS, mixture
from skills.policy.occp.boxes import HeldPlaceBox, scored_boxes
from skills.policy.occp.config import TEST_PLACE_BOX_RULES
from skills.policy.occp.data import PROPRIO_KEYS
from skills.policy.occp.enable import EnableSignal

DEFAULT_MODEL = Path("checkpoints/occp-blocks")
RELEASE_STEPS = 3
RELEASE_LIFT = 0.05  # metres the end effector rises above its grasp height before a release may be drawn
REACHING_PHASE, PLACING_PHASE = 0, 4  # indices into skills.scripted.PHASES: approach, move
VIDEO_SIZE = 256


class LearnedPolicy:
    name = "occp"

    def __init__(self, model: str | Path | None = None, demonstration=None, detector: str | Path | None = None,
                 release_lift: float = RELEASE_LIFT, place_box: str | None = None, env: str | None = None,
                 arm_action: str = ARM_ACTIONS[0]):
        """`env`: CheckpointError unless the checkpoint was trained on it (None: any). ValueError for
        an unknown place box rule or arm action."""
        from skills.policy.occp.checkpoint import load_policy

        self.net, self.config = load_policy(model or DEFAULT_MODEL, env)
        self.c = self.net.config
        self.detector = None
        if self.c.detector_fed:
            from perception.cod.checkpoint import load_detector
            self.detector, _ = load_detector(detector or self.config.get("cod"), self.config["env"])
        self.demonstration = demonstration
        self.release_lift = release_lift
        self.place_box = place_box or self.config.get("place_box", "each-step")
        if self.place_box not in TEST_PLACE_BOX_RULES:
            raise ValueError(f"unknown place box rule {self.place_box!r} "
                             f"(choose from {', '.join(TEST_PLACE_BOX_RULES)})")
        if arm_action not in ARM_ACTIONS:
            raise ValueError(f"unknown arm action {arm_action!r} (choose from {', '.join(ARM_ACTIONS)})")
        self.arm_action = arm_action
        self._read_arm = getattr(mixture, arm_action)  # mixture.mode or mixture.mean
        self.compute_seconds, self.compute_steps = 0.0, 0  # detector + policy time per policy step
        self.frames: list | None = None

    def reset(self, env, command) -> None:
        if self.demonstration is None:
            raise ValueError("a learned policy needs a demonstration maker to condition on")
        clip = self.demonstration(command.variation, list(getattr(env, "cubes", []) or []) or None,
                                  self.c.demo_frames, self.c.demo_size)
        frames = channels_first(np.asarray(clip))[None]
        with torch.inference_mode():
            self.tokens = self.net.backbone.demo_tokens(frames)
            self.embedding = self.detector.embed_demo(frames)[0] if self.detector is not None else None
        self.env, self.command = env, command
        self.rng = np.random.default_rng(zlib.crc32(np.ascontiguousarray(env.flat_state()).tobytes()))  # per scene
        self.enable = EnableSignal()
        self.steps, self.released, self.action = 0, 0, None
        self.grasp_z, self.lifted = None, 0.0  # the end effector's height at the grasp, its rise since
        self.done = False
        self.last_boxes = np.full((2, 4), np.nan, np.float32)
        self.held_place = HeldPlaceBox()
        if self.frames is not None:
            self.frames = []  # one skill's frames (a rollout retried after a simulator abort starts again)

    @property
    def cameras(self) -> tuple[str, ...]:
        """The front camera on the control steps where a new action is computed, else none."""
        return ("front",) if self.steps % self.c.action_repeat == 0 else ()

    def act(self, observation) -> tuple[np.ndarray, int]:
        if self.steps % self.c.action_repeat == 0:
            self.action = self._new_action(observation)
        self.steps += 1
        return self.action, PLACING_PHASE if self.enable.placing else REACHING_PHASE

    def _new_action(self, observation) -> np.ndarray:
        start = time.perf_counter()
        image = observation["front_image"]
        self.last_boxes = self._boxes(image)
        tensor = channels_first(image)[None]
        proprio = torch.from_numpy(np.concatenate([np.asarray(observation[k], np.float32) for k in PROPRIO_KEYS]))[None]
        boxes = torch.from_numpy(np.nan_to_num(self.last_boxes, nan=0.0))[None]
        with torch.inference_mode():
            params = self.net(tensor, self.tokens, boxes, proprio, torch.tensor([self.enable.placing]))
        action = self._read_arm(params)[0].numpy().astype(np.float64)
        was_placing = self.enable.placing
        action[-1] = self._gripper(float(mixture.mass_above(params)[0, -1]), float(observation["robot0_eef_pos"][2]))
        self.compute_seconds += time.perf_counter() - start
        self.compute_steps += 1
        if self.frames is not None:
            self.frames.append(self._annotated(image, was_placing))
        return action

    def _gripper(self, mass_above: float, eef_z: float) -> float:
        """This policy step's gripper command (+1 close, -1 open) from the mixture's mass on closing
        and the end effector's height; updates the lift since the grasp, the enable signal and
        whether the skill is done."""
        if self.grasp_z is not None:
            self.lifted = max(self.lifted, eef_z - self.grasp_z)
        command = 1.0 if self._closes(mass_above) else -1.0
        was_placing = self.enable.placing
        self.enable.update([command])
        if self.enable.placing and self.grasp_z is None:
            self.grasp_z = eef_z
        self.released = self.released + 1 if was_placing and command < 0 else 0
        self.done = self.released >= RELEASE_STEPS
        return command

    def _closes(self, mass_above: float) -> bool:
        """The gripper command from the mixture's mass on closing, by one rule for every variant (so
        the variants differ in what their control modules see, not in how their actions are read).
        The grasp and the release are one-time events (the enable signal then hands over for good,
        for mosaic-cod to the placing module; the skill then ends), and the mass is under half on
        the event where the expert would
        act when the arm is a centimetre off the expert's path (the reaching module's close mass
        0.12-0.21 at the object; the placing module's mass on "closed" stayed above 0.7 over the
        bin, so it never opened: benchmarks/skills/README.md). So both are drawn from the mass at
        every policy step: the event comes within a few steps there and seldom on the way; once
        the placing module has opened (`released` counts only its steps), the gripper stays open.
        Right after the grasp the blocks placing module's mass on "closed" is only 0.5-0.8, so the
        draw dropped the cube there; the expert always lifts it first, so no release is drawn
        before the end effector has risen `release_lift` above its grasp height (0: no such hold)."""
        if self.released:  # the release is latched: the skill is ending
            return False
        if self.enable.placing and self.lifted < self.release_lift:
            return True  # hold the grasped object until it is lifted
        return bool(self.rng.random() < mass_above)

    def _annotated(self, image: np.ndarray, placing: bool) -> np.ndarray:
        """A copy of the frame at VIDEO_SIZE with the fed boxes (target red, place green) and the module acting."""
        import cv2

        from skills.replay import draw_boxes, resize

        big = draw_boxes(resize(image, VIDEO_SIZE), self.last_boxes * VIDEO_SIZE, ("target", "target-place"))
        module = {"mosaic-cod": "placing" if placing else "reaching"}.get(self.c.base, "control")
        cv2.putText(big, f"{self.c.variant}: {module}", (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.4,
                    (255, 255, 255), 1, cv2.LINE_AA)
        return big

    def _boxes(self, image: np.ndarray) -> np.ndarray:
        if self.c.gt_boxes:  # the ideal system: the simulator's boxes of the command's objects
            return self._true_boxes(image.shape[0])
        if self.detector is None:
            return np.full((2, 4), np.nan, np.float32)
        boxes, scores = scored_boxes(self.detector, image, self.embedding)
        if self.place_box == "held":
            boxes[1] = self.held_place(boxes[1], scores[1], self.enable.placing)
        elif self.place_box == "truth":
            boxes[1] = self._true_boxes(image.shape[0])[1]
        return boxes

    def _true_boxes(self, size: int) -> np.ndarray:
        """(2, 4) the simulator's [target, place] boxes of the command, normalised to the image size."""
        names = self.env.object_names()
        rows = [names.index(self.command.pick), names.index(self.command.place)]
        return (self.env.ground_truth_boxes("front")[rows] / size).astype(np.float32)
