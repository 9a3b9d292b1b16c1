"""This project's planner as a unified-planning (UP) oneshot planning engine.

Register and use it::

    from unified_planning.shortcuts import *
    get_environment().factory.add_engine("tamp", "planner.up_engine", "TampPlanner")
    with OneshotPlanner(name="tamp", params={"search": "astar", "heuristic": "lmcut"}) as planner:
        result = planner.solve(problem, timeout=10)

Contract
--------
* Parameters (``params`` of UP's factory, i.e. constructor keywords):
  ``search`` (one of ``planner.search.ALGORITHMS``, default ``"astar"``),
  ``heuristic`` (a name in ``planner.heuristics.HEURISTICS``, default ``"lmcut"``),
  ``weight`` (> 0, the weight of h for ``wastar``; default 2, as ``tamp plan``),
  ``memory_limit`` (MB of resident memory at which the search stops; default none),
  ``heuristic_options`` (a dict passed to ``make_heuristic``, e.g.
  ``{"model": path}`` for ``hgn``). Unknown names raise ``UPUsageError``, bad
  values ``UPValueError``; both name the accepted choices.
* Supported problems (``supported_kind``): action-based STRIPS with flat or
  hierarchical typing, negative conditions, equality, and action costs that are
  non-negative integers or static fluents (the ``MinimizeActionCosts`` or
  ``MinimizeSequentialPlanLength`` metric). Anything else is refused: an engine
  made by ``OneshotPlanner(name=...)`` returns ``UNSUPPORTED_PROBLEM``; one with
  ``error_on_failed_checks`` (the default when built directly) raises UP's
  ``UPUsageError``.
* ``solve(problem, timeout=...)``: the time limit covers writing, grounding and
  search together. Status: ``SOLVED_OPTIMALLY`` for ``astar`` with an
  admissible heuristic (``planner.heuristics.ADMISSIBLE``), optimal in action
  cost (= plan length without costs); ``SOLVED_SATISFICING`` otherwise;
  ``UNSOLVABLE_PROVEN`` when the search exhausts the reachable states;
  ``TIMEOUT``; ``MEMOUT``. The plan is a ``SequentialPlan`` of the problem's own
  actions and objects; ``metrics`` holds the search statistics and ``plan_cost``,
  ``log_messages`` the statistics block (Fast Downward's wording), which is also
  written to ``output_stream`` if one is given. The UP ``heuristic`` callback is
  ignored (with a warning). Errors of the chosen heuristic itself (e.g. a missing
  ``hgn`` checkpoint) propagate.

How it works: UP's ``PDDLWriter`` writes the problem to a temporary folder,
``planner.pddl.load_task`` grounds it, ``planner.search.search`` solves it, and
each operator name of the plan, ``"(action obj ...)"`` in the writer's PDDL
names, is mapped back to UP items with ``PDDLWriter.get_item_named`` (the writer lowercases
and, where needed, renames; ``load_task`` lowercases too, so the names agree). The domain
text gets ``(and)`` for an empty precondition or effect, which the `pddl` 0.5.1 parser
cannot do without (see `_domain_text`).
"""
from __future__ import annotations

import math
import os
import tempfile
import time
import warnings
from typing import IO, Callable, Optional

import unified_planning as up
from unified_planning.engines import Engine, PlanGenerationResult, PlanGenerationResultStatus
from unified_planning.engines.mixins.oneshot_planner import OneshotPlannerMixin, OptimalityGuarantee
from unified_planning.engines.results import LogLevel, LogMessage
from unified_planning.exceptions import UPUsageError, UPValueError
from unified_planning.io import PDDLWriter
from unified_planning.model import ProblemKind
from unified_planning.plans import ActionInstance, SequentialPlan

from planner.errors import PlanningInputError, UnsupportedFeatureError
from planner.heuristics import ADMISSIBLE, HEURISTICS, make_heuristic
from planner.pddl import load_task
from planner.search import ALGORITHMS, SearchResult, search

Status = PlanGenerationResultStatus
_STATUS = {"unsolvable": Status.UNSOLVABLE_PROVEN, "timeout": Status.TIMEOUT, "memory": Status.MEMOUT}


