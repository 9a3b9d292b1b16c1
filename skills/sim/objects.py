"""What a tabletop scene holds: movable objects (cubes, boxes) and fixed places (slots, bins).

Every object knows its 3-D box (centre, half sizes, rotation) so that its 2-D
ground-truth box in any camera follows from the camera model.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skills.sim.camera import box_corners

@dataclass(frozen=True)
class FixedPlace:
    """A place that never moves: a table slot or a bin. `half_size` bounds its 3-D box."""

    name: str
    kind: str  # "slot" | "bin"
    center: tuple[float, float, float]
    half_size: tuple[float, float, float]

    def corners(self) -> np.ndarray:
        return box_corners(self.center, self.half_size, np.eye(3))

    def contains_xy(self, point, margin: float = 0.0) -> bool:
        return bool(np.all(np.abs(np.asarray(point)[:2] - np.asarray(self.center[:2]))
                           <= np.asarray(self.half_size[:2]) + margin))


def add_static_box(worldbody, name: str, center, half_size, rgba, collide: bool) -> None:
    """Append one fixed box geom to the arena's worldbody (visual only unless `collide`)."""
    from robosuite.utils.mjcf_utils import new_geom

    worldbody.append(new_geom(
        name=name, type="box", size=half_size, pos=center, rgba=rgba,
        group=1 if not collide else 0,
        contype=1 if collide else 0, conaffinity=1 if collide else 0,
        friction=(1.0, 0.005, 0.0001), solref=(0.02, 1.0),
    ))
    if collide:  # a visual twin so the box also renders with visual meshes only
        worldbody.append(new_geom(name=name + "_vis", type="box", size=half_size, pos=center,
                                  rgba=rgba, group=1, contype=0, conaffinity=0))
