"""Tabletop BlocksWorld: 3-6 coloured 5 cm cubes standing in towers on six named table slots.

A scene is a BlocksWorld state (towers, bottom to top) plus the slot of each
tower, so every PDDL problem of the domain with at most six towers is a
physical scene. Commands: "pick cube X, place it on cube Y" or "... on free slot S".
"""
from __future__ import annotations

import numpy as np

from skills.sim import load_robosuite

load_robosuite()
from robosuite.models.objects import BoxObject  # noqa: E402

from domains.blocksworld.state import Towers
from domains.blocksworld.tabletop import (COLOURS, CUBE_HALF, SLOT_CENTERS, SLOT_NAMES, TABLE_TOP_Z, check_cubes,
                                          on_table, rests_on)
from skills.sim.objects import FixedPlace, add_static_box
from skills.sim.tabletop import TabletopEnv

SLOT_HALF = (0.035, 0.035, 0.0005)
YAW_NOISE = np.radians(10.0)
XY_NOISE = 0.008
SETTLE_STEPS = 15  # control steps, gripper open, before a drawn scene is looked at


class TabletopBlocks(TabletopEnv):
    """Cubes named by colour (`cubes`), in towers on slots. Set the next scene with `set_scene`."""

    front_camera = dict(pos=(0.42, 0.0, 1.24), target=(-0.04, 0.0, 0.86), fovy=55.0)  # slots and a 6-tower fit

    def __init__(self, cubes=("red", "green", "blue", "yellow"), **kwargs):
        self.check_cubes(cubes)
        self.cubes = list(cubes)
        self._next_scene: tuple[Towers, list[str]] | None = None
        self.scene: tuple[Towers, list[str]] | None = None
        super().__init__(**kwargs)

    check_cubes = staticmethod(check_cubes)

    def _make_objects(self) -> dict:
        return {c: BoxObject(name=c, size=[CUBE_HALF] * 3, rgba=COLOURS[c], density=400,
                             friction=(1.5, 0.005, 0.0001), solref=(0.01, 1.0))
                for c in self.cubes}

    def _add_fixed_places(self, arena) -> None:
        for name, (x, y) in zip(SLOT_NAMES, SLOT_CENTERS):
            center = (x, y, TABLE_TOP_Z + SLOT_HALF[2])
            self.fixed_places[name] = FixedPlace(name, "slot", center, SLOT_HALF)
            add_static_box(arena.worldbody, name, center, SLOT_HALF, (0.55, 0.55, 0.6, 1.0), collide=False)

    def set_scene(self, towers: Towers, slots: list[str] | None = None) -> None:
        """The scene of the next `reset()`: `towers` bottom to top, tower i on `slots[i]`."""
        names = sorted(b for t in towers for b in t)
        if names != sorted(self.cubes):
            raise ValueError(f"scene cubes {names} differ from this env's cubes {sorted(self.cubes)}")
        if slots is None:
            slots = SLOT_NAMES[:len(towers)]
        if len(slots) != len(towers) or len(set(slots)) != len(slots) or set(slots) - set(SLOT_NAMES):
            raise ValueError(f"need {len(towers)} distinct slots of {SLOT_NAMES}; got {slots}")
        self._next_scene = ([list(t) for t in towers], list(slots))

    def random_scene(self) -> tuple[Towers, list[str]]:
        """A uniformly random BlocksWorld state of this env's cubes on random distinct slots."""
        import random

        from domains.blocksworld.generator import random_state

        rng = random.Random(int(self.rng.integers(2**31)))
        while True:
            towers = random_state(self.cubes, rng)
            if len(towers) <= len(SLOT_NAMES):
                return towers, rng.sample(SLOT_NAMES, len(towers))

    def reset_settled(self, attempts: int = 5) -> int:
        """Reset to a random scene and let the cubes settle for `SETTLE_STEPS` control steps, the
        gripper open. Where MuJoCo aborts a step (3.9's box-box collider returns more contacts than
        it allows for two nearly face-aligned cubes), reset again: the env's rng draws the next
        arrangement, so a seed still gives one scene. (A scene given by `set_scene` is the first
        attempt's only.) Returns the aborts; the FatalError after `attempts` (>= 1) of them."""
        import mujoco

        hold = np.r_[np.zeros(6), -1.0]
        for aborts in range(attempts):
            try:
                self.reset()
                for _ in range(SETTLE_STEPS):
                    self.step(hold)
                return aborts
            except mujoco.FatalError:
                if aborts == attempts - 1:
                    raise
        raise AssertionError("unreachable")

    def _place_objects(self) -> None:
        towers, slots = self._next_scene or self.random_scene()
        self._next_scene = None
        self.scene = (towers, slots)
        for tower, slot in zip(towers, slots):
            cx, cy, _ = self.fixed_places[slot].center
            for level, cube in enumerate(tower):
                dx, dy = self.rng.uniform(-XY_NOISE, XY_NOISE, 2) / (1 + level)
                z = TABLE_TOP_Z + CUBE_HALF + level * (2 * CUBE_HALF + 0.0005) + 0.0005
                self.set_object_pose(cube, (cx + dx, cy + dy, z), self.rng.uniform(-YAW_NOISE, YAW_NOISE))

    def slot_of(self, position) -> str | None:
        """The slot whose square holds the (x, y) of `position`, if any."""
        for name in SLOT_NAMES:
            if self.fixed_places[name].contains_xy(position, margin=0.01):
                return name
        return None

    def at_place(self, obj: str, place: str) -> bool:
        """`obj` rests on cube `place`, or stands on the table inside slot `place`."""
        pos = self.object_pose(obj)[0]
        if place in self.fixed_places:
            return on_table(pos) and self.slot_of(pos) == place
        return rests_on(pos, self.object_pose(place)[0])

    def free_slots(self, ignore=()) -> list[str]:
        """Slots with no cube (other than those in `ignore`) standing on the table inside them."""
        taken = {self.slot_of(self.object_pose(c)[0]) for c in self.cubes
                 if c not in ignore and self.object_pose(c)[0][2] < TABLE_TOP_Z + 3 * CUBE_HALF}
        return [s for s in SLOT_NAMES if s not in taken]

    def cube_positions(self) -> dict[str, np.ndarray]:
        """Each cube's centre, world frame (metres)."""
        return {c: self.object_pose(c)[0] for c in self.cubes}

    def held_cubes(self) -> list[str]:
        """Cubes the gripper holds off the table (finger contacts, and lifted above a resting cube's height)."""
        return [c for c in self.cubes
                if self.is_grasping(c) and self.object_pose(c)[0][2] > TABLE_TOP_Z + CUBE_HALF + 0.005]
