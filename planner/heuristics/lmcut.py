"""LM-cut (Helmert & Domshlak 2009): admissible landmark heuristic.

The task is extended as in Fast Downward: an artificial fact that every state
holds becomes the precondition of operators without one, and an artificial
goal operator (cost 0) turns the goal into one fact. Each round takes
h_max under the remaining costs, builds the goal zone of the justification
graph (h_max supporters), cuts it from the state side, charges the cut's
cheapest cost, and updates h_max incrementally for the lowered costs.

While the goal zone is marked, a zero-cost operator may take another of its
most expensive preconditions as its supporter (Lauer & Fickert, HSDIP 2020;
Fast Downward's default since release 26.6): the first one, in precondition
order, that is already in the goal zone (`goal_zone_detection`) or that no
zero-cost operator adds (`border_detection`). Both keep the goal zone small,
which tends to keep later cuts from merging landmarks that could be counted
apart (freecell p02: 11 instead of 6, the optimum being 14). Fast Downward's
source for this was not at hand: in a check made while writing this (not kept
as a test), a Python version of this rule (one pass testing both conditions) gave
the bundled binary's values for every setting on its own SAS translations of 350
random small tasks and of freecell p01 / p02 (7 / 11 with both on), where testing
the goal zone first over all preconditions gave 8 / 13. (On our grounding of
freecell p01, whose facts come in another order, this module gives 8.)
"""
from __future__ import annotations

import numpy as np
from numba import njit

from planner.heuristics._kernels import INF, explore, heap_pop, heap_push
from planner.heuristics.relaxation import preconditions_of
from planner.task import Task, _csr


@njit(cache=True)
def _lower_costs(cut, n_cut, pre_ptr, pre_idx, add_ptr, add_idx, pre_of_ptr, pre_of_idx, cost,
                 fact_cost, op_value, supporter, heap_keys, heap_vals):
    """Update h_max after the costs of the cut operators went down (FD's incremental exploration).

    Costs only fall, so only facts reached through a cheaper operator change;
    an operator is re-examined only when its supporter got cheaper, and then
    takes the most expensive precondition as its new supporter. Returns False
    if the queue would overflow its arrays (the caller then recomputes h_max).
    """
    cap = heap_keys.shape[0]
    size = 0
    for i in range(n_cut):
        o = cut[i]
        target = op_value[o] + cost[o]
        for k in range(add_ptr[o], add_ptr[o + 1]):
            e = add_idx[k]
            if target < fact_cost[e]:
                fact_cost[e] = target
                size = heap_push(heap_keys, heap_vals, size, target, e)
    while size > 0:
        c, f, size = heap_pop(heap_keys, heap_vals, size)
        if c > fact_cost[f]:
            continue
        for k in range(pre_of_ptr[f], pre_of_ptr[f + 1]):
            o = pre_of_idx[k]
            if supporter[o] != f or op_value[o] <= c:
                continue
            best = f
            for j in range(pre_ptr[o], pre_ptr[o + 1]):
                p = pre_idx[j]
                if fact_cost[p] > fact_cost[best]:
                    best = p
            supporter[o] = best
            if fact_cost[best] != op_value[o]:
                op_value[o] = fact_cost[best]
                target = op_value[o] + cost[o]
                if size + add_ptr[o + 1] - add_ptr[o] > cap:
                    return False
                for j in range(add_ptr[o], add_ptr[o + 1]):
                    e = add_idx[j]
                    if target < fact_cost[e]:
                        fact_cost[e] = target
                        size = heap_push(heap_keys, heap_vals, size, target, e)
    return True


@njit(cache=True)
def _zone_supporter(o, pre_ptr, pre_idx, zero_achievers, fact_cost, op_value, supporter, zone,
                    goal_zone_detection, border_detection):
    """The supporter of zero-cost operator o while the goal zone is marked (see the module note);
    re-chooses among its most expensive preconditions and records the choice. A fact is on the
    border if no operator with zero remaining cost adds it (`zero_achievers[f] == 0`, reached or not)."""
    if goal_zone_detection or border_detection:
        level = op_value[o]  # the cost of its most expensive preconditions
        for j in range(pre_ptr[o], pre_ptr[o + 1]):
            p = pre_idx[j]
            if fact_cost[p] == level and ((goal_zone_detection and zone[p]) or
                                          (border_detection and zero_achievers[p] == 0)):
                supporter[o] = p
                break
    return supporter[o]


