"""The physical BlocksWorld of the tabletop scenes, without the simulator: cube colours and size,
table height, slots, and the facts that 3-D cube positions make true.

The simulator (`skills.sim`) builds its scenes from these numbers; perception (ground truth
or the detector's boxes lifted to 3-D) turns positions back into facts with
`facts_from_positions`, so both read a scene the same way.
"""
from __future__ import annotations

import numpy as np

from domains.blocksworld.state import Towers, towers_from_facts

COLOURS: dict[str, tuple[float, float, float, float]] = {  # RGBA in [0, 1]
    "red": (0.85, 0.1, 0.1, 1.0),
    "green": (0.1, 0.7, 0.15, 1.0),
    "blue": (0.1, 0.25, 0.9, 1.0),
    "yellow": (0.95, 0.85, 0.1, 1.0),
    "cyan": (0.1, 0.8, 0.85, 1.0),
    "magenta": (0.8, 0.15, 0.8, 1.0),
}
TABLE_TOP_Z = 0.8  # metres, world frame
CUBE_HALF = 0.025  # half the edge of a cube, metres
SLOT_CENTERS = [(x, y) for x in (-0.07, 0.07) for y in (-0.16, 0.0, 0.16)]
SLOT_NAMES = [f"slot{i}" for i in range(len(SLOT_CENTERS))]
MIN_CUBES, MAX_CUBES = 3, 6

LEVEL_TOLERANCE = 0.012  # metres of height error a resting cube may have
ALIGN_TOLERANCE = 0.6 * 2 * CUBE_HALF  # horizontal offset still counted as "on"


def check_cubes(cubes) -> None:
    """Raise ValueError unless `cubes` are 3-6 distinct colours of `COLOURS`."""
    cubes = list(cubes)
    if set(cubes) - set(COLOURS) or not MIN_CUBES <= len(cubes) <= MAX_CUBES or len(set(cubes)) != len(cubes):
        raise ValueError(f"a tabletop scene has {MIN_CUBES}-{MAX_CUBES} distinct cubes named by colour "
                         f"({', '.join(COLOURS)}); got {', '.join(cubes)}")


def scene_towers(facts) -> tuple[Towers, list[str]]:
    """(towers, cube names sorted) of a hand-empty state given as facts that can stand on the
    table: 3-6 colour-named cubes in at most len(SLOT_NAMES) towers. ValueError otherwise."""
    facts = set(facts)
    if "(handempty)" not in facts:
        raise ValueError("the hand must be empty")
    towers = towers_from_facts(facts)
    cubes = sorted(b for t in towers for b in t)
    check_cubes(cubes)
    if len(towers) > len(SLOT_NAMES):
        raise ValueError(f"{len(towers)} towers do not fit the table's {len(SLOT_NAMES)} slots")
    return towers, cubes


def rests_on(top, below) -> bool:
    """A cube centred at `top` rests on one centred at `below` (3-D positions, metres)."""
    top, below = np.asarray(top), np.asarray(below)
    return bool(np.linalg.norm(top[:2] - below[:2]) < ALIGN_TOLERANCE
                and abs(top[2] - below[2] - 2 * CUBE_HALF) < LEVEL_TOLERANCE)


def on_table(position) -> bool:
    return abs(float(position[2]) - (TABLE_TOP_Z + CUBE_HALF)) < LEVEL_TOLERANCE


def facts_from_positions(positions: dict, held=()) -> set[str]:
    """BlocksWorld facts of cubes at 3-D centre `positions` (name -> xyz), `held` naming cubes in
    the gripper. A cube that neither rests on the table, on another cube, nor is held (tipped
    over, mid-fall) appears in no `on` / `on-table` / `holding` fact."""
    held = set(held)
    facts: set[str] = set()
    covered: set[str] = set()
    for c, pos in positions.items():
        if c in held:
            continue
        if on_table(pos):
            facts.add(f"(on-table {c})")
            continue
        for d, below in positions.items():
            if d != c and d not in held and rests_on(pos, below):
                covered.add(d)
                facts.add(f"(on {c} {d})")
                break
    facts |= {f"(clear {c})" for c in positions if c not in covered and c not in held}
    facts |= {f"(holding {c})" for c in held}
    if not held:
        facts.add("(handempty)")
    return facts
