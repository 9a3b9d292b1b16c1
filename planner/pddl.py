"""PDDL text -> lifted model (the `pddl` package) -> grounded STRIPS `Task`.

Supported: ``:strips :typing :negative-preconditions :equality :action-costs``
(names are case-insensitive). Grounding keeps only operators and facts that are
reachable in the delete relaxation; static predicates (in no effect) are
evaluated during grounding and compiled away; negative preconditions and goals
on fluents become complementary ``(not-p ...)`` facts.
"""
from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass
from pathlib import Path

import lark
from pddl.exceptions import PDDLError
from pddl.logic.base import And, Not
from pddl.logic.functions import Increase, NumericFunction, NumericValue
from pddl.logic.functions import EqualTo as NumericEqualTo
from pddl.logic.predicates import EqualTo, Predicate
from pddl.logic.terms import Constant, Variable
from pddl.parser.domain import DomainParser
from pddl.parser.problem import ProblemParser
from pddl.requirements import Requirements

from planner.errors import PlanningInputError, PlanningWarning, UnsupportedFeatureError
from planner.pddl_check import check_domain, check_problem
from planner.pddl_lenient import ROOT_TYPE, lenient_domain, root_type_untyped
from planner.task import Task

SUPPORTED_REQUIREMENTS = {Requirements.STRIPS, Requirements.TYPING, Requirements.NEG_PRECONDITION,
                          Requirements.EQUALITY, Requirements.ACTION_COSTS}
IMPLIED_BY_COSTS = ":numeric-fluents"


@dataclass(frozen=True)
class Literal:
    """A (possibly negated) atom or equality over terms (variable or object names)."""
    positive: bool
    predicate: str  # "=" for equality
    terms: tuple[str, ...]


@dataclass(frozen=True)
class Schema:
    """An action schema flattened to literal lists."""
    name: str
    params: tuple[tuple[str, frozenset], ...]  # (variable name, allowed types)
    pre: tuple[Literal, ...]
    eff: tuple[Literal, ...]
    cost: tuple  # ("value", v) or ("function", name, terms) terms, summed


@functools.lru_cache(maxsize=None)
def _parser(kind: str):
    return DomainParser() if kind == "domain" else ProblemParser()


def _parse(path: str | Path, kind: str):
    """Parse a file; returns (model, whether :numeric-fluents is declared as written, the
    lower-cased text)."""
    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise PlanningInputError(f"cannot read {kind} file: {getattr(e, 'strerror', None) or e}", str(path))
    text = text.lower()
    declared = ":numeric-fluents" in text
    if kind == "domain":
        text = _allow_cost_functions(lenient_domain(text, str(path)))
    else:
        text = root_type_untyped(text)
    try:
        return _parser(kind)(text), declared, text
    except RecursionError:
        raise PlanningInputError(f"{kind} nested too deeply to parse", str(path)) from None
    except lark.exceptions.UnexpectedInput as e:
        raise PlanningInputError(_describe_syntax_error(e, kind), str(path), e.line, e.column) from None
    except lark.exceptions.VisitError as e:
        raise _validation_error(e.orig_exc, path) from None
    except (PDDLError, ValueError, AssertionError, TypeError, KeyError) as e:
        raise _validation_error(e, path) from None


def _allow_cost_functions(text: str) -> str:
    """IPC-2008 action costs allow static cost functions such as (distance ?a ?b),
    which the `pddl` package only accepts with :numeric-fluents. Declare it for
    the parser on the same line (line numbers stay); `load_task` drops it again,
    and any numeric use beyond cost increases is rejected while flattening."""
    if ":action-costs" in text and ":numeric-fluents" not in text:
        return text.replace(":action-costs", ":action-costs " + IMPLIED_BY_COSTS, 1)
    return text


