"""Fast Downward's own translation of a problem as one of our STRIPS tasks, to run our search and
heuristics on the representation Fast Downward plans over (its translator's multi-valued
variables, after its relevance analysis and simplification; `planner.oracle.translate` makes the
text).

Each value of each variable becomes a fact `(varN=value name)`. An operator's prevail conditions
and the values its effects require are its preconditions; an effect adds the new value and
deletes the one it requires, or, where it requires none, every other value of the variable.
Conditional effects and axioms are refused (outside our fragment, as in our own grounding).
"""
from __future__ import annotations

from planner.task import Task


def sas_task(text: str, name: str = "sas") -> Task:
    """Our Task of an output.sas text (format version 3). ValueError on conditional effects or axioms."""
    lines = iter(text.splitlines())
    section = lambda word: _expect(lines, f"begin_{word}")
    section("version")
    if next(lines) != "3":
        raise ValueError("output.sas: not format version 3")
    _expect(lines, "end_version")
    section("metric")
    use_costs = next(lines) == "1"
    _expect(lines, "end_metric")
    domains, facts = [], []
    for var in range(int(next(lines))):
        section("variable")
        next(lines)  # its name
        if next(lines) != "-1":
            raise ValueError("output.sas: axioms are outside the supported fragment")
        values = [next(lines) for _ in range(int(next(lines)))]
        domains.append(list(range(len(facts), len(facts) + len(values))))
        facts += [f"(var{var}={value})" for value in values]
        _expect(lines, "end_variable")
    for _ in range(int(next(lines))):  # mutex groups: implied by the variables for our purpose
        section("mutex_group")
        for _ in range(int(next(lines))):
            next(lines)
        _expect(lines, "end_mutex_group")
    section("state")
    init = [domains[var][int(next(lines))] for var in range(len(domains))]
    _expect(lines, "end_state")
    section("goal")
    goal = _facts(lines, domains)
    _expect(lines, "end_goal")
    operators = [_operator(lines, domains, use_costs) for _ in range(int(next(lines)))]
    if int(next(lines)):
        raise ValueError("output.sas: axioms are outside the supported fragment")
    return Task.build(name, facts, operators, init, goal)


def _operator(lines, domains: list[list[int]], use_costs: bool) -> tuple:
    _expect(lines, "begin_operator")
    op_name = f"({next(lines)})"
    pre = _facts(lines, domains)  # the prevail conditions
    add, delete = [], []
    for _ in range(int(next(lines))):
        fields = [int(x) for x in next(lines).split()]  # conditions, [var value] each, var, required, new
        conditions, (var, required, new) = fields[0], fields[-3:]
        if conditions:
            raise ValueError(f"output.sas: operator {op_name} has a conditional effect")
        add.append(domains[var][new])
        if required >= 0:
            pre.append(domains[var][required])
            delete.append(domains[var][required])
        else:
            delete += [f for f in domains[var] if f != domains[var][new]]
    cost = int(next(lines))
    _expect(lines, "end_operator")
    return op_name, pre, add, delete, cost if use_costs else 1


def _facts(lines, domains: list[list[int]]) -> list[int]:
    """A count line, then that many "var value" lines, as our fact indices."""
    pairs = [next(lines).split() for _ in range(int(next(lines)))]
    return [domains[int(var)][int(value)] for var, value in pairs]


def _expect(lines, word: str) -> None:
    got = next(lines)
    if got != word:
        raise ValueError(f"output.sas: expected {word}, found {got!r}")
