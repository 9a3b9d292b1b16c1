"""Plan validation: simulate a plan on the grounded task and report the first failing step."""
from __future__ import annotations

from dataclasses import dataclass, field

from planner.errors import PlanningInputError
from planner.task import Task


@dataclass
class Validation:
    valid: bool
    cost: int = 0
    failed_step: int | None = None  # 1-based
    reason: str = ""
    unsatisfied: list[str] = field(default_factory=list)

    def __str__(self) -> str:
        if self.valid:
            return f"Plan valid, cost {self.cost}."
        return f"Plan invalid at step {self.failed_step}: {self.reason}"


def normalise_action(line: str) -> str:
    """'(Stack B1 b2)' or 'stack b1 b2 (1)' -> '(stack b1 b2)'."""
    line = line.split(";")[0].strip().lower()
    if line.endswith(")") and not line.startswith("("):  # FD log style "stack a b (1)"
        line = line[:line.rfind("(")].strip()
    return "(" + " ".join(line.strip("()").split()) + ")"


def validate(task: Task, plan: list[str]) -> Validation:
    """Apply `plan` (operator names) from the initial state; valid if it ends in a goal state."""
    index = task.op_index()
    state = set(task.init.tolist())
    total = 0
    for step, raw in enumerate(plan, 1):
        name = normalise_action(raw)
        op = index.get(name)
        if op is None:
            return Validation(False, total, step, f"{name} is not an operator of the task "
                                                  f"(unknown, or never applicable from the initial state)")
        missing = [task.facts[f] for f in task.pre(op) if f not in state]
        if missing:
            return Validation(False, total, step, f"{name} is not applicable: "
                                                  f"{' '.join(missing)} false", missing)
        state.difference_update(task.delete(op).tolist())
        state.update(task.add(op).tolist())
        total += int(task.cost[op])
    missing = [task.facts[f] for f in task.goal if f not in state]
    if missing:
        return Validation(False, total, len(plan) + 1, f"goal not reached: {' '.join(missing)} false", missing)
    return Validation(True, total)


def read_plan(path) -> list[str]:
    """Actions of a plan file (one per line, ';' comments ignored); PlanningInputError if unreadable."""
    try:
        with open(path) as f:
            return [normalise_action(line) for line in f if line.split(";")[0].strip()]
    except (OSError, UnicodeDecodeError) as e:
        raise PlanningInputError(f"cannot read plan file: {getattr(e, 'strerror', None) or e}", str(path))


def write_plan(path, plan: list[str], cost: int, unit_cost: bool) -> None:
    """Write a plan as Fast Downward does (one action a line, then '; cost = N (unit cost)'),
    atomically; PlanningInputError if it cannot be written (an existing file is left as it was)."""
    from planner.files import write_atomic

    kind = "unit cost" if unit_cost else "general cost"
    try:
        write_atomic(path, "".join(a + "\n" for a in plan) + f"; cost = {cost} ({kind})\n")
    except OSError as e:
        raise PlanningInputError(f"cannot write plan file: {e.strerror}", str(path))
