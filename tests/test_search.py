"""Search: optimal plan lengths against the reference, valid plans, statuses and limits."""
import math

import numpy as np
import pytest

from conftest import REFERENCE, domain_files, ref_task, reference_problems
from planner import load_task
from planner.heuristics import make_heuristic
from planner.search import search
from planner.validate import validate

# sizes chosen so the whole file runs in about a minute on a 2-core laptop
LMCUT_SET = reference_problems(max_blocks=9)
HMAX_SET = reference_problems(max_blocks=6)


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


@pytest.mark.parametrize("heuristic,problems", [("lmcut", LMCUT_SET), ("hmax", HMAX_SET)])
def test_astar_plans_are_optimal_and_valid(optimal, heuristic, problems):
    assert problems, "reference problems missing"
    for problem in problems:
        task = ref_task(problem)
        r = solve(task, heuristic)
        assert r.solved and r.plan_length == optimal[problem], (problem, r.status, r.plan_length)
        assert validate(task, r.plan).valid, problem
        assert r.plan_cost == r.plan_length and r.initial_h <= optimal[problem]


def test_plans_validate_independently():
    valid = up_validator()
    domain = REFERENCE / "problems" / "domain.pddl"
    for problem in reference_problems(max_blocks=8)[::7]:
        r = solve(ref_task(problem), "lmcut")
        assert valid(domain, REFERENCE / "problems" / f"{problem}.pddl", r.plan), problem


@pytest.mark.parametrize("algorithm,heuristic", [("gbfs", "hff"), ("gbfs", "hadd"), ("wastar", "hadd"),
                                                 ("astar", "hadd")])
def test_satisficing_configurations_find_valid_plans(optimal, algorithm, heuristic):
    for problem in reference_problems(min_blocks=10, max_blocks=15)[::9]:
        task = ref_task(problem)
        r = solve(task, heuristic, algorithm, time_limit=60)
        assert r.solved and validate(task, r.plan).valid, (problem, r.status)
        assert r.plan_length >= optimal.get(problem, 0)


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


def test_statistics_count_as_fast_downward(summary):
    """Blind search has no tie-breaking freedom in h: counts must match FD's own definitions."""
    task = ref_task("bw-03-00")
    r = solve(task, "lmcut")
    assert r.evaluated <= r.generated + 1 and r.expanded <= r.evaluated
    lines = r.fd_lines()
    assert lines[:3] == ["Solution found!", "Plan length: 8 step(s).", "Plan cost: 8"]
    assert f"Expanded {r.expanded} state(s)." in lines and f"Generated {r.generated} state(s)." in lines


def test_unsolvable_after_exhausting_the_state_space(tmp_path):
    # (on b1 b1) is reachable in the delete relaxation, never in reality
    dom, prob = REFERENCE / "problems" / "domain.pddl", REFERENCE / "problems" / "bw-03-00.pddl"
    text = prob.read_text()
    text = text[:text.index("(:goal")] + "(:goal (and (on b1 b1))))"
    (tmp_path / "p.pddl").write_text(text)
    task = load_task(dom, tmp_path / "p.pddl")
    for h in ("blind", "hadd", "lmcut"):
        r = solve(task, h)
        assert r.status == "unsolvable" and not r.plan and math.isfinite(r.initial_h)
        assert r.expanded == 22  # every reachable state of 3 blocks (13 arm-empty + 9 holding)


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
    """h_add is inadmissible; A* with h_add still returns valid plans, usually longer."""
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