@njit(cache=True)
def _mark_goal_zone(goal_fact, pre_ptr, pre_idx, add_of_ptr, add_of_idx, remaining, zero_achievers, fact_cost,
                    op_value, supporter, goal_zone_detection, border_detection, zone, stack, frame):
    """Mark the goal zone: the facts from which the goal is reached through zero-cost operators
    and their supporters. Depth first, in Fast Downward's recursive order; an explicit stack of
    (fact, next achiever) frames stands for the recursion. An operator's supporter is re-chosen
    each time the operator is met (it can add several zone facts), so each choice sees the zone
    marked so far; a fact marked for an earlier choice stays in the zone, which keeps every cut a
    landmark."""
    zone[:] = False
    zone[goal_fact] = True
    stack[0] = goal_fact
    frame[0] = add_of_ptr[goal_fact]
    top = 1
    while top > 0:
        f = stack[top - 1]
        k = frame[top - 1]
        if k == add_of_ptr[f + 1]:
            top -= 1
            continue
        frame[top - 1] = k + 1
        o = add_of_idx[k]
        if remaining[o] != 0 or supporter[o] < 0:  # not zero-cost, or not reached (no supporter yet)
            continue
        p = _zone_supporter(o, pre_ptr, pre_idx, zero_achievers, fact_cost, op_value, supporter, zone,
                            goal_zone_detection, border_detection)
        if not zone[p]:
            zone[p] = True
            stack[top] = p
            frame[top] = add_of_ptr[p]
            top += 1


