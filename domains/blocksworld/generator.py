"""Uniformly random BlocksWorld problems.

A state of n blocks is a set of towers. The number of states with k towers is
the Lah number L(n, k) = C(n-1, k-1) n! / k!; drawing k with weight L(n, k),
then cutting a random permutation of the blocks at k-1 random gaps, gives
every state the same probability. Goals name every block's position
(`on` / `on-table`), as in the reference set.
"""
from __future__ import annotations

import math
import os
import random
from pathlib import Path

from domains import BLOCKSWORLD_DOMAIN

Towers = list[list[str]]  # each tower bottom to top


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


def state_facts(towers: Towers) -> list[str]:
    """on / on-table facts of a state, bottom to top."""
    facts = []
    for tower in towers:
        facts.append(f"(on-table {tower[0]})")
        facts += [f"(on {top} {below})" for below, top in zip(tower, tower[1:])]
    return facts


def problem_pddl(name: str, init: Towers, goal: Towers) -> str:
    blocks = sorted((b for t in init for b in t), key=lambda b: (len(b), b))
    init_facts = ["(handempty)"]
    for tower in init:
        init_facts += [f"(on-table {tower[0]})"] + [f"(on {t} {b})" for b, t in zip(tower, tower[1:])]
        init_facts.append(f"(clear {tower[-1]})")
    return (f"(define (problem {name})\n  (:domain blocksworld)\n"
            f"  (:objects {' '.join(blocks)} - block)\n"
            f"  (:init {init_facts[0]}\n" + "".join(f"    {f}\n" for f in init_facts[1:]) + "  )\n"
            "  (:goal (and\n" + "".join(f"    {f}\n" for f in state_facts(goal)) + "  )))\n")


def generate(out_dir: str | Path, sizes, per_size: int, seed: int) -> list[Path]:
    """Write bw-NN-KK.pddl for each size and index (and domain.pddl) into out_dir.

    Problem (n, k) depends only on (seed, n, k), so a set can be extended
    without changing the problems already written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    _write_atomic(out / "domain.pddl", BLOCKSWORLD_DOMAIN.read_text())
    written = []
    for n in sizes:
        blocks = [f"b{i}" for i in range(1, n + 1)]
        for k in range(per_size):
            rng = random.Random(f"{seed}-{n}-{k}")
            init = random_state(blocks, rng)
            goal = random_state(blocks, rng)
            while sorted(map(tuple, goal)) == sorted(map(tuple, init)):
                goal = random_state(blocks, rng)
            path = out / f"bw-{n:02d}-{k:02d}.pddl"
            _write_atomic(path, problem_pddl(path.stem, init, goal))
            written.append(path)
    return written


def _write_atomic(path: Path, text: str) -> None:
    """Write via a private temporary file and rename; leave an identical file untouched
    (so concurrent readers, e.g. two training runs sharing a data folder, never see a partial file)."""
    if path.exists() and path.read_text() == text:
        return
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
