"""The grounded STRIPS task: facts, operators as index arrays, states as bitsets.

A `Task` is immutable once built. Operators are stored in CSR form (one
`indptr`/`indices` pair per precondition, add and delete list) so that numba
kernels can walk them without Python objects. A state is the set of true facts
packed into ``n_words`` unsigned 64-bit words (fact ``f`` is bit ``f % 64`` of
word ``f // 64``).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

WORD_BITS = 64


def _csr(lists: Sequence[Sequence[int]]) -> tuple[np.ndarray, np.ndarray]:
    indptr = np.zeros(len(lists) + 1, dtype=np.int64)
    indptr[1:] = np.cumsum([len(x) for x in lists])
    flat = [i for x in lists for i in x]
    indices = np.asarray(flat, dtype=np.int64) if flat else np.zeros(0, dtype=np.int64)
    return indptr, indices


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Task:
    """A grounded STRIPS task.

    facts: fact names, e.g. ``"(on b1 b2)"``; index = position.
    op_names: operator names, e.g. ``"(stack b1 b2)"``.
    pre_ptr/pre_idx, add_ptr/add_idx, del_ptr/del_idx: CSR lists per operator.
    cost: non-negative integer cost per operator.
    init: sorted indices of the facts true initially.
    goal: sorted indices of the goal facts.
    """

    name: str
    facts: tuple[str, ...]
    op_names: tuple[str, ...]
    pre_ptr: np.ndarray
    pre_idx: np.ndarray
    add_ptr: np.ndarray
    add_idx: np.ndarray
    del_ptr: np.ndarray
    del_idx: np.ndarray
    cost: np.ndarray
    init: np.ndarray
    goal: np.ndarray
    unit_cost: bool = field(init=False)

    @classmethod
    def build(cls, name: str, facts: Sequence[str], operators: Sequence[tuple],
              init: Sequence[int], goal: Sequence[int]) -> "Task":
        """Build a task from ``operators = [(name, pre, add, delete, cost), ...]``.

        A fact both added and deleted by one operator stays true (delete, then
        add), so it is dropped from the delete list.
        """
        names, pres, adds, dels, costs = [], [], [], [], []
        for op_name, pre, add, delete, cost in operators:
            add_set = sorted(set(add))
            names.append(op_name)
            pres.append(sorted(set(pre)))
            adds.append(add_set)
            dels.append(sorted(set(delete) - set(add_set)))
            costs.append(int(cost))
        pre_ptr, pre_idx = _csr(pres)
        add_ptr, add_idx = _csr(adds)
        del_ptr, del_idx = _csr(dels)
        cost_arr = np.asarray(costs, dtype=np.int64)
        task = cls(name, tuple(facts), tuple(names),
                   *map(_frozen, (pre_ptr, pre_idx, add_ptr, add_idx, del_ptr, del_idx, cost_arr)),
                   _frozen(np.asarray(sorted(set(init)), dtype=np.int64)),
                   _frozen(np.asarray(sorted(set(goal)), dtype=np.int64)))
        object.__setattr__(task, "unit_cost", bool(np.all(cost_arr == 1)))
        return task

    @property
    def n_facts(self) -> int:
        return len(self.facts)

    @property
    def n_ops(self) -> int:
        return len(self.op_names)

    @property
    def n_words(self) -> int:
        return max(1, (self.n_facts + WORD_BITS - 1) // WORD_BITS)

    def pre(self, op: int) -> np.ndarray:
        return self.pre_idx[self.pre_ptr[op]:self.pre_ptr[op + 1]]

    def add(self, op: int) -> np.ndarray:
        return self.add_idx[self.add_ptr[op]:self.add_ptr[op + 1]]

    def delete(self, op: int) -> np.ndarray:
        return self.del_idx[self.del_ptr[op]:self.del_ptr[op + 1]]

    def pack(self, fact_indices) -> np.ndarray:
        """The bitset of a set of fact indices."""
        return pack_facts(fact_indices, self.n_words)

    def unpack(self, state: np.ndarray) -> np.ndarray:
        """Sorted fact indices set in a bitset."""
        return unpack_facts(state, self.n_facts)

    def initial_state(self) -> np.ndarray:
        return self.pack(self.init)

    def with_init(self, fact_names) -> "Task":
        """The same task from another initial state, given as fact names.

        Raises KeyError naming a fact this grounding does not have."""
        index = {name: i for i, name in enumerate(self.facts)}
        missing = [f for f in fact_names if f not in index]
        if missing:
            raise KeyError(f"facts not in the grounded task: {', '.join(sorted(missing))}")
        init = _frozen(np.asarray(sorted({index[f] for f in fact_names}), dtype=np.int64))
        return dataclasses.replace(self, init=init)

    def masks(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per-operator precondition, add and delete bitsets, shape (n_ops, n_words)."""
        cached = self.__dict__.get("_masks")
        if cached is None:
            cached = tuple(
                _frozen(np.stack([self.pack(get(o)) for o in range(self.n_ops)])
                        if self.n_ops else np.zeros((0, self.n_words), dtype=np.uint64))
                for get in (self.pre, self.add, self.delete))
            object.__setattr__(self, "_masks", cached)
        return cached

    def op_index(self) -> dict[str, int]:
        """Operator name -> index."""
        cached = self.__dict__.get("_op_index")
        if cached is None:
            cached = {n: i for i, n in enumerate(self.op_names)}
            object.__setattr__(self, "_op_index", cached)
        return cached

    def describe(self) -> str:
        return f"{self.name}: {self.n_facts} facts, {self.n_ops} operators, {len(self.goal)} goal facts"


def pack_facts(fact_indices, n_words: int) -> np.ndarray:
    state = np.zeros(n_words, dtype=np.uint64)
    for f in fact_indices:
        f = int(f)
        state[f // WORD_BITS] |= np.uint64(1) << np.uint64(f % WORD_BITS)
    return state


def unpack_facts(state: np.ndarray, n_facts: int) -> np.ndarray:
    bits = np.unpackbits(state.astype("<u8").view(np.uint8), bitorder="little")
    return np.flatnonzero(bits[:n_facts])