def _describe_syntax_error(e: lark.exceptions.UnexpectedInput, kind: str) -> str:
    token = getattr(e, "token", None)
    got = f"unexpected '{token}'" if token is not None and str(token) else "unexpected end of input"
    if isinstance(e, lark.exceptions.UnexpectedCharacters):
        got = f"unexpected character {e.char!r}"
    expected = sorted(getattr(e, "expected", None) or getattr(e, "allowed", None) or [])
    names = ", ".join(_TOKEN_NAMES.get(x, x.lower()) for x in expected[:8])
    return f"{kind} syntax error: {got}" + (f", expected one of: {names}" if names else "")


_TOKEN_NAMES = {"LPAR": "'('", "RPAR": "')'", "NAME": "a name", "VARIABLE": "a ?variable",
                "$END": "end of input"}


def _validation_error(e: Exception, path: Path) -> PlanningInputError:
    msg = " ".join(str(e).split()) or type(e).__name__
    if "requirement" in msg and ("not specified" in msg or "missing" in msg.lower()):
        return PlanningInputError(f"undeclared requirement: {msg}", str(path))
    return PlanningInputError(msg, str(path))


def load_task(domain_file: str | Path, problem_file: str | Path) -> Task:
    """Parse a domain and a problem file and ground them to a STRIPS `Task`.

    Raises PlanningInputError (malformed or inconsistent input, naming file and
    line) or UnsupportedFeatureError (a requirement or construct outside STRIPS
    with typing, negative preconditions, equality and action costs).
    """
    domain, numeric_declared, domain_text = _parse(domain_file, "domain")
    reqs = set(domain.requirements)
    if not numeric_declared:
        reqs.discard(Requirements.NUMERIC_FLUENTS)  # implied for the parser by _allow_cost_functions
    _check_requirements(reqs, domain_file)
    problem, _, problem_text = _parse(problem_file, "problem")
    _check_requirements(set(problem.requirements) - reqs, problem_file)
    if problem.domain_name != domain.name:
        raise PlanningInputError(f"problem is for domain '{problem.domain_name}', "
                                 f"not '{domain.name}'", str(problem_file))
    try:
        check_domain(domain, domain_text, str(domain_file))
    except RecursionError:
        raise PlanningInputError("a formula is nested too deeply", str(domain_file)) from None
    try:
        check_problem(domain, problem, problem_text, str(problem_file))
        return ground(domain, problem, str(domain_file), str(problem_file))
    except RecursionError:
        raise PlanningInputError("a formula is nested too deeply", str(problem_file)) from None


def _check_requirements(reqs, file) -> None:
    """UnsupportedFeatureError for a requirement outside the supported ones; `:adl` passes, as it
    names a bundle: a construct beyond STRIPS is refused where it is used (in flattening)."""
    bad = sorted(str(r) for r in reqs if r not in SUPPORTED_REQUIREMENTS | {Requirements.ADL})
    if bad:
        raise UnsupportedFeatureError(f"unsupported requirement {' '.join(bad)} "
                                      f"(supported: :strips :typing :negative-preconditions "
                                      f":equality :action-costs)", str(file))


# ---------------------------------------------------------------- flattening


def _term(t) -> str:
    if isinstance(t, Variable):
        return "?" + str(t.name)
    if isinstance(t, Constant):
        return str(t.name)
    raise UnsupportedFeatureError(f"unsupported term {t}")


def _literals(formula, where: str, allow_equality=True) -> list[Literal]:
    """A conjunction of literals -> list; anything else is unsupported."""
    if formula is None:
        return []
    if isinstance(formula, And):
        return [lit for op in formula.operands for lit in _literals(op, where, allow_equality)]
    positive = True
    if isinstance(formula, Not):
        positive, formula = False, formula.argument
    if isinstance(formula, Predicate):
        return [Literal(positive, str(formula.name), tuple(_term(t) for t in formula.terms))]
    if isinstance(formula, EqualTo) and allow_equality:
        return [Literal(positive, "=", (_term(formula.left), _term(formula.right)))]
    raise UnsupportedFeatureError(f"unsupported construct in {where}: {formula} "
                                  f"(only conjunctions of literals are supported)")