@njit(cache=True)
def _lmcut(states, n_real, n_facts, pre_ptr, pre_idx, add_ptr, add_idx, pre_of_ptr, pre_of_idx,
           add_of_ptr, add_of_idx, cost, goal_zone_detection, border_detection):
    n_ops = cost.shape[0]
    goal_fact = n_facts - 1
    init_fact = n_facts - 2
    fact_cost = np.empty(n_facts, np.int64)
    op_value = np.empty(n_ops, np.int64)
    supporter = np.empty(n_ops, np.int64)
    achiever = np.empty(n_facts, np.int64)
    cap = n_facts + add_idx.shape[0] + 1
    heap_keys = np.empty(cap, np.int64)
    heap_vals = np.empty(cap, np.int64)
    remaining = np.empty(n_ops, np.int64)
    zone = np.zeros(n_facts, np.bool_)
    reached = np.zeros(n_facts, np.bool_)
    in_cut = np.zeros(n_ops, np.bool_)
    stack = np.empty(n_facts, np.int64)
    frame = np.empty(n_facts, np.int64)
    base_zero_achievers = np.zeros(n_facts, np.int64)  # operators of cost 0 adding each fact
    for o in range(n_ops):
        if cost[o] == 0:
            for k in range(add_ptr[o], add_ptr[o + 1]):
                base_zero_achievers[add_idx[k]] += 1
    zero_achievers = np.empty(n_facts, np.int64)  # ... of zero remaining cost in this state's rounds
    cut = np.empty(n_ops, np.int64)
    no_goal = np.zeros(1, np.bool_)
    n_words = (n_facts + 63) // 64
    ext = np.zeros(n_words, np.uint64)
    out = np.empty(states.shape[0], np.float64)
    for s in range(states.shape[0]):
        ext[:] = 0
        ext[:states.shape[1]] = states[s]
        ext[init_fact >> 6] |= np.uint64(1) << np.uint64(init_fact & 63)
        remaining[:] = cost
        if border_detection:
            zero_achievers[:] = base_zero_achievers
        h = 0
        explore(ext, n_facts, pre_ptr, pre_idx, add_ptr, add_idx, pre_of_ptr, pre_of_idx, remaining,
                no_goal, 0, False, fact_cost, op_value, supporter, achiever, heap_keys, heap_vals)
        while True:
            if fact_cost[goal_fact] >= INF:
                h = -1
                break
            if fact_cost[goal_fact] == 0:
                break
            _mark_goal_zone(goal_fact, pre_ptr, pre_idx, add_of_ptr, add_of_idx, remaining, zero_achievers,
                            fact_cost, op_value, supporter, goal_zone_detection, border_detection, zone, stack,
                            frame)
            # forward from the state without entering the zone; edges into it form the cut
            reached[:] = False
            top = 0
            for f in range(n_facts):
                if fact_cost[f] == 0 and not zone[f] and (f == init_fact or f < n_real) and \
                        (ext[f >> 6] >> np.uint64(f & 63)) & np.uint64(1):
                    reached[f] = True
                    stack[top] = f
                    top += 1
            n_cut = 0
            while top > 0:
                top -= 1
                f = stack[top]
                for k in range(pre_of_ptr[f], pre_of_ptr[f + 1]):
                    o = pre_of_idx[k]
                    if supporter[o] != f or op_value[o] >= INF:
                        continue
                    enters_zone = False
                    for j in range(add_ptr[o], add_ptr[o + 1]):
                        if zone[add_idx[j]]:
                            enters_zone = True
                            break
                    if enters_zone:  # a cut operator; as in FD its other effects stay unreached
                        if not in_cut[o]:
                            in_cut[o] = True
                            cut[n_cut] = o
                            n_cut += 1
                        continue
                    for j in range(add_ptr[o], add_ptr[o + 1]):
                        e = add_idx[j]
                        if not reached[e]:
                            reached[e] = True
                            stack[top] = e
                            top += 1
            m = INF
            for i in range(n_cut):
                m = min(m, remaining[cut[i]])
            for i in range(n_cut):
                o = cut[i]
                remaining[o] -= m
                in_cut[o] = False
                if border_detection and remaining[o] == 0:
                    for k in range(add_ptr[o], add_ptr[o + 1]):
                        zero_achievers[add_idx[k]] += 1
            h += m
            if not _lower_costs(cut, n_cut, pre_ptr, pre_idx, add_ptr, add_idx, pre_of_ptr, pre_of_idx,
                                remaining, fact_cost, op_value, supporter, heap_keys, heap_vals):
                explore(ext, n_facts, pre_ptr, pre_idx, add_ptr, add_idx, pre_of_ptr, pre_of_idx, remaining,
                        no_goal, 0, False, fact_cost, op_value, supporter, achiever, heap_keys, heap_vals)
        out[s] = np.inf if h < 0 else h
    return out


class LMCut:
    """Evaluator of LM-cut for one task. The two tie-breaking options are Fast Downward's
    (`lmcut(goal_zone_detection=..., border_detection=...)`), on by default as there; both off
    gives the LM-cut of Fast Downward before release 26.6."""

    def __init__(self, task: Task, goal_zone_detection: bool = True, border_detection: bool = True):
        n = task.n_facts
        self.n_real = n
        init_fact, goal_fact = n, n + 1
        pres = [list(task.pre(o)) or [init_fact] for o in range(task.n_ops)] + [list(task.goal)]
        adds = [list(task.add(o)) for o in range(task.n_ops)] + [[goal_fact]]
        self.n_facts = n + 2
        self.pre_ptr, self.pre_idx = _csr(pres)
        self.add_ptr, self.add_idx = _csr(adds)
        self.pre_of = preconditions_of(self.pre_ptr, self.pre_idx, self.n_facts)
        self.add_of = preconditions_of(self.add_ptr, self.add_idx, self.n_facts)
        self.cost = np.append(task.cost, 0).astype(np.int64)
        self.options = (bool(goal_zone_detection), bool(border_detection))

    def __call__(self, states: np.ndarray) -> np.ndarray:
        return _lmcut(np.atleast_2d(states), self.n_real, self.n_facts, self.pre_ptr, self.pre_idx,
                      self.add_ptr, self.add_idx, self.pre_of[0], self.pre_of[1], self.add_of[0],
                      self.add_of[1], self.cost, *self.options)
