"""The `scripted` policy: the hand-written expert, reading the simulator's ground-truth poses
(it ignores the observation); the upper bound a learned policy is measured against."""
from __future__ import annotations

import numpy as np

from skills.scripted import ScriptedExpert


class ScriptedPolicy:
    name = "scripted"
    cameras: tuple[str, ...] = ()  # renders nothing

    def __init__(self):
        self._expert: ScriptedExpert | None = None

    def reset(self, env, command) -> None:
        self._expert = ScriptedExpert(env, command)

    def act(self, observation) -> tuple[np.ndarray, int]:
        return self._expert.act()

    @property
    def done(self) -> bool:
        return self._expert.done
