"""The planner as a unified-planning engine (planner/up_engine.py), driven through UP's own API."""
import random
import threading
import time

import pytest

up = pytest.importorskip("unified_planning")
from unified_planning.engines import PlanGenerationResultStatus as Status  # noqa: E402
from unified_planning.exceptions import UPUsageError, UPValueError  # noqa: E402
from unified_planning.io import PDDLReader  # noqa: E402
from unified_planning.shortcuts import (BoolType, Equals, Fluent, InstantaneousAction, IntType,  # noqa: E402
                                        MinimizeActionCosts, Not, Object, OneshotPlanner, PlanValidator,
                                        Problem, UserType, get_environment)

from domains import BLOCKSWORLD_DOMAIN, DEFAULT_SCENE_PROBLEM  # noqa: E402
from domains.blocksworld.generator import random_state  # noqa: E402
from domains.blocksworld.state import problem_pddl  # noqa: E402
from planner.up_engine import TampPlanner  # noqa: E402

OPTIMAL = {"search": "astar", "heuristic": "lmcut"}


@pytest.fixture(scope="module", autouse=True)
def tamp_engine():
    env = get_environment()
    env.credits_stream = None  # UP prints engine credits on every OneshotPlanner/PlanValidator otherwise
    if "tamp" not in env.factory.engines:
        env.factory.add_engine("tamp", "planner.up_engine", "TampPlanner")


def solve(problem, params=OPTIMAL, **kwargs):
    with OneshotPlanner(name="tamp", params=params) as planner:
        return planner.solve(problem, **kwargs)


def assert_valid(problem, plan):
    with PlanValidator(problem_kind=problem.kind, plan_kind=plan.kind) as validator:
        assert validator.validate(problem, plan).status.name == "VALID"


def sussman(extra_goal=None):
    """BlocksWorld with a negative precondition (no hand-empty fluent) and equality; the
    Sussman anomaly, C on A, goal A on B on C, needs 6 actions."""
    Block = UserType("Block")
    on, on_table = Fluent("on", BoolType(), x=Block, y=Block), Fluent("on_table", BoolType(), x=Block)
    clear, holding = Fluent("clear", BoolType(), x=Block), Fluent("holding", BoolType(), x=Block)
    hand_full = Fluent("Hand_Full")  # mixed case: the PDDL writer renames it, the plan must map back
    pick = InstantaneousAction("pick-up", x=Block)
    pick.add_precondition(clear(pick.x)), pick.add_precondition(on_table(pick.x))
    pick.add_precondition(Not(hand_full))
    for f, v in ((on_table(pick.x), False), (clear(pick.x), False), (holding(pick.x), True), (hand_full, True)):
        pick.add_effect(f, v)
    put = InstantaneousAction("put-down", x=Block)
    put.add_precondition(holding(put.x))
    for f, v in ((holding(put.x), False), (clear(put.x), True), (on_table(put.x), True), (hand_full, False)):
        put.add_effect(f, v)
    stack = InstantaneousAction("stack", x=Block, y=Block)
    stack.add_precondition(holding(stack.x)), stack.add_precondition(clear(stack.y))
    stack.add_precondition(Not(Equals(stack.x, stack.y)))
    for f, v in ((holding(stack.x), False), (clear(stack.y), False), (clear(stack.x), True),
                 (on(stack.x, stack.y), True), (hand_full, False)):
        stack.add_effect(f, v)
    unstack = InstantaneousAction("unstack", x=Block, y=Block)
    unstack.add_precondition(on(unstack.x, unstack.y)), unstack.add_precondition(clear(unstack.x))
    unstack.add_precondition(Not(hand_full))
    for f, v in ((on(unstack.x, unstack.y), False), (clear(unstack.x), False), (clear(unstack.y), True),
                 (holding(unstack.x), True), (hand_full, True)):
        unstack.add_effect(f, v)

    problem = Problem("sussman")
    for f in (on, on_table, clear, holding, hand_full):
        problem.add_fluent(f, default_initial_value=False)
    problem.add_actions([pick, put, stack, unstack])
    a, b, c = (Object(n, Block) for n in ("A", "B", "C"))
    problem.add_objects([a, b, c])
    for f in (on_table(a), on_table(b), on(c, a), clear(c), clear(b)):
        problem.set_initial_value(f, True)
    problem.add_goal(on(a, b)), problem.add_goal(on(b, c))
    if extra_goal is not None:
        problem.add_goal(extra_goal(on, a))
    return problem


