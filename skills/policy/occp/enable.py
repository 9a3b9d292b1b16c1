"""OCCP's enable signal: which control module acts. The reaching module acts from the start; at
its first predicted gripper close control passes to the placing module, for good (the thesis'
MOSAIC-COD). Training labels follow the same rule on the expert's actions, and the expert's
grasp phase (the arm still at the object, the gripper closing) trains both modules."""
from __future__ import annotations

import numpy as np


class EnableSignal:
    """`update(action)` after each action the policy takes; `placing` says which module acts next."""

    def __init__(self):
        self.placing = False

    def update(self, action) -> bool:
        """Latch to placing once an action closes the gripper (its last entry > 0)."""
        self.placing = self.placing or float(action[-1]) > 0
        return self.placing


def placing_labels(gripper: np.ndarray) -> np.ndarray:
    """Per step, whether the placing module acts: from the step after the expert's first gripper
    close (the close itself is the reaching module's last action)."""
    closed = np.asarray(gripper) > 0
    first = int(np.argmax(closed)) if closed.any() else len(closed)
    return np.arange(len(closed)) > first


def reaching_also(placing: np.ndarray, phases: np.ndarray) -> np.ndarray:
    """Per step, whether a placing step also trains the reaching module: the expert's grasp phase.

    The reaching module's one cue is to close the gripper at the object, and by `placing_labels`
    alone only its last step (the first close) shows it: one positive in about 20 steps, too rare
    for the mixture to put more than half its mass on closing. The grasp phase that follows shows
    the same state with the same label; its steps are given to both modules."""
    from skills.scripted import PHASES

    return np.asarray(placing, bool) & (np.asarray(phases) == PHASES.index("grasp"))
