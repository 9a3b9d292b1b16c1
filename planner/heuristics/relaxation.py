"""Delete-relaxation heuristics h_max, h_add and h_FF over one shared exploration kernel."""
from __future__ import annotations

import numpy as np
from numba import njit

from planner.heuristics._kernels import INF, explore, has_fact
from planner.task import Task


def preconditions_of(task_pre_ptr, task_pre_idx, n_facts):
    """Inverse CSR: for each fact, the operators that have it as a precondition."""
    n_ops = len(task_pre_ptr) - 1
    ops = np.repeat(np.arange(n_ops, dtype=np.int64), np.diff(task_pre_ptr))
    order = np.argsort(task_pre_idx, kind="stable")
    ptr = np.zeros(n_facts + 1, dtype=np.int64)
    np.add.at(ptr, task_pre_idx + 1, 1)
    return np.cumsum(ptr), ops[order]


@njit(cache=True)
def _evaluate(states, n_facts, pre_ptr, pre_idx, add_ptr, add_idx, pre_of_ptr, pre_of_idx, cost,
              goal, is_goal, mode):
    """mode 0: h_max, 1: h_add, 2: h_FF (relaxed plan from h_add best supporters)."""
    n_ops = cost.shape[0]
    fact_cost = np.empty(n_facts, np.int64)
    op_value = np.empty(n_ops, np.int64)
    supporter = np.empty(n_ops, np.int64)
    achiever = np.empty(n_facts, np.int64)
    cap = n_facts + add_idx.shape[0] + 1
    heap_keys = np.empty(cap, np.int64)
    heap_vals = np.empty(cap, np.int64)
    marked = np.zeros(n_ops, np.bool_)
    stack = np.empty(n_facts + 1, np.int64)
    seen = np.zeros(n_facts, np.bool_)
    out = np.empty(states.shape[0], np.float64)
    for s in range(states.shape[0]):
        state = states[s]
        explore(state, n_facts, pre_ptr, pre_idx, add_ptr, add_idx, pre_of_ptr, pre_of_idx, cost,
                is_goal, goal.shape[0], mode != 0, fact_cost, op_value, supporter, achiever,
                heap_keys, heap_vals)
        h = 0
        dead = False
        for g in goal:
            if fact_cost[g] >= INF:
                dead = True
                break
            if mode == 0:
                h = max(h, fact_cost[g])
            else:
                h += fact_cost[g]
        if dead:
            out[s] = np.inf
            continue
        if mode == 2:
            h = 0
            marked[:] = False
            seen[:] = False
            top = 0
            for g in goal:
                if not seen[g]:
                    seen[g] = True
                    stack[top] = g
                    top += 1
            while top > 0:
                top -= 1
                f = stack[top]
                o = achiever[f]
                if o < 0 or has_fact(state, f) or marked[o]:
                    continue
                marked[o] = True
                h += cost[o]
                for k in range(pre_ptr[o], pre_ptr[o + 1]):
                    p = pre_idx[k]
                    if not seen[p]:
                        seen[p] = True
                        stack[top] = p
                        top += 1
        out[s] = h
    return out


class RelaxationHeuristic:
    """Evaluator of h_max (mode 0), h_add (1) or h_FF (2) for one task."""

    mode = 0

    def __init__(self, task: Task):
        self.task = task
        self.pre_of = preconditions_of(task.pre_ptr, task.pre_idx, task.n_facts)
        self.is_goal = np.zeros(task.n_facts, dtype=np.bool_)
        self.is_goal[task.goal] = True

    def __call__(self, states: np.ndarray) -> np.ndarray:
        t = self.task
        return _evaluate(np.atleast_2d(states), t.n_facts, t.pre_ptr, t.pre_idx, t.add_ptr, t.add_idx,
                         self.pre_of[0], self.pre_of[1], t.cost, t.goal, self.is_goal, self.mode)


class HMax(RelaxationHeuristic):
    """h_max (Bonet & Geffner 2001): admissible."""
    mode = 0


class HAdd(RelaxationHeuristic):
    """h_add (Bonet & Geffner 2001): inadmissible, informative."""
    mode = 1


class HFF(RelaxationHeuristic):
    """h_FF (Hoffmann & Nebel 2001): cost of a relaxed plan from h_add best supporters."""
    mode = 2