class TampPlanner(Engine, OneshotPlannerMixin):
    """Best-first search (A*, weighted A*, GBFS) with this project's heuristics; see the module doc."""

    def __init__(self, search: str = "astar", heuristic: str = "lmcut", weight: float = 2.0,
                 memory_limit: Optional[float] = None, heuristic_options: Optional[dict] = None,
                 **unknown):
        Engine.__init__(self)
        OneshotPlannerMixin.__init__(self)
        if unknown:
            raise UPUsageError(f"{self.name}: unknown parameter(s) {', '.join(sorted(unknown))} (known: "
                               "search, heuristic, weight, memory_limit, heuristic_options)")
        if search not in ALGORITHMS:
            raise UPValueError(f"{self.name}: unknown search '{search}' (choose from {', '.join(ALGORITHMS)})")
        if heuristic not in HEURISTICS:
            raise UPValueError(f"{self.name}: unknown heuristic '{heuristic}' "
                               f"(choose from {', '.join(sorted(HEURISTICS))})")
        self.search, self.heuristic = search, heuristic
        self.weight = _positive("weight", weight)
        self.memory_limit = None if memory_limit is None else _positive("memory_limit", memory_limit)
        if heuristic_options is not None and not isinstance(heuristic_options, dict):
            raise UPValueError(f"{self.name}: heuristic_options must be a dict, got {heuristic_options!r}")
        self.heuristic_options = dict(heuristic_options or {})

    @property
    def name(self) -> str:
        return "tamp"

    @property
    def optimal(self) -> bool:
        """Whether a plan found with this configuration is optimal."""
        return self.search == "astar" and self.heuristic in ADMISSIBLE

    @staticmethod
    def supported_kind() -> ProblemKind:
        kind = ProblemKind(version=2)
        kind.set_problem_class("ACTION_BASED")
        kind.set_typing("FLAT_TYPING")
        kind.set_typing("HIERARCHICAL_TYPING")
        kind.set_conditions_kind("NEGATIVE_CONDITIONS")
        kind.set_conditions_kind("EQUALITIES")
        kind.set_quality_metrics("ACTIONS_COST")
        kind.set_quality_metrics("PLAN_LENGTH")
        kind.set_actions_cost_kind("INT_NUMBERS_IN_ACTIONS_COST")
        kind.set_actions_cost_kind("STATIC_FLUENTS_IN_ACTIONS_COST")
        return kind

    @staticmethod
    def supports(problem_kind: ProblemKind) -> bool:
        return problem_kind <= TampPlanner.supported_kind()

    @staticmethod
    def satisfies(optimality_guarantee: OptimalityGuarantee) -> bool:
        """True for both guarantees: the default configuration (astar + lmcut) is optimal."""
        return optimality_guarantee in (OptimalityGuarantee.SATISFICING, OptimalityGuarantee.SOLVED_OPTIMALLY)

    def _solve(self, problem: "up.model.AbstractProblem",
               heuristic: Optional[Callable[["up.model.state.State"], Optional[float]]] = None,
               timeout: Optional[float] = None,
               output_stream: Optional[IO[str]] = None) -> PlanGenerationResult:
        t0 = time.perf_counter()
        if heuristic is not None:
            warnings.warn(f"{self.name} ignores the given UP heuristic; it uses its own ('{self.heuristic}')")
        if not self.skip_checks and not self.supports(problem.kind):
            return self._result(Status.UNSUPPORTED_PROBLEM, log=f"{self.name} does not support this problem kind")
        writer = PDDLWriter(problem, empty_preconditions=True)
        try:
            with tempfile.TemporaryDirectory(prefix="tamp-up-") as tmp:
                domain, instance = os.path.join(tmp, "domain.pddl"), os.path.join(tmp, "problem.pddl")
                with open(domain, "w") as f:
                    f.write(_domain_text(writer))
                writer.write_problem(instance)
                task = load_task(domain, instance)
        except UnsupportedFeatureError as e:
            return self._result(Status.UNSUPPORTED_PROBLEM, log=str(e))
        except PlanningInputError as e:  # the writer's PDDL should always parse
            return self._result(Status.INTERNAL_ERROR, log=str(e))
        if timeout is not None and time.perf_counter() - t0 > timeout:
            return self._result(Status.TIMEOUT, log="time limit reached while grounding")
        evaluator = make_heuristic(self.heuristic, task, **self.heuristic_options)
        res = search(task, evaluator, self.search, weight=self.weight, time_limit=timeout,
                     memory_limit_mb=self.memory_limit, heuristic_name=self.heuristic, start_time=t0)
        if output_stream is not None:
            output_stream.write("".join(line + "\n" for line in res.plan + res.fd_lines()))
        plan = SequentialPlan([_action_instance(op, writer) for op in res.plan]) if res.solved else None
        if res.solved:
            status = Status.SOLVED_OPTIMALLY if self.optimal else Status.SOLVED_SATISFICING
        else:
            status = _STATUS[res.status]
        return self._result(status, plan, res)

    def _result(self, status, plan=None, res: Optional[SearchResult] = None, log: Optional[str] = None):
        metrics, logs = None, []
        if res is not None:
            metrics = {k: str(getattr(res, k)) for k in ("expanded", "evaluated", "generated", "plan_cost")}
            metrics["engine_internal_time"] = str(res.total_time)
            logs.append(LogMessage(LogLevel.INFO, "\n".join(res.fd_lines())))
        if log is not None:
            logs.append(LogMessage(LogLevel.INFO if status == Status.TIMEOUT else LogLevel.ERROR, log))
        return PlanGenerationResult(status, plan, self.name, metrics=metrics, log_messages=logs)


def _positive(what: str, value) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if not number > 0:
        raise UPValueError(f"tamp: {what} must be a number > 0, got {value!r}")
    return number


def _domain_text(writer: PDDLWriter) -> str:
    """The writer's domain, readable by the `pddl` 0.5.1 parser behind `load_task`, which fails
    on an action without :precondition or :effect: both are written as ``(and)``. The writer
    (with empty_preconditions) puts each action's precondition on one line, then its effect line;
    an action without effects closes on its precondition line."""
    lines = writer.get_domain().replace(":precondition ()", ":precondition (and)").split("\n")
    for i, line in enumerate(lines):
        if line.startswith("  :precondition ") and not lines[i + 1].startswith("  :effect "):
            lines[i] = line[:-1] + "\n  :effect (and))"
    return "\n".join(lines)


def _action_instance(op_name: str, writer: PDDLWriter) -> ActionInstance:
    """``"(stack b1 b2)"`` (PDDL names as written by `writer`) -> the UP action applied to UP objects."""
    action, *objects = op_name.strip("()").split()
    return ActionInstance(writer.get_item_named(action), tuple(writer.get_item_named(o) for o in objects))
