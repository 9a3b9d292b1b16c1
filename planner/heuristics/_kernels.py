"""numba kernels shared by the delete-relaxation heuristics.

All kernels take the task in CSR arrays (see `planner.task.Task`) and a state
as a uint64 bitset. ``INF`` marks unreachable facts and operators.
"""
import numpy as np
from numba import njit

INF = np.int64(1 << 60)


@njit(cache=True, inline="always")
def has_fact(state, f):
    return (state[f >> 6] >> np.uint64(f & 63)) & np.uint64(1)


@njit(cache=True)
def heap_push(keys, vals, size, key, val):
    """Push (key, val) on the binary min-heap stored in keys[:size], vals[:size]."""
    i = size
    keys[i] = key
    vals[i] = val
    while i > 0:
        parent = (i - 1) >> 1
        if keys[parent] <= keys[i]:
            break
        keys[parent], keys[i] = keys[i], keys[parent]
        vals[parent], vals[i] = vals[i], vals[parent]
        i = parent
    return size + 1


@njit(cache=True)
def heap_pop(keys, vals, size):
    """Pop the minimum; returns (key, val, new size)."""
    key, val = keys[0], vals[0]
    size -= 1
    keys[0] = keys[size]
    vals[0] = vals[size]
    i = 0
    while True:
        left = 2 * i + 1
        if left >= size:
            break
        child = left
        if left + 1 < size and keys[left + 1] < keys[left]:
            child = left + 1
        if keys[i] <= keys[child]:
            break
        keys[child], keys[i] = keys[i], keys[child]
        vals[child], vals[i] = vals[i], vals[child]
        i = child
    return key, val, size


@njit(cache=True)
def explore(state, n_facts, pre_ptr, pre_idx, add_ptr, add_idx, pre_of_ptr, pre_of_idx, op_cost,
            is_goal, n_goal, additive, fact_cost, op_value, supporter, achiever, heap_keys, heap_vals):
    """Generalised Dijkstra over the delete relaxation from `state`.

    Fills fact_cost (h_max or h_add cost of each fact; INF if unreachable),
    op_value (max / sum of the operator's precondition costs, INF if not
    reached), supporter (for each operator, the precondition whose removal from
    the queue made it applicable: FD's h_max supporter), achiever (for each
    fact, the operator that gave it its cost; -1 for state facts).
    Stops early once every goal fact has been settled when n_goal > 0; pass
    n_goal = 0 for a complete exploration.
    """
    n_ops = op_cost.shape[0]
    unsatisfied = np.empty(n_ops, np.int64)
    size = 0
    for f in range(n_facts):
        achiever[f] = -1
        if has_fact(state, f):
            fact_cost[f] = 0
            size = heap_push(heap_keys, heap_vals, size, 0, f)
        else:
            fact_cost[f] = INF
    for o in range(n_ops):
        unsatisfied[o] = pre_ptr[o + 1] - pre_ptr[o]
        op_value[o] = 0
        supporter[o] = -1
        if unsatisfied[o] == 0:
            c = op_cost[o]
            for k in range(add_ptr[o], add_ptr[o + 1]):
                e = add_idx[k]
                if c < fact_cost[e]:
                    fact_cost[e] = c
                    achiever[e] = o
                    size = heap_push(heap_keys, heap_vals, size, c, e)
        else:
            op_value[o] = INF
    goals_left = n_goal
    while size > 0:
        c, f, size = heap_pop(heap_keys, heap_vals, size)
        if c > fact_cost[f]:
            continue
        if n_goal > 0 and is_goal[f]:
            goals_left -= 1
            if goals_left == 0:
                break
        for k in range(pre_of_ptr[f], pre_of_ptr[f + 1]):
            o = pre_of_idx[k]
            if unsatisfied[o] == pre_ptr[o + 1] - pre_ptr[o]:
                op_value[o] = 0
            unsatisfied[o] -= 1
            if additive:
                op_value[o] += c
            elif c > op_value[o]:
                op_value[o] = c
            if unsatisfied[o] == 0:
                supporter[o] = f
                total = op_value[o] + op_cost[o]
                for j in range(add_ptr[o], add_ptr[o + 1]):
                    e = add_idx[j]
                    if total < fact_cost[e]:
                        fact_cost[e] = total
                        achiever[e] = o
                        size = heap_push(heap_keys, heap_vals, size, total, e)
    return size
