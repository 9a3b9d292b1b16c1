"""The thesis' single-step skill metrics, tracked along an episode.

Definitions (chapter 3, as in the author's code, with one addition): an
object is *reached* when the end effector comes within 3 cm of it in the
horizontal plane while no more than 1 cm above its top (the height condition
keeps passing over it, or picking the cube on top of it, from counting);
*picked* when it was reached and then lifted more than 5 cm above its start
height; *success* when, at the end, the
target rests at the commanded place and is not held. A command to put a cube
on a free slot is met on any slot free at the start (its `place` names the
one the expert takes; the demonstration of the variation cannot tell which). The "wrong" metrics
apply the same tests to every other movable object; *place wrong* is a
picked target that ends released somewhere other than the place.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from skills.commands import Command

REACH_RADIUS = 0.03
REACH_ABOVE_TOP = 0.01
LIFT_HEIGHT = 0.05


@dataclass
class SkillOutcome:
    reached: bool = False
    picked: bool = False
    success: bool = False
    reached_wrong: bool = False
    picked_wrong: bool = False
    success_wrong_object: bool = False
    place_wrong: bool = False
    steps: int = 0

    def to_dict(self) -> dict:
        return asdict(self)


class EpisodeMonitor:
    """Call `update()` after every step and `finish()` once at the end."""

    def __init__(self, env, command: Command):
        self.env, self.command = env, command
        self.start_z = {n: env.object_pose(n)[0][2] for n in env.movable}
        self.places = env.free_slots() if command.place_kind == "slot" else [command.place]
        self.at_place_before = {n: self._at_a_place(n) for n in env.movable if n not in (command.pick, command.place)}
        self.reached: set[str] = set()
        self.picked: set[str] = set()
        self.outcome = SkillOutcome()

    def update(self) -> None:
        eef = self.env.eef_pos()
        for name in self.env.movable:
            if name == self.command.place:
                continue
            pos = self.env.object_pose(name)[0]
            top = pos[2] + self.env.object_half_size(name)[2]
            if np.linalg.norm(eef[:2] - pos[:2]) < REACH_RADIUS and eef[2] < top + REACH_ABOVE_TOP \
                    and not self.picked:
                self.reached.add(name)
            if name in self.reached and pos[2] - self.start_z[name] > LIFT_HEIGHT:
                self.picked.add(name)
        self.outcome.steps += 1

    def _at_a_place(self, name: str) -> bool:
        return any(self.env.at_place(name, p) for p in self.places)

    def finish(self) -> SkillOutcome:
        out, pick, place = self.outcome, self.command.pick, self.command.place
        others = [n for n in self.env.movable if n not in (pick, place)]
        held = {n for n in self.env.movable if self.env.is_grasping(n)}
        out.reached = pick in self.reached
        out.picked = pick in self.picked
        out.success = self._at_a_place(pick) and pick not in held
        out.reached_wrong = any(n in self.reached for n in others)
        out.picked_wrong = any(n in self.picked for n in others)
        out.success_wrong_object = any(self._at_a_place(n) and not self.at_place_before[n]
                                       and n not in held for n in others)
        out.place_wrong = out.picked and not out.success and pick not in held
        return out
