"""Search: optimal plan lengths against the reference, valid plans, statuses, statistics and limits."""
import importlib
import math
import re

import numpy as np
import pytest

from conftest import (domain_files, full_reference, full_reference_problems, ref_problem, ref_task,
                      reference, subset_problems)
from planner import load_task
from planner.heuristics import make_heuristic
from planner.search import search
from planner.task import Task
from planner.validate import validate

SEARCH = importlib.import_module("planner.search")  # the module, whose kernels f_layers observes


def solve(task, heuristic="lmcut", algorithm="astar", **kw):
    return search(task, make_heuristic(heuristic, task), algorithm, heuristic_name=heuristic, **kw)


def up_validator():
    """unified-planning's PDDL validator, independent of our grounding."""
    up = pytest.importorskip("unified_planning.shortcuts")
    from unified_planning.io import PDDLReader
    from unified_planning.plans import ActionInstance, SequentialPlan
    up.get_environment().credits_stream = None

    def valid(domain, problem, plan):
        prob = PDDLReader().parse_problem(str(domain), str(problem))
        acts = {a.name.lower(): a for a in prob.actions}
        objs = {o.name.lower(): o for o in prob.all_objects}
        steps = [ActionInstance(acts[n], [objs[a] for a in args])
                 for n, *args in (s.strip("()").split() for s in plan)]
        with up.PlanValidator(problem_kind=prob.kind) as v:
            return v.validate(prob, SequentialPlan(steps)).status.name == "VALID"
    return valid


def check_optimal_and_valid(optimal, heuristic, problems):
    assert problems, "reference problems missing"
    for problem in problems:
        task = ref_task(problem)
        r = solve(task, heuristic)
        assert r.solved and r.plan_length == optimal[problem], (problem, r.status, r.plan_length)
        assert validate(task, r.plan).valid, problem
        assert r.plan_cost == r.plan_length and r.initial_h <= optimal[problem]


@pytest.mark.parametrize("heuristic,max_blocks", [("lmcut", 9), ("hmax", 6)])
def test_astar_plans_are_optimal_and_valid(optimal, heuristic, max_blocks):
    check_optimal_and_valid(optimal, heuristic, subset_problems(max_blocks=max_blocks))


@pytest.mark.slow
@pytest.mark.parametrize("heuristic,max_blocks", [("lmcut", 9), ("hmax", 6)])
def test_astar_plans_are_optimal_and_valid_on_every_reference_problem(optimal, heuristic, max_blocks):
    full_reference()
    problems = full_reference_problems(max_blocks=max_blocks)
    assert len(problems) == 10 * (max_blocks - 2)
    check_optimal_and_valid(optimal, heuristic, problems)


def test_plans_validate_independently():
    valid = up_validator()
    problems = subset_problems(max_blocks=8)
    assert len(problems) >= 10
    for problem in problems:
        r = solve(ref_task(problem), "lmcut")
        assert valid(*ref_problem(problem), r.plan), problem


def check_satisficing(optimal, algorithm, heuristic, problems):
    assert problems, "reference problems missing"
    for problem in problems:
        task = ref_task(problem)
        r = solve(task, heuristic, algorithm, time_limit=60)
        assert r.solved and validate(task, r.plan).valid, (problem, r.status)
        # f-layers are A*'s: the other searches report no "until last jump" counts, as Fast Downward's
        assert (r.expanded_until_last_jump is None) == (algorithm != "astar"), (problem, algorithm)
        assert any("until last jump" in line for line in r.fd_lines()) == (algorithm == "astar")
        assert r.plan_length >= optimal.get(problem, 0)


SATISFICING = [("gbfs", "hff"), ("gbfs", "hadd"), ("wastar", "hadd"), ("astar", "hadd")]


@pytest.mark.parametrize("algorithm,heuristic", SATISFICING)
def test_satisficing_configurations_find_valid_plans(optimal, algorithm, heuristic):
    check_satisficing(optimal, algorithm, heuristic, subset_problems(min_blocks=10))


@pytest.mark.slow
@pytest.mark.parametrize("algorithm,heuristic", SATISFICING)
def test_satisficing_configurations_find_valid_plans_across_the_reference(optimal, algorithm, heuristic):
    full_reference()
    check_satisficing(optimal, algorithm, heuristic, full_reference_problems(min_blocks=10)[::9])


@pytest.mark.parametrize("domain,problem,cost", [("gripper", "p04", 11), ("gripper", "p06", 17),
                                                  ("logistics", "p01", 22), ("parking", "p01", 6)])
@pytest.mark.parametrize("heuristic", ["blind", "hmax", "lmcut"])
def test_optimal_costs_on_other_domains(domain, problem, cost, heuristic):
    """Optimal costs as found by the bundled Fast Downward's astar(lmcut())."""
    files = domain_files(domain, problem)
    task = load_task(*files)
    r = solve(task, heuristic)
    assert r.solved and r.plan_cost == cost
    assert validate(task, r.plan).valid and validate(task, r.plan).cost == cost
    assert up_validator()(*files, r.plan)