def test_api_problem_solved_optimally_and_valid():
    problem = sussman()
    result = solve(problem, timeout=20)
    assert result.status == Status.SOLVED_OPTIMALLY
    assert len(result.plan.actions) == 6
    assert all(ai.action in problem.actions for ai in result.plan.actions)
    assert result.plan.actions[0].action.name == "unstack"
    assert [str(p) for p in result.plan.actions[0].actual_parameters] == ["C", "A"]
    assert_valid(problem, result.plan)
    assert int(result.metrics["plan_cost"]) == 6


def test_satisficing_search_reports_satisficing():
    problem = sussman()
    result = solve(problem, {"search": "gbfs", "heuristic": "hff"}, timeout=20)
    assert result.status == Status.SOLVED_SATISFICING
    assert_valid(problem, result.plan)


def test_bundled_pddl_matches_own_planner():
    from planner import load_task
    from planner.heuristics import make_heuristic
    from planner.search import search
    task = load_task(BLOCKSWORLD_DOMAIN, DEFAULT_SCENE_PROBLEM)
    own = search(task, make_heuristic("lmcut", task), "astar", heuristic_name="lmcut")
    assert own.solved and own.plan_length == 8

    problem = PDDLReader().parse_problem(str(BLOCKSWORLD_DOMAIN), str(DEFAULT_SCENE_PROBLEM))
    result = solve(problem, timeout=20)
    assert result.status == Status.SOLVED_OPTIMALLY
    assert len(result.plan.actions) == own.plan_length
    assert_valid(problem, result.plan)
    assert [f"({ai.action.name} {' '.join(str(p) for p in ai.actual_parameters)})"
            for ai in result.plan.actions] == own.plan  # same tie-breaking, same names


def test_static_action_costs_are_minimised():
    """a->c costs 10 directly, 6 via b: the optimal plan takes the detour."""
    Loc = UserType("Loc")
    at, dist = Fluent("at", BoolType(), l=Loc), Fluent("dist", IntType(), a=Loc, b=Loc)
    move = InstantaneousAction("move", a=Loc, b=Loc)
    move.add_precondition(at(move.a)), move.add_precondition(Not(Equals(move.a, move.b)))
    move.add_effect(at(move.a), False), move.add_effect(at(move.b), True)
    problem = Problem("costs")
    problem.add_fluent(at, default_initial_value=False), problem.add_fluent(dist, default_initial_value=50)
    problem.add_action(move)
    a, b, c = (Object(n, Loc) for n in "abc")
    problem.add_objects([a, b, c])
    problem.set_initial_value(at(a), True)
    for x, y, d in ((a, b, 5), (b, c, 1), (a, c, 10)):
        problem.set_initial_value(dist(x, y), d)
    problem.add_goal(at(c))
    problem.add_quality_metric(MinimizeActionCosts({move: dist(move.a, move.b)}))
    result = solve(problem, timeout=20)
    assert result.status == Status.SOLVED_OPTIMALLY
    assert [str(ai) for ai in result.plan.actions] == ["move(a, b)", "move(b, c)"]
    assert result.metrics["plan_cost"] == "6"
    assert_valid(problem, result.plan)


def test_actions_without_precondition_or_effect():
    """The PDDL writer omits an empty :precondition / :effect, which the `pddl` parser rejects."""
    f, g = Fluent("f"), Fluent("g")
    make_f, use_f, idle = InstantaneousAction("make_f"), InstantaneousAction("use_f"), InstantaneousAction("idle")
    make_f.add_effect(f, True)
    use_f.add_precondition(f), use_f.add_effect(g, True)
    idle.add_precondition(Not(g))
    problem = Problem("empty-parts")
    problem.add_fluent(f, default_initial_value=False), problem.add_fluent(g, default_initial_value=False)
    problem.add_actions([make_f, use_f, idle])
    problem.add_goal(g)
    result = solve(problem, timeout=20)
    assert result.status == Status.SOLVED_OPTIMALLY
    assert [ai.action.name for ai in result.plan.actions] == ["make_f", "use_f"]


