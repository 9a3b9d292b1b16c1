"""BlocksWorld states as towers and as PDDL facts: the one home of both directions.

A state with the hand empty is a list of towers, each bottom to top. Facts are
PDDL atoms as the planner names them: ``(on-table a)``, ``(on b a)``,
``(clear b)``, ``(handempty)`` (and ``(holding x)`` while a block is held).
"""
from __future__ import annotations

Towers = list[list[str]]  # each tower bottom to top


def position_facts(towers: Towers) -> list[str]:
    """The `on-table` / `on` facts of a state, tower by tower bottom to top (a goal names these)."""
    facts = []
    for tower in towers:
        facts.append(f"(on-table {tower[0]})")
        facts += [f"(on {top} {below})" for below, top in zip(tower, tower[1:])]
    return facts


def state_facts(towers: Towers) -> list[str]:
    """Every fact of a hand-empty state: `handempty`, then per tower `on-table`, `on`s, `clear`."""
    facts = ["(handempty)"]
    for tower in towers:
        facts += position_facts([tower]) + [f"(clear {tower[-1]})"]
    return facts


def parse_atom(fact: str) -> tuple[str, ...]:
    """'(on a b)' -> ('on', 'a', 'b')."""
    return tuple(fact.strip().strip("()").split())


def towers_from_facts(facts) -> Towers:
    """The towers of a hand-empty state given by its `on-table` / `on` facts (bases sorted by name).

    Raises ValueError when the facts are no set of towers: a block on two blocks, two blocks on
    one, a block held, or a cycle / a block on nothing."""
    atoms = [parse_atom(f) for f in facts]
    if any(a[0] == "holding" for a in atoms):
        raise ValueError("a block is held: the hand is not empty")
    above: dict[str, str] = {}
    below: dict[str, str] = {}
    for a in atoms:
        if a[0] == "on":
            top, base = a[1], a[2]
            if top in below or base in above:
                raise ValueError(f"'(on {top} {base})' conflicts with another 'on' fact")
            above[base], below[top] = top, base
    bases = sorted(a[1] for a in atoms if a[0] == "on-table")
    blocks = set(bases) | set(above) | set(below)
    towers = []
    for base in bases:
        if base in below:
            raise ValueError(f"block {base} is both on the table and on {below[base]}")
        tower = [base]
        while tower[-1] in above:
            tower.append(above[tower[-1]])
        towers.append(tower)
    if sum(map(len, towers)) != len(blocks):
        raise ValueError("some blocks stand on no tower (a cycle of 'on' facts, or a block on nothing)")
    return towers


def parse_goal(text: str, blocks) -> list[str]:
    """Goal facts of a text such as "red on green, green on table" (`X on Y`, `X on table`, or a
    PDDL atom such as `(on red green)`), over `blocks`. ValueError naming the bad part: an unknown
    block, a block on itself, a block asked to be in two places, or two blocks on one."""
    blocks = set(blocks)
    facts, where = [], {}
    for part in (p.strip() for p in text.replace(";", ",").split(",")):
        if not part:
            continue
        words = part.strip("()").replace("on-table", "on table").split()
        if words[:1] == ["on"]:  # PDDL order: (on top below)
            words = [words[1], "on", *words[2:]] if len(words) >= 2 else words
        if len(words) != 3 or words[1] != "on":
            raise ValueError(f"goal part '{part}': expected 'X on Y' or 'X on table'")
        top, below = words[0], words[2]
        for name in (top, below):
            if name != "table" and name not in blocks:
                raise ValueError(f"goal part '{part}': no block '{name}' in the scene ({', '.join(sorted(blocks))})")
        if top == below:
            raise ValueError(f"goal part '{part}': a block cannot be on itself")
        if where.get(top, below) != below:
            raise ValueError(f"goal part '{part}': {top} is also asked to be on {where[top]}")
        if below != "table" and below in where.values():
            raise ValueError(f"goal part '{part}': another block is also asked to be on {below}")
        where[top] = below
        facts.append(f"(on-table {top})" if below == "table" else f"(on {top} {below})")
    if not facts:
        raise ValueError("the goal names no fact")
    return facts


def problem_pddl(name: str, init: Towers, goal, domain: str = "blocksworld") -> str:
    """A typed BlocksWorld problem: objects sorted by (length, name), init `state_facts(init)`,
    goal `position_facts(goal)` for goal towers, or the goal facts themselves (a list of atoms)."""
    blocks = sorted((b for t in init for b in t), key=lambda b: (len(b), b))
    init_facts = state_facts(init)
    goal_facts = goal if goal and isinstance(goal[0], str) else position_facts(goal)
    return (f"(define (problem {name})\n  (:domain {domain})\n"
            f"  (:objects {' '.join(blocks)} - block)\n"
            f"  (:init {init_facts[0]}\n" + "".join(f"    {f}\n" for f in init_facts[1:]) + "  )\n"
            "  (:goal (and\n" + "".join(f"    {f}\n" for f in goal_facts) + "  )))\n")
