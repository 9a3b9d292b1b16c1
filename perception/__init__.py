"""Perceptions behind one interface, chosen by name.

A perception is made once per run, ``make_perception(name, **options)``, and
called on a blocks env, ``perception(env) -> set of facts``: the BlocksWorld
facts (``(on red green)``, ``(on-table green)``, ``(clear red)``,
``(handempty)``, ``(holding x)``) of the scene now. Heavy modules (a learned
detector's torch) load only when their perception is made.

Adding one: a module with a class of that shape, and one line in PERCEPTION.
"""
from __future__ import annotations

from typing import Callable


def _ground_truth(**options):
    from perception.ground_truth import GroundTruth

    return GroundTruth(**options)


def _cod(**options):
    from perception.detector import CODPerception

    return CODPerception(**options)


PERCEPTION: dict[str, Callable[..., Callable]] = {
    "ground-truth": _ground_truth,
    "cod": _cod,
}


def make_perception(name: str, **options) -> Callable:
    """The perception `name`; KeyError for an unknown name."""
    if name not in PERCEPTION:
        raise KeyError(f"unknown perception '{name}' (choose from {', '.join(PERCEPTION)})")
    return PERCEPTION[name](**options)
