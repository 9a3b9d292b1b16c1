"""numba kernels of the search: applicable operators, successor states, goal test.

States are uint64 bitsets and operators the bit masks of `Task.masks()`.
"""
from numba import njit


@njit(cache=True)
def successors(state, pre_mask, add_mask, del_mask, out_ops, out_states):
    """Applicable operators of `state` and their successor states; returns the count."""
    n_ops, n_words = pre_mask.shape
    count = 0
    for o in range(n_ops):
        ok = True
        for w in range(n_words):
            if state[w] & pre_mask[o, w] != pre_mask[o, w]:
                ok = False
                break
        if ok:
            out_ops[count] = o
            for w in range(n_words):
                out_states[count, w] = (state[w] & ~del_mask[o, w]) | add_mask[o, w]
            count += 1
    return count


@njit(cache=True)
def is_goal_state(state, goal_mask):
    for w in range(goal_mask.shape[0]):
        if state[w] & goal_mask[w] != goal_mask[w]:
            return False
    return True