def f_layers(task, heuristic):
    """Solve with A* and list its f-layer jumps as Fast Downward prints them: (f, evaluated, expanded)
    when the first node of a new, higher f is popped, and (expanded, evaluated, generated) at the last
    jump ("... until last jump"). Observed through the search's own kernel and evaluator calls."""
    h = make_heuristic(heuristic, task)
    h_of, g_of, pops, seen = {}, {}, [], {"evaluated": 0, "generated": 0}
    cost = task.cost.tolist()
    is_goal, successors = SEARCH.is_goal_state, SEARCH.successors

    def evaluator(states):
        values = h(states)
        seen["evaluated"] += len(states)
        for s, v in zip(states, values.tolist()):
            h_of.setdefault(s.tobytes(), v)
        return values

    def goal_test(state, goal_mask):  # once per expansion, right after the pop
        pops.append((state.tobytes(), seen["evaluated"], seen["generated"]))
        return is_goal(state, goal_mask)

    def succ(state, pre, add, dele, out_ops, out_states):  # g as the search relaxes it
        n = successors(state, pre, add, dele, out_ops, out_states)
        seen["generated"] += n
        g = g_of.get(state.tobytes(), 0)
        for i in range(n):
            key = out_states[i].tobytes()
            g_of[key] = min(g_of.get(key, math.inf), g + cost[out_ops[i]])
        return n

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(SEARCH, "is_goal_state", goal_test)
        mp.setattr(SEARCH, "successors", succ)
        r = search(task, evaluator, "astar", heuristic_name=heuristic)
    pops = pops[len(pops) - r.expanded:]  # calls before the first pop warm the kernels up
    g_of[pops[0][0]] = 0
    jumps, last = [], (None, None, None)
    for k, (key, evaluated, generated) in enumerate(pops):
        f = g_of[key] + h_of[key]
        if not jumps or f > jumps[-1][0]:
            jumps.append((int(f), evaluated, k))
            last = (k, evaluated, generated - pops[0][2])
    assert seen["evaluated"] == r.evaluated and seen["generated"] - pops[0][2] == r.generated
    return r, jumps, last


def fd_f_layers(log_text):
    jumps = [tuple(map(int, m)) for m in re.findall(r"\] f = (\d+), (\d+) evaluated, (\d+) expanded", log_text)]
    until = dict(re.findall(r"\] (\w+) until last jump: (\d+) state", log_text))
    return jumps, tuple(int(until[k]) for k in ("Expanded", "Evaluated", "Generated"))


# The bundled Fast Downward's astar(blind()) on bw-05-00 (`f = ...` lines and "... until last jump").
FD_BLIND_BW_05_00 = ([(1, 1, 0), (2, 4, 1), (3, 11, 4), (4, 22, 11), (5, 46, 22), (6, 83, 46), (7, 164, 83),
                      (8, 274, 164), (9, 440, 274), (10, 574, 440)], (440, 574, 1246))


@pytest.mark.parametrize("problem", ["bw-05-00", "bw-06-01"])
def test_statistics_count_as_fast_downward(problem):
    """A* with h^max against Scorpion's astar(hmax()) log, and with blind against the bundled Fast
    Downward's astar(blind()). Both heuristics are consistent and have one value per state (ours equal
    FD's), and both open lists order by f, then h, then first in first out, so every node of f below
    the optimal cost is expanded in either planner: the counts at each f-layer jump, and the expanded,
    evaluated and generated counts "until last jump", must be equal exactly. (The final totals also
    depend on the order of successors inside the last layer, which differs from FD's.)"""
    task = ref_task(problem)
    r, jumps, last = f_layers(task, "hmax")
    log = (reference() / "scorpion" / "logs" / f"{problem}.astar-hmax.log").read_text()
    assert (jumps, last) == fd_f_layers(log)
    assert (r.expanded_until_last_jump, r.evaluated_until_last_jump, r.generated_until_last_jump) == last
    assert r.solved and r.reopened == 0 and r.dead_ends == 0
    assert r.evaluated <= r.generated + 1 and r.expanded <= r.evaluated
    lines = r.fd_lines()
    assert lines[:3] == ["Solution found!", f"Plan length: {r.plan_length} step(s).", f"Plan cost: {r.plan_cost}"]
    for stat in ("Expanded", "Evaluated", "Generated"):
        assert f"{stat} {getattr(r, stat.lower())} state(s)." in lines
        assert f"{stat} until last jump: {getattr(r, stat.lower() + '_until_last_jump')} state(s)." in lines
    if problem == "bw-05-00":
        assert r.plan_length == 10 and f_layers(task, "blind")[1:] == FD_BLIND_BW_05_00


