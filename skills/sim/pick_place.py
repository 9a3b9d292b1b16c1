"""The thesis' Pick-Place: four coloured boxes, four fixed bins, 16 variations (box i into bin j).

Boxes spawn in four slots (6 x 15 cm) parallel to the row of bins, one box per
slot in a random order, at a random spot inside its slot.
"""
from __future__ import annotations


from skills.sim import load_robosuite

load_robosuite()
from robosuite.models.objects import BoxObject  # noqa: E402

from domains.blocksworld.tabletop import COLOURS, TABLE_TOP_Z
from skills.sim.objects import FixedPlace, add_static_box
from skills.sim.tabletop import TabletopEnv

BOX_COLOURS = ("red", "green", "blue", "yellow")
BOX_HALF = (0.02, 0.02, 0.03)
BIN_NAMES = [f"bin{i}" for i in range(4)]
BIN_Y = (-0.24, -0.08, 0.08, 0.24)
BIN_X = 0.12
BIN_HALF = (0.07, 0.07, 0.03)  # outer half sizes
WALL = 0.005  # thickness of the bins' walls and floor, metres
SPAWN_X = -0.12
SPAWN_HALF = (0.03, 0.075)  # each spawn slot is 6 x 15 cm
SPAWN_MARGIN = 0.025
BIN_RGBA = (0.45, 0.3, 0.15, 1.0)


class PickPlaceBins(TabletopEnv):
    """Four boxes (`BOX_COLOURS`) and four bins (`BIN_NAMES`)."""

    def _make_objects(self) -> dict:
        return {f"{c}_box": BoxObject(name=f"{c}_box", size=list(BOX_HALF), rgba=COLOURS[c], density=300,
                                      friction=(1.5, 0.005, 0.0001), solref=(0.01, 1.0))
                for c in BOX_COLOURS}

    def _add_fixed_places(self, arena) -> None:
        hx, hy, hz = BIN_HALF
        for name, y in zip(BIN_NAMES, BIN_Y):
            base_z = TABLE_TOP_Z + hz
            self.fixed_places[name] = FixedPlace(name, "bin", (BIN_X, y, base_z), BIN_HALF)
            parts = {
                "floor": ((BIN_X, y, TABLE_TOP_Z + WALL / 2), (hx, hy, WALL / 2)),
                "wall_xn": ((BIN_X - hx + WALL / 2, y, base_z), (WALL / 2, hy, hz)),
                "wall_xp": ((BIN_X + hx - WALL / 2, y, base_z), (WALL / 2, hy, hz)),
                "wall_yn": ((BIN_X, y - hy + WALL / 2, base_z), (hx, WALL / 2, hz)),
                "wall_yp": ((BIN_X, y + hy - WALL / 2, base_z), (hx, WALL / 2, hz)),
            }
            for part, (center, half) in parts.items():
                add_static_box(arena.worldbody, f"{name}_{part}", center, half, BIN_RGBA, collide=True)

    def _place_objects(self) -> None:
        order = self.rng.permutation(len(BOX_COLOURS))
        for slot, idx in enumerate(order):
            dx = self.rng.uniform(-1, 1) * (SPAWN_HALF[0] - BOX_HALF[0])
            dy = self.rng.uniform(-1, 1) * (SPAWN_HALF[1] - SPAWN_MARGIN)
            pos = (SPAWN_X + dx, BIN_Y[slot] + dy, TABLE_TOP_Z + BOX_HALF[2] + 0.001)
            self.set_object_pose(f"{BOX_COLOURS[idx]}_box", pos, self.rng.uniform(-0.3, 0.3))

    def bin_of(self, position) -> str | None:
        """The bin whose inside holds `position` (below its rim), if any."""
        for name in BIN_NAMES:
            place = self.fixed_places[name]
            if place.contains_xy(position, margin=-WALL) and position[2] < TABLE_TOP_Z + 2 * BIN_HALF[2] + 0.02:
                return name
        return None

    def at_place(self, obj: str, place: str) -> bool:
        """`obj` lies inside bin `place`."""
        return self.bin_of(self.object_pose(obj)[0]) == place
