"""The BlocksWorld state read off the simulator: `on`, `on-table`, `clear`, `handempty`, `holding`."""
from __future__ import annotations

import numpy as np

from skills.sim.blocks import CUBE_HALF, TabletopBlocks
from skills.sim.tabletop import TABLE_TOP_Z

LEVEL_TOLERANCE = 0.012  # metres of height error a resting cube may have
ALIGN_TOLERANCE = 0.6 * 2 * CUBE_HALF  # horizontal offset still counted as "on"


def symbolic_state(env: TabletopBlocks) -> set[str]:
    """Facts as PDDL atoms, e.g. ``(on red blue)``. A cube that neither rests on the table,
    on another cube, nor is held (tipped over, mid-fall) appears in no `on`/`on-table`/`holding` fact."""
    pos = {c: env.object_pose(c)[0] for c in env.cubes}
    held = [c for c in env.cubes if env.is_grasping(c) and pos[c][2] > TABLE_TOP_Z + CUBE_HALF + 0.005]
    facts: set[str] = set()
    below_of: dict[str, str] = {}
    for c in env.cubes:
        if c in held:
            continue
        if abs(pos[c][2] - (TABLE_TOP_Z + CUBE_HALF)) < LEVEL_TOLERANCE:
            facts.add(f"(on-table {c})")
            continue
        for d in env.cubes:
            if d != c and d not in held and rests_on(pos[c], pos[d]):
                below_of[c] = d
                facts.add(f"(on {c} {d})")
                break
    covered = set(below_of.values())
    facts |= {f"(clear {c})" for c in env.cubes if c not in covered and c not in held}
    facts |= {f"(holding {c})" for c in held}
    if not held:
        facts.add("(handempty)")
    return facts


def rests_on(top: np.ndarray, below: np.ndarray) -> bool:
    return (np.linalg.norm(top[:2] - below[:2]) < ALIGN_TOLERANCE
            and abs(top[2] - below[2] - 2 * CUBE_HALF) < LEVEL_TOLERANCE)


def towers_facts(towers) -> set[str]:
    """The same facts for a state given as towers (bottom to top), hand empty."""
    from domains.blocksworld.generator import state_facts

    return set(state_facts(towers)) | {f"(clear {t[-1]})" for t in towers} | {"(handempty)"}
