"""Uniformly random BlocksWorld problems.

A state of n blocks is a set of towers. The number of states with k towers is
the Lah number L(n, k) = C(n-1, k-1) n! / k!; drawing k with weight L(n, k),
then cutting a random permutation of the blocks at k-1 random gaps, gives
every state the same probability. Goals name every block's position
(`on` / `on-table`), as in the reference set.
"""
from __future__ import annotations

import math
import random
from pathlib import Path

from domains import BLOCKSWORLD_DOMAIN
from domains.blocksworld.state import Towers, problem_pddl
from planner.files import write_atomic


def lah(n: int, k: int) -> int:
    return math.comb(n - 1, k - 1) * math.factorial(n) // math.factorial(k)


def random_state(blocks: list[str], rng: random.Random) -> Towers:
    """A BlocksWorld state drawn uniformly from all states of `blocks` (hand empty)."""
    n = len(blocks)
    k = rng.choices(range(1, n + 1), weights=[lah(n, k) for k in range(1, n + 1)])[0]
    order = list(blocks)
    rng.shuffle(order)
    cuts = sorted(rng.sample(range(1, n), k - 1))
    return [order[a:b] for a, b in zip([0] + cuts, cuts + [n])]


def random_problem(name: str, blocks: list[str], rng: random.Random) -> str:
    """A problem over `blocks`: a start and a goal state drawn uniformly (`random_state`), the goal
    redrawn while it equals the start, the goal naming every block's position."""
    init = random_state(blocks, rng)
    goal = random_state(blocks, rng)
    while sorted(map(tuple, goal)) == sorted(map(tuple, init)):
        goal = random_state(blocks, rng)
    return problem_pddl(name, init, goal)


def generate(out_dir: str | Path, sizes, per_size: int, seed: int) -> list[Path]:
    """Write bw-NN-KK.pddl for each size and index (and domain.pddl) into out_dir.

    Problem (n, k) depends only on (seed, n, k), so a set can be extended
    without changing the problems already written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_atomic(out / "domain.pddl", BLOCKSWORLD_DOMAIN.read_text(), keep_identical=True)
    written = []
    for n in sizes:
        blocks = [f"b{i}" for i in range(1, n + 1)]
        for k in range(per_size):
            path = out / f"bw-{n:02d}-{k:02d}.pddl"
            write_atomic(path, random_problem(path.stem, blocks, random.Random(f"{seed}-{n}-{k}")), keep_identical=True)
            written.append(path)
    return written