@pytest.mark.slow
def test_f_layer_statistics_equal_fast_downward_on_every_small_reference_problem():
    ref = full_reference()
    problems = full_reference_problems(max_blocks=6)
    assert len(problems) == 40
    wrong = []
    for problem in problems:
        _, jumps, last = f_layers(ref_task(problem), "hmax")
        if (jumps, last) != fd_f_layers((ref / "scorpion" / "logs" / f"{problem}.astar-hmax.log").read_text()):
            wrong.append(problem)
    assert wrong == []


def test_unsolvable_after_exhausting_the_state_space(tmp_path):
    # (on b1 b1) is reachable in the delete relaxation, never in reality
    dom, prob = ref_problem("bw-03-00")
    text = prob.read_text()
    text = text[:text.index("(:goal")] + "(:goal (and (on b1 b1))))"
    (tmp_path / "p.pddl").write_text(text)
    task = load_task(dom, tmp_path / "p.pddl")
    for h in ("blind", "hadd", "lmcut"):
        r = solve(task, h)
        assert r.status == "unsolvable" and not r.plan and math.isfinite(r.initial_h)
        assert r.expanded == 22  # every reachable state of 3 blocks (13 arm-empty + 9 holding)
        # applicable operators summed over those states: arm empty, one per clear block (6 states
        # of one tower, 6 of two, 1 of three: 6 + 12 + 3); holding one block, put it down or stack
        # it on a clear block (per held block 2 + 2 + 3): 21 + 21
        assert r.evaluated == 22 and r.generated == 42 and r.reopened == 0


def test_unsolvable_in_the_relaxation_stops_at_once(tmp_path):
    dom, prob = domain_files("gripper", "p04")
    (tmp_path / "p.pddl").write_text(prob.read_text().replace("(AT BALL4 ROOMB)", "(AT LEFT ROOMB)"))
    r = solve(load_task(dom, tmp_path / "p.pddl"), "hmax")
    assert r.status == "unsolvable" and r.expanded == 0 and r.initial_h == math.inf


def test_timeout_keeps_partial_statistics():
    task = ref_task("bw-12-00")
    r = solve(task, "hmax", time_limit=0.5)
    assert r.status == "timeout" and not r.solved and r.plan == []
    assert r.expanded > 100 and r.generated > r.expanded and 0.4 < r.search_time < 1.5


def test_memory_limit_stops_the_search():
    r = solve(ref_task("bw-12-00"), "hmax", memory_limit_mb=1)
    assert r.status == "memory" and r.expanded == 0


def test_reopening_keeps_astar_optimal_with_an_inconsistent_heuristic():
    """An admissible, inconsistent h on a hand-built graph: A* first closes c by the dearer s-b-c
    (g 4), finds a cheaper way s-a-c (g 2) later, and must reopen c: the optimal s-a-c-g costs 6;
    without reopening the search ends on s-e-g, cost 7."""
    places = ["s", "a", "b", "c", "e", "g"]
    edges = [("s", "a", 1), ("s", "b", 2), ("a", "c", 1), ("b", "c", 2), ("c", "g", 4), ("s", "e", 1), ("e", "g", 6)]
    at = {p: i for i, p in enumerate(places)}
    task = Task.build("reopen", [f"(at {p})" for p in places],
                      [(f"(go {x} {y})", [at[x]], [at[y]], [at[x]], c) for x, y, c in edges],
                      init=[at["s"]], goal=[at["g"]])
    h_of = {"s": 0, "a": 5, "b": 0, "c": 0, "e": 6, "g": 0}  # a and e: exactly their distance to g
    value = {task.pack([at[p]]).tobytes(): v for p, v in h_of.items()}

    def evaluator(states):
        return np.array([value[s.tobytes()] for s in states], dtype=float)

    r = search(task, evaluator, "astar", heuristic_name="inconsistent")
    assert r.solved and r.plan == ["(go s a)", "(go a c)", "(go c g)"] and r.plan_cost == 6
    assert r.reopened == 1 and r.expanded == 6  # s, b, c, a, c again, g
    assert validate(task, r.plan).cost == 6
    # h_add on a reference problem is inadmissible: no optimality to check, but the plan must be valid
    task = ref_task("bw-08-00")
    r = solve(task, "hadd")
    assert r.solved and validate(task, r.plan).valid


def test_invalid_plan_reports_first_failing_step():
    task = ref_task("bw-05-00")
    r = solve(task, "lmcut")
    bad = list(r.plan)
    bad[2], bad[3] = bad[3], bad[2]
    report = validate(task, bad)
    assert not report.valid and report.failed_step == 3 and "not applicable" in report.reason
    short = validate(task, r.plan[:-1])
    assert not short.valid and short.failed_step == len(r.plan) and "goal not reached" in short.reason
    unknown = validate(task, ["(fly b1)"])
    assert not unknown.valid and unknown.failed_step == 1
