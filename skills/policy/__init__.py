"""Skill policies behind one interface, chosen by name.

A policy is made once per run, ``make_policy(name, context)`` (the run's
context, as for perceptions: ``model``, ``demonstration``, ``seed``,
``camera_size``, ``env``, ``arm_action``), and drives one pick-and-place skill at a time:

- ``policy.reset(env, command)`` starts a skill (a learned policy renders or
  embeds its demonstration here, once per skill);
- ``policy.act(observation) -> (action, phase)`` gives the next action (7,)
  (the arm's normalised OSC_POSE deltas and the gripper command) and the index
  of the phase it belongs to; ``observation`` holds proprioception
  (``robot0_joint_pos``, ``robot0_gripper_qpos``, ``robot0_eef_pos``) and one
  ``<camera>_image`` per name in ``policy.cameras``;
- ``policy.done`` says the skill has finished.

`skills.episodes.execute_command(env, command, policy)` runs one skill with it.
Adding one: a module with a class of that shape, and one line in POLICIES.
"""
from __future__ import annotations

from typing import Callable

ARM_ACTIONS = ("mode", "mean")  # how a learned policy reads its arm action: skills.policy.mixture's functions


def _scripted(context):
    from skills.policy.scripted import ScriptedPolicy

    return ScriptedPolicy()


def _learned(context):
    from skills.policy.learned import RELEASE_LIFT, LearnedPolicy

    return LearnedPolicy(context.get("model"), context.get("demonstration"), env=context.get("env"),
                         release_lift=context.get("release_lift", RELEASE_LIFT),
                         place_box=context.get("place_box"), arm_action=context.get("arm_action") or ARM_ACTIONS[0])


POLICIES: dict[str, Callable] = {
    "scripted": _scripted,
    "occp": _learned,  # any MOSAIC / OCCP checkpoint; the default is checkpoints/occp-blocks
}


def make_policy(name: str, context: dict | None = None):
    """The policy `name` made with the run's `context`; KeyError for an unknown name."""
    if name not in POLICIES:
        raise KeyError(f"unknown policy '{name}' (choose from {', '.join(POLICIES)})")
    return POLICIES[name](context or {})
