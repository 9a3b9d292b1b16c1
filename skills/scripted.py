"""A hand-written pick-and-place expert that reads ground-truth poses from the simulator.

Phases, in order: approach (above the object), descend, grasp, lift, move
(above the place), lower, release, retreat. Actions are the arm's OSC_POSE
deltas (normalised to [-1, 1]) plus the gripper command (-1 open, +1 close),
the same for the UR5e and the Panda.
"""
from __future__ import annotations

import numpy as np

from skills.commands import Command
from domains.blocksworld.tabletop import TABLE_TOP_Z

PHASES = ("approach", "descend", "grasp", "lift", "move", "lower", "release", "retreat")
POS_SCALE = 0.05  # metres per unit action (the controllers' output_max)
ROT_SCALE = 0.5  # radians per unit action
MAX_SPEED = 0.6  # largest position action per axis
HOVER = 0.08  # metres above an object's top when approaching
GRASP_DEPTH = 0.02  # metres below an object's top where the finger pads close (above, the
#                     Robotiq's inner finger links would touch the object first)
TRAVEL_CLEARANCE = 0.07  # metres above the tallest obstacle while carrying
GRIP_SETTLE = 3  # steps the grasp (or its release) must hold before moving on
PHASE_TIMEOUT = 60


class ScriptedExpert:
    """`act()` returns (action, phase index) for the env's current state; `done` when retreated."""

    def __init__(self, env, command: Command):
        self.env, self.command = env, command
        self.phase = 0
        self.phase_steps = 0
        self.done = False
        self.home_rot = env.eef_rot()
        self.target_rot = self._aligned_rot(self._yaw(env.object_pose(command.pick)[1]))
        self.grasp_offset = np.zeros(3)  # object centre minus eef, measured when lifted
        self.grip_steps = 0  # consecutive steps the gripper has been in its phase's wanted state

    # --- geometry ----------------------------------------------------------------------
    @staticmethod
    def _yaw(rot: np.ndarray) -> float:
        return float(np.arctan2(rot[1, 0], rot[0, 0]))

    def _aligned_rot(self, object_yaw: float) -> np.ndarray:
        """The home orientation turned about z so the fingers meet the object's faces (mod 90°)."""
        turn = (object_yaw - self._yaw(self.home_rot) + np.pi / 4) % (np.pi / 2) - np.pi / 4
        c, s = np.cos(turn), np.sin(turn)
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ self.home_rot

    def _top(self, name: str) -> float:
        pos, _ = self.env.object_pose(name)
        return pos[2] + self.env.object_half_size(name)[2]

    def _travel_z(self, carrying: bool = True) -> float:
        """End-effector height that clears every other object (and, carrying, the carried one too)."""
        tops = [self._top(n) for n in self.env.movable if n != self.command.pick]
        tops += [p.center[2] + p.half_size[2] for p in self.env.fixed_places.values()]
        carried = 2 * self.env.object_half_size(self.command.pick)[2] if carrying else 0.0
        return max(tops) + carried + TRAVEL_CLEARANCE

    def _place_center(self) -> np.ndarray:
        """Where the carried object's centre should be when it is released."""
        half = self.env.object_half_size(self.command.pick)[2]
        kind, place = self.command.place_kind, self.command.place
        if kind == "cube":
            pos, _ = self.env.object_pose(place)
            return np.array([pos[0], pos[1], self._top(place) + half + 0.004])
        center = np.array(self.env.fixed_places[place].center)
        if kind == "slot":
            return np.array([center[0], center[1], TABLE_TOP_Z + half + 0.004])
        return np.array([center[0], center[1], TABLE_TOP_Z + half + 0.02])

    # --- control -----------------------------------------------------------------------
    def _phase_target(self) -> tuple[np.ndarray, float, float]:
        """(eef position target, gripper command, tolerance in metres) of the current phase."""
        name = PHASES[self.phase]
        obj, _ = self.env.object_pose(self.command.pick)
        if name == "approach":
            hover = max(self._top(self.command.pick) + HOVER, self._travel_z(carrying=False))
            return np.array([obj[0], obj[1], hover]), -1.0, 0.01
        grasp_at = np.array([obj[0], obj[1], self._top(self.command.pick) - GRASP_DEPTH])
        if name == "descend":
            return grasp_at, -1.0, 0.006
        if name == "grasp":
            return grasp_at, 1.0, np.inf
        if name in ("lift", "move", "lower"):
            place = self._place_center() - self.grasp_offset
            if name == "lift":
                return np.array([self.env.eef_pos()[0], self.env.eef_pos()[1], self._travel_z()]), 1.0, 0.015
            if name == "move":
                return np.array([place[0], place[1], self._travel_z()]), 1.0, 0.008
            return place, 1.0, 0.005
        eef = self.env.eef_pos()
        if name == "release":
            return eef, -1.0, np.inf
        return np.array([eef[0], eef[1], self._travel_z()]), -1.0, 0.02

    def _advance(self, at_target: bool) -> None:
        name = PHASES[self.phase]
        done = at_target
        if name in ("grasp", "release"):
            wanted = self.env.is_grasping(self.command.pick) == (name == "grasp")
            self.grip_steps = self.grip_steps + 1 if wanted else 0
            done = self.grip_steps > GRIP_SETTLE
        if done or self.phase_steps >= PHASE_TIMEOUT:
            if name == "lift":
                obj, _ = self.env.object_pose(self.command.pick)
                self.grasp_offset = obj - self.env.eef_pos()
            if name == "lift" and self.command.place_kind == "cube":
                self.target_rot = self._aligned_rot(self._yaw(self.env.object_pose(self.command.place)[1])
                                                    + self._yaw(self.env.eef_rot())
                                                    - self._yaw(self.env.object_pose(self.command.pick)[1]))
            self.phase += 1
            self.phase_steps = self.grip_steps = 0
            self.done = self.phase == len(PHASES)

    def act(self) -> tuple[np.ndarray, int]:
        """The next action (7,) and the phase it belongs to."""
        phase = min(self.phase, len(PHASES) - 1)
        target, grip, tolerance = self._phase_target()
        self.phase_steps += 1
        self._advance(bool(np.linalg.norm(target - self.env.eef_pos()) < tolerance))
        return servo_action(self.env, target, self.target_rot, grip), phase


def servo_action(env, target: np.ndarray, target_rot: np.ndarray, grip: float) -> np.ndarray:
    """The expert's control law: the action (7,) that moves the end effector towards `target`
    (proportional, at most MAX_SPEED per axis) and turns it towards `target_rot`, with the gripper
    command `grip`."""
    action = np.zeros(7)
    action[:3] = np.clip((target - env.eef_pos()) / POS_SCALE * 1.5, -MAX_SPEED, MAX_SPEED)
    action[3:6] = np.clip(rotation_error(target_rot, env.eef_rot()) / ROT_SCALE, -1, 1)
    action[6] = grip
    return action


def rotation_error(target: np.ndarray, current: np.ndarray) -> np.ndarray:
    """Axis-angle vector (world frame) that turns `current` into `target`."""
    delta = target @ current.T
    angle = np.arccos(np.clip((np.trace(delta) - 1) / 2, -1.0, 1.0))
    if angle < 1e-6:
        return np.zeros(3)
    axis = np.array([delta[2, 1] - delta[1, 2], delta[0, 2] - delta[2, 0], delta[1, 0] - delta[0, 1]])
    return axis / (2 * np.sin(angle)) * angle
