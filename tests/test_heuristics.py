"""Heuristic values: exact agreement with the reference logs, admissibility, batching, dead ends."""
import numpy as np
import pytest

from conftest import domain_files, ref_task, reference_problems
from planner import load_task
from planner.heuristics import make_heuristic
from planner.heuristics._kernels import successors

ALL = reference_problems()


def initial_h(task, name):
    return make_heuristic(name, task)(task.initial_state())[0]


@pytest.mark.parametrize("name,config", [("hmax", "astar-hmax"), ("hadd", "astar-hadd"), ("hff", "gbfs-ff")])
def test_initial_values_equal_fast_downward_on_every_reference_problem(summary, name, config):
    assert len(ALL) == 130
    wrong = []
    for problem in ALL:
        ref = int(summary[(problem, config)]["initial_h"])
        got = initial_h(ref_task(problem), name)
        if got != ref:
            wrong.append((problem, got, ref))
    assert wrong == []


def test_lmcut_is_between_hmax_and_optimal(summary, optimal):
    equal = 0
    for problem in ALL:
        task = ref_task(problem)
        lm, hm = initial_h(task, "lmcut"), initial_h(task, "hmax")
        assert hm <= lm <= optimal.get(problem, np.inf), problem
        equal += lm == int(summary[(problem, "astar-lmcut")]["initial_h"])
    assert equal >= 0.9 * len(ALL)  # supporter tie-breaking differs from FD in a few; 122/130 when written


def random_walk_states(task, n, seed=0, length=30):
    """States reached by random walks from the initial state."""
    rng = np.random.default_rng(seed)
    pre, add, dele = task.masks()
    ops = np.empty(task.n_ops, np.int64)
    succ = np.empty((task.n_ops, task.n_words), np.uint64)
    out = []
    for _ in range(n):
        state = task.initial_state()
        for _ in range(rng.integers(0, length)):
            k = successors(state, pre, add, dele, ops, succ)
            state = succ[rng.integers(k)].copy()
        out.append(state)
    return np.stack(out)


@pytest.mark.parametrize("name", ["blind", "hmax", "hadd", "hff", "lmcut"])
def test_batched_equals_one_at_a_time(name):
    task = ref_task("bw-09-03")
    states = random_walk_states(task, 40)
    h = make_heuristic(name, task)
    batched = h(states)
    single = np.array([h(s[None])[0] for s in states])
    assert batched.shape == (40,) and np.array_equal(batched, single)
    assert len(set(batched.tolist())) >= (1 if name == "blind" else 4)


def test_goal_state_has_value_zero_and_ordering_of_values():
    task = load_task(*domain_files("gripper", "p06"))
    goal = task.pack(list(task.goal) + [task.facts.index("(at-robby roomb)"),
                                        task.facts.index("(free left)"), task.facts.index("(free right)")])
    values = {n: make_heuristic(n, task) for n in ("hmax", "hadd", "hff", "lmcut")}
    for name, h in values.items():
        assert h(goal[None])[0] == 0, name
    states = random_walk_states(task, 30, seed=3)
    hmax, lmcut, hadd = (values[n](states) for n in ("hmax", "lmcut", "hadd"))
    assert np.all(hmax <= lmcut) and np.all(hmax <= hadd)


def test_known_values_with_action_costs():
    task = load_task(*domain_files("parking", "p01"))
    got = {n: initial_h(task, n) for n in ("blind", "hmax", "hadd", "hff", "lmcut")}
    # the bundled Fast Downward's "Initial heuristic value" lines on this problem
    assert got == {"blind": 1, "hmax": 4, "hadd": 7, "hff": 7, "lmcut": 4}


def test_dead_end_is_infinite(tmp_path):
    dom, prob = domain_files("gripper", "p04")
    text = prob.read_text().replace("(AT BALL4 ROOMB)", "(AT BALL4 ROOMB) (AT LEFT ROOMB)")
    (tmp_path / "p.pddl").write_text(text)
    task = load_task(dom, tmp_path / "p.pddl")  # a gripper is never at a room: unreachable goal
    for name in ("hmax", "hadd", "hff", "lmcut"):
        assert np.isinf(initial_h(task, name)), name
