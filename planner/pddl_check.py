"""Declaration checks of a parsed domain and problem: what the `pddl` package accepts but is not
well-formed PDDL, each reported as one `PlanningInputError` naming the place where it occurs.

Checked (actions and objects in name order): action names are unique; every predicate an action, the initial state or the goal uses
is declared, with its declared arity; every type an action parameter, a constant or an object
names is declared; every object an initial fact or the goal names is a declared object or
constant. (Type compatibility of arguments is left to grounding, as Fast Downward leaves it.)
"""
from __future__ import annotations

import re

from pddl.logic.base import And, Not
from pddl.logic.predicates import EqualTo, Predicate
from pddl.logic.terms import Constant, Variable

from planner.errors import PlanningInputError
from planner.pddl_lenient import ROOT_TYPE, strip_comments



def locate(text: str, pattern: str, after: str | None = None) -> tuple[int | None, int | None]:
    """(line, column), 1-based, of the first match of regex `pattern` in `text` (after the first
    match of `after`, if given); (None, None) when there is none."""
    start = 0
    if after is not None:
        m = re.search(after, text)
        start = m.end() if m else 0
    m = re.compile(pattern).search(text, start)
    return position(text, m.start()) if m else (None, None)


def position(text: str, index: int) -> tuple[int, int]:
    """(line, column), 1-based, of character `index` of `text`."""
    return text.count("\n", 0, index) + 1, index - (text.rfind("\n", 0, index) + 1) + 1


def _name(word: str) -> str:
    """A regex for `word` as a whole PDDL name."""
    return rf"(?<![\w?-]){re.escape(word)}(?![\w-])" if not word.startswith("?") else re.escape(word) + r"(?![\w-])"


def _atoms(formula):
    """The predicate atoms of a conjunction of (negated) literals, in order; others are skipped
    (flattening rejects them with its own message)."""
    if isinstance(formula, And):
        for op in formula.operands:
            yield from _atoms(op)
    elif isinstance(formula, Not):
        yield from _atoms(formula.argument)
    elif isinstance(formula, Predicate):
        yield formula


def check_domain(domain, text: str, file: str) -> None:
    """Unique action names, declared types and predicates with their arities in `domain`."""
    seen = set()
    for m in re.finditer(r"\(\s*:action\s+([^\s()]+)", strip_comments(text)):
        if m.group(1) in seen:
            line, col = position(text, m.start())
            raise PlanningInputError(f"action '{m.group(1)}' is defined twice", file, line, col)
        seen.add(m.group(1))
    types = {str(t) for t in domain.types} | {ROOT_TYPE}
    for parent in domain.types.values():
        _check_type(parent, types, text, file, "type declaration")
    for c in sorted(domain.constants, key=lambda o: str(o.name)):
        for tag in c.type_tags:
            _check_type(tag, types, text, file, f"constant '{c.name}'")
    arity = {str(p.name): len(p.terms) for p in domain.predicates}
    for action in sorted(domain.actions, key=lambda a: str(a.name)):
        after = rf"\(\s*:action\s+{re.escape(str(action.name))}(?![\w-])"
        for v in action.parameters:
            for tag in v.type_tags:
                _check_type(tag, types, text, file, f"parameter ?{v.name} of action '{action.name}'", after)
        effects = action.effect.operands if isinstance(action.effect, And) else [action.effect]
        for atom in [*_atoms(action.precondition), *(a for e in effects for a in _atoms(e))]:
            _check_atom(atom, arity, text, file, after, f"action '{action.name}'")


def check_problem(domain, problem, text: str, file: str) -> None:
    """Declared object types, and declared predicates (with their arities) and objects in the
    initial state and the goal of `problem`."""
    types = {str(t) for t in domain.types} | {ROOT_TYPE}
    for obj in sorted(problem.objects, key=lambda o: str(o.name)):
        for tag in obj.type_tags:
            _check_type(tag, types, text, file, f"object '{obj.name}'", r"\(\s*:objects")
    arity = {str(p.name): len(p.terms) for p in domain.predicates}
    objects = {str(o.name) for o in problem.objects} | {str(c.name) for c in domain.constants}
    for section, atoms in ((r"\(\s*:init", [f for f in problem.init if isinstance(f, Predicate)]),
                           (r"\(\s*:goal", list(_atoms(problem.goal)) + _equalities(problem.goal))):
        for atom in atoms:
            if isinstance(atom, Predicate):
                _check_atom(atom, arity, text, file, section, section[5:].strip(":"))
            for term in _terms(atom):
                if isinstance(term, Constant) and str(term.name) not in objects:
                    line, col = locate(text, _name(str(term.name)), after=section)
                    raise PlanningInputError(f"undeclared object '{term.name}' in the {section[5:].strip(':')}",
                                             file, line, col)


def _terms(atom):
    return atom.terms if isinstance(atom, Predicate) else (atom.left, atom.right)


def _equalities(formula) -> list:
    if isinstance(formula, And):
        return [e for op in formula.operands for e in _equalities(op)]
    if isinstance(formula, Not):
        return _equalities(formula.argument)
    return [formula] if isinstance(formula, EqualTo) else []


def _check_type(tag, types: set[str], text: str, file: str, where: str, after: str | None = None) -> None:
    if tag is not None and str(tag) not in types:
        line, col = locate(text, r"-\s*" + _name(str(tag)), after=after)
        raise PlanningInputError(f"undeclared type '{tag}' of {where}", file, line, col)


def _check_atom(atom: Predicate, arity: dict[str, int], text: str, file: str, after: str, where: str) -> None:
    name = str(atom.name)
    if name in arity and len(atom.terms) == arity[name]:
        return
    words = [name] + [("?" if isinstance(t, Variable) else "") + str(t.name) for t in atom.terms]
    line, col = locate(text, r"\(\s*" + r"\s+".join(_name(w) for w in words) + r"\s*\)", after=after)
    if name not in arity:
        raise PlanningInputError(f"undeclared predicate '{name}' in {where}", file, line, col)
    raise PlanningInputError(f"predicate '{name}' takes {arity[name]} argument(s), "
                                 f"{len(atom.terms)} given in {where}", file, line, col)