def _schema(action) -> Schema:
    where = f"action {action.name}"
    params = tuple(("?" + str(v.name), frozenset(map(str, v.type_tags)) or frozenset({ROOT_TYPE}))
                   for v in action.parameters)
    pre = tuple(_literals(action.precondition, f"precondition of {where}"))
    effects, cost = [], []
    for part in (action.effect.operands if isinstance(action.effect, And) else
                 ([action.effect] if action.effect is not None else [])):
        if isinstance(part, Increase):
            cost.append(_cost_term(part, where))
        else:
            effects.extend(_literals(part, f"effect of {where}", allow_equality=False))
    return Schema(str(action.name), params, pre, tuple(effects), tuple(cost))


def _cost_term(inc: Increase, where: str):
    target, value = inc.operands
    if not (isinstance(target, NumericFunction) and str(target.name) == "total-cost"):
        raise UnsupportedFeatureError(f"unsupported numeric effect in {where}: {inc}")
    if isinstance(value, NumericValue):
        return ("value", value.value)
    if isinstance(value, NumericFunction):
        return ("function", str(value.name), tuple(_term(t) for t in value.terms))
    raise UnsupportedFeatureError(f"unsupported cost expression in {where}: {value}")


# ---------------------------------------------------------------- grounding


def _type_closure(types: dict) -> dict[str, set[str]]:
    """type -> the set of it and all its ancestors."""
    parents = {str(k): (str(v) if v is not None else ROOT_TYPE) for k, v in types.items()}
    closure = {}
    for t in list(parents) + [ROOT_TYPE]:
        seen, cur = set(), t
        while cur not in seen:
            seen.add(cur)
            if cur == ROOT_TYPE:
                break
            cur = parents.get(cur, ROOT_TYPE)
        closure[t] = seen | {ROOT_TYPE}
    return closure


def _objects_by_type(domain, problem) -> dict[str, list[str]]:
    ancestors = _type_closure(domain.types)
    by_type: dict[str, set[str]] = {}
    for obj in list(domain.constants) + list(problem.objects):
        tags = {str(t) for t in obj.type_tags} or {ROOT_TYPE}
        for tag in tags:
            for t in ancestors.get(tag, {tag, ROOT_TYPE}):
                by_type.setdefault(t, set()).add(str(obj.name))
    return {t: sorted(objs) for t, objs in by_type.items()}


def _fact_name(pred: str, args) -> str:
    return f"({' '.join((pred, *args))})"


