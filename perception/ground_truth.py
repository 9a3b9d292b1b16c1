"""The `ground-truth` perception: the BlocksWorld facts of the simulator's own poses and contacts
(the ideal detector, and the reference a learned perception is checked against)."""
from __future__ import annotations

from domains.blocksworld.tabletop import facts_from_positions


class GroundTruth:
    """`ground_truth(env)` -> facts, from `env.cube_positions()` and `env.held_cubes()`."""

    name = "ground-truth"

    def __call__(self, env) -> set[str]:
        return ground_truth_facts(env)


def ground_truth_facts(env) -> set[str]:
    """The facts of a blocks env's current state (see `facts_from_positions`)."""
    return facts_from_positions(env.cube_positions(), env.held_cubes())
