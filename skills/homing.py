"""Returning the arm to its start pose between the skills of a multi-step task.

Every training and evaluation episode of a skill starts with the arm at the pose `reset()`
gives; a learned skill has seen no other start. So between two skills of plan-and-execute the
arm goes back there, gripper open, as a robot moves to its home configuration between tasks:
first straight up to the home height (a skill ends low, right above what it placed), then
across, by the scripted expert's control law on the end effector's pose.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from skills.scripted import rotation_error, servo_action

POS_TOLERANCE = 0.01  # metres from the home position
ROT_TOLERANCE = 0.05  # radians from the home orientation
MAX_HOME_STEPS = 200  # control steps (10 s at 20 Hz)


def home_pose(env) -> tuple[np.ndarray, np.ndarray]:
    """(end-effector position, rotation matrix) now: call it right after `reset()`."""
    return env.eef_pos(), env.eef_rot()


def at_home(env, home: tuple[np.ndarray, np.ndarray]) -> bool:
    """The end effector is within the tolerances of `home`."""
    pos, rot = home
    turned = np.linalg.norm(rotation_error(rot, env.eef_rot()))
    return bool(np.linalg.norm(env.eef_pos() - pos) < POS_TOLERANCE and turned < ROT_TOLERANCE)


def return_home(env, home: tuple[np.ndarray, np.ndarray], max_steps: int = MAX_HOME_STEPS,
                on_step: Callable[[], None] | None = None) -> bool:
    """Drive the end effector to `home` (a `home_pose`), rising first where it is below the home
    height, calling `on_step` after each control step; whether it got there within `max_steps`."""
    pos, rot = home
    for _ in range(max_steps):
        if at_home(env, home):
            return True
        eef = env.eef_pos()
        rising = eef[2] < pos[2] - POS_TOLERANCE
        env.step(servo_action(env, np.array([eef[0], eef[1], pos[2]]) if rising else pos, rot, -1.0))
        if on_step is not None:
            on_step()
    return at_home(env, home)