class _Grounder:
    def __init__(self, domain, problem, domain_file: str, problem_file: str):
        self.domain_file, self.problem_file = domain_file, problem_file
        self.schemas = sorted((_schema(a) for a in domain.actions), key=lambda s: s.name)
        self.fluent_preds = {lit.predicate for s in self.schemas for lit in s.eff}
        self.objects = _objects_by_type(domain, problem)
        self.atoms: set[tuple] = set()
        self.numeric: dict[tuple, float] = {}
        for fact in problem.init:
            if isinstance(fact, Predicate):
                self.atoms.add((str(fact.name), tuple(_term(t) for t in fact.terms)))
            elif isinstance(fact, NumericEqualTo):
                fn, val = fact.operands
                self.numeric[(str(fn.name), tuple(_term(t) for t in fn.terms))] = float(val.value)
            else:
                raise UnsupportedFeatureError(f"unsupported initial-state entry {fact}", problem_file)
        self.goal = _literals(problem.goal, "goal")
        self.use_costs = (problem.metric is not None and "total-cost" in str(problem.metric.expression)
                          and "minimize" in str(problem.metric.optimization).lower())

    def by_predicate(self, atoms) -> dict[str, set[tuple]]:
        index: dict[str, set[tuple]] = {}
        for pred, args in atoms:
            index.setdefault(pred, set()).add(args)
        return index

    def bindings(self, schema: Schema, index: dict[str, set[tuple]]):
        """All parameter bindings whose positive preconditions hold in `index`
        (relaxed: negative fluent literals are ignored) and whose static
        negative literals, equalities and types hold."""
        names = [p for p, _ in schema.params]
        allowed = {p: set().union(*(self.objects.get(t, []) for t in types)) for p, types in schema.params}
        positives = [l for l in schema.pre if l.positive and l.predicate != "="]
        positives.sort(key=lambda l: (l.predicate in self.fluent_preds, len(index.get(l.predicate, ()))))
        checks = [l for l in schema.pre if not l.positive or l.predicate == "="]

        def value(term, b):
            return b.get(term, term)

        def holds(lit, b):
            args = tuple(value(t, b) for t in lit.terms)
            if lit.predicate == "=":
                return (args[0] == args[1]) == lit.positive
            if lit.predicate in self.fluent_preds:  # relaxed: a negative fluent literal may hold
                return True
            return (args in index.get(lit.predicate, ())) == lit.positive

        def extend(i, b):
            if i == len(positives):
                free = [n for n in names if n not in b]
                yield from assign_free(free, 0, b)
                return
            lit = positives[i]
            for args in index.get(lit.predicate, ()):
                nb = dict(b)
                ok = len(args) == len(lit.terms)
                for term, arg in zip(lit.terms, args):
                    if term in allowed:  # a variable
                        if nb.setdefault(term, arg) != arg or arg not in allowed[term]:
                            ok = False
                            break
                    elif term != arg:
                        ok = False
                        break
                if ok and all(holds(c, nb) for c in checks if all(t in nb or t not in allowed for t in c.terms)):
                    yield from extend(i + 1, nb)

        def assign_free(free, j, b):
            if j == len(free):
                if all(holds(c, b) for c in checks):
                    yield tuple(b[n] for n in names)
                return
            for obj in sorted(allowed[free[j]]):
                b2 = dict(b)
                b2[free[j]] = obj
                yield from assign_free(free, j + 1, b2)

        for p in names:
            if not allowed[p]:
                return
        yield from extend(0, {})

    def warn_if_untypable(self) -> None:
        """A PlanningWarning when no action can take any objects by type alone (e.g. untyped
        objects against a typed domain), which grounds zero operators."""
        def typable(schema):
            return all(any(self.objects.get(t) for t in types) for _, types in schema.params)

        if self.schemas and not any(typable(s) for s in self.schemas):
            wanted = sorted({t for s in self.schemas for _, types in s.params for t in types})
            warnings.warn(PlanningWarning(f"{self.problem_file}: no action is applicable to any object: no "
                                          f"object has the type(s) {', '.join(wanted)} its parameters take"))

    def reachable_operators(self) -> dict[tuple, dict]:
        """Fixpoint of relaxed reachability: (schema name, args) -> substitution."""
        reached = set(self.atoms)
        ops: dict[tuple, tuple[Schema, dict]] = {}
        changed = True
        while changed:
            changed = False
            index = self.by_predicate(reached)
            for schema in self.schemas:
                for args in self.bindings(schema, index):
                    key = (schema.name, args)
                    if key in ops:
                        continue
                    sub = dict(zip((p for p, _ in schema.params), args))
                    ops[key] = (schema, sub)
                    for lit in schema.eff:
                        atom = (lit.predicate, tuple(sub.get(t, t) for t in lit.terms))
                        if lit.positive and atom not in reached:
                            reached.add(atom)
                            changed = True
        self.reached = reached
        return ops

    def cost(self, schema: Schema, sub: dict) -> int:
        if not self.use_costs:
            return 1
        total = 0.0
        for term in schema.cost:
            if term[0] == "value":
                total += term[1]
            else:
                key = (term[1], tuple(sub.get(t, t) for t in term[2]))
                if key not in self.numeric:
                    raise PlanningInputError(f"no initial value for cost function {_fact_name(*key)} "
                                             f"used by action {schema.name}", self.problem_file)
                total += self.numeric[key]
        if total < 0 or total != int(total):
            raise UnsupportedFeatureError(f"action {schema.name}: cost {total} is not a non-negative "
                                          f"integer", self.problem_file)
        return int(total)

    def build(self, name: str) -> Task:
        self.warn_if_untypable()
        ops = self.reachable_operators()
        static_index = self.by_predicate(a for a in self.atoms if a[0] not in self.fluent_preds)
        negated = set()  # fluent atoms that appear negated in a precondition or the goal
        ground_ops = []
        for (schema_name, args), (schema, sub) in sorted(ops.items()):
            pre_pos, pre_neg = [], []
            for lit in schema.pre:
                atom = (lit.predicate, tuple(sub.get(t, t) for t in lit.terms))
                if lit.predicate == "=" or lit.predicate not in self.fluent_preds:
                    continue  # checked during grounding
                if lit.positive:
                    pre_pos.append(atom)
                elif atom in self.reached:
                    pre_neg.append(atom)
            negated.update(pre_neg)
            eff = [(l.positive, (l.predicate, tuple(sub.get(t, t) for t in l.terms))) for l in schema.eff]
            ground_ops.append((_fact_name(schema_name, args), pre_pos, pre_neg, eff, self.cost(schema, sub)))

        goal_pos, goal_unreachable = [], False
        for lit in self.goal:
            atom = (lit.predicate, lit.terms)
            if lit.predicate == "=":
                goal_unreachable |= (atom[1][0] == atom[1][1]) != lit.positive
            elif lit.predicate not in self.fluent_preds:
                goal_unreachable |= (atom[1] in static_index.get(lit.predicate, ())) != lit.positive
            elif lit.positive:
                goal_pos.append(atom)
            elif atom in self.reached:
                negated.add(atom)
        goal_neg = [a for l in self.goal if not l.positive and l.predicate in self.fluent_preds
                    for a in [(l.predicate, l.terms)] if a in self.reached]

        fluent_atoms = sorted(self.reached - {a for a in self.reached if a[0] not in self.fluent_preds})
        facts = [_fact_name(*a) for a in fluent_atoms] + [_fact_name("not-" + a[0], a[1]) for a in sorted(negated)]
        unreachable = [a for a in goal_pos if a not in self.reached]
        facts += [_fact_name(*a) for a in unreachable]
        if goal_unreachable:
            facts.append("(unreachable-goal)")
        fid = {f: i for i, f in enumerate(facts)}
        pos = lambda a: fid[_fact_name(*a)]
        neg = lambda a: fid[_fact_name("not-" + a[0], a[1])]

        operators = []
        for op_name, pre_pos, pre_neg, eff, cost in ground_ops:
            add, delete = [], []
            for positive, atom in eff:
                if atom not in self.reached:
                    continue  # deleting a never-true atom is a no-op
                (add if positive else delete).append(pos(atom))
                if atom in negated:
                    (delete if positive else add).append(neg(atom))
            operators.append((op_name, [pos(a) for a in pre_pos] + [neg(a) for a in pre_neg], add, delete, cost))

        init = [pos(a) for a in self.atoms if a[0] in self.fluent_preds]
        init += [neg(a) for a in negated if a not in self.atoms]
        goal = [pos(a) for a in goal_pos] + [neg(a) for a in goal_neg]
        if goal_unreachable:
            goal.append(fid["(unreachable-goal)"])
        return Task.build(name, facts, operators, init, goal)


def ground(domain, problem, domain_file: str = "<domain>", problem_file: str = "<problem>") -> Task:
    """Ground a parsed `pddl` Domain and Problem to a STRIPS Task."""
    return _Grounder(domain, problem, domain_file, problem_file).build(str(problem.name))
