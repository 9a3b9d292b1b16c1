"""Perceptions behind one interface, chosen by name.

A perception is made once per run, ``make_perception(name, context)``, and
called on a blocks env, ``perception(env) -> set of facts``: the BlocksWorld
facts (``(on red green)``, ``(on-table green)``, ``(clear red)``,
``(handempty)``, ``(holding x)``) of the scene now. Heavy modules (a learned
detector's torch) load only when their perception is made.

``context`` is what the run offers every plug-in, a dict: ``model`` (a
checkpoint folder the user named, or None for the plug-in's default),
``demonstration(variation, cubes, frames, size)`` (a fresh demonstration clip,
(T, size, size, 3) uint8, of a command), ``seed``, ``camera_size``, ``env``
(the env the run simulates: ``blocks``, ``pick-place`` or None where the run names none) and
``arm_action`` (how a learned skill policy reads its arm action, `skills.policy.ARM_ACTIONS`). A
plug-in takes what it needs and ignores the rest.

Adding one: a module with a class of that shape, and one line in PERCEPTION.
"""
from __future__ import annotations

from typing import Callable


def _ground_truth(context):
    from perception.ground_truth import GroundTruth

    return GroundTruth()


def _cod(context):
    from perception.detector import DEFAULT_MODEL, CODPerception

    return CODPerception(context.get("model") or DEFAULT_MODEL, context.get("demonstration"))


PERCEPTION: dict[str, Callable[..., Callable]] = {
    "ground-truth": _ground_truth,
    "cod": _cod,
}


def make_perception(name: str, context: dict | None = None) -> Callable:
    """The perception `name` made with the run's `context`; KeyError for an unknown name."""
    if name not in PERCEPTION:
        raise KeyError(f"unknown perception '{name}' (choose from {', '.join(PERCEPTION)})")
    return PERCEPTION[name](context or {})