def test_unsolvable_is_proven():
    problem = sussman(extra_goal=lambda on, a: on(a, a))  # stack needs x != y
    result = solve(problem, timeout=20)
    assert result.status == Status.UNSOLVABLE_PROVEN
    assert result.plan is None


def unsupported_problems():
    x, y, n = Fluent("x"), Fluent("y"), Fluent("n", IntType())
    conditional = InstantaneousAction("cond")
    conditional.add_effect(y, True, condition=x)
    numeric = InstantaneousAction("inc")
    numeric.add_increase_effect(n, 1)
    out = []
    for action, goal in ((conditional, y), (numeric, Equals(n, 2))):
        problem = Problem(f"unsupported-{action.name}")
        for f in (x, y):
            problem.add_fluent(f, default_initial_value=False)
        if action is numeric:
            problem.add_fluent(n, default_initial_value=0)
        problem.add_action(action)
        problem.add_goal(goal)
        out.append(problem)
    return out


@pytest.mark.parametrize("problem", unsupported_problems(), ids=["conditional-effect", "numeric-fluent"])
def test_unsupported_problem_is_refused(problem):
    assert not TampPlanner.supports(problem.kind)
    assert TampPlanner.supports(sussman().kind)
    with OneshotPlanner(name="tamp", params=OPTIMAL) as planner:  # a named engine only warns on the check ...
        with pytest.warns(UserWarning, match="cannot establish whether tamp can solve"):
            result = planner.solve(problem, timeout=5)
    assert result.status == Status.UNSUPPORTED_PROBLEM  # ... and then refuses
    assert result.plan is None
    with pytest.raises(UPUsageError, match="cannot establish whether tamp"):
        TampPlanner().solve(problem)  # the check's default: an error


def test_timeout(tmp_path):
    rng = random.Random(7)
    blocks = [f"b{i}" for i in range(1, 15)]
    (tmp_path / "p.pddl").write_text(problem_pddl("bw-14", random_state(blocks, rng), random_state(blocks, rng)))
    problem = PDDLReader().parse_problem(str(BLOCKSWORLD_DOMAIN), str(tmp_path / "p.pddl"))
    out = {}

    def run():
        t0 = time.perf_counter()
        out["result"] = solve(problem, {"search": "astar", "heuristic": "hmax"}, timeout=0.5)
        out["elapsed"] = time.perf_counter() - t0

    worker = threading.Thread(target=run, daemon=True)  # a search that ignores the limit fails, not hangs
    worker.start()
    worker.join(10)
    assert not worker.is_alive(), "the time limit was not honoured"
    result, elapsed = out["result"], out["elapsed"]
    assert result.status == Status.TIMEOUT
    assert result.plan is None
    assert 0.5 <= elapsed < 3.0
    assert float(result.metrics["engine_internal_time"]) >= 0.5


@pytest.mark.parametrize("params, error, words", [
    ({"heuristic": "nonsense"}, UPValueError, ["unknown heuristic 'nonsense'", "lmcut"]),
    ({"search": "dfs"}, UPValueError, ["unknown search 'dfs'", "astar, wastar, gbfs"]),
    ({"search": "wastar", "weight": "-1"}, UPValueError, ["weight must be a number > 0"]),
    ({"heuristics": "lmcut"}, UPUsageError, ["unknown parameter(s) heuristics", "heuristic,"]),
])
def test_bad_params_raise_clear_errors(params, error, words):
    with pytest.raises(error) as info:
        OneshotPlanner(name="tamp", params=params)
    for w in words:
        assert w in str(info.value)


def test_string_params_accepted():
    engine = TampPlanner(search="wastar", heuristic="hff", weight="3", memory_limit="4096")
    assert (engine.weight, engine.memory_limit, engine.optimal) == (3.0, 4096.0, False)
    assert TampPlanner().optimal and TampPlanner(heuristic="blind").optimal
