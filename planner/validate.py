"""Plan validation: simulate a plan on the grounded task and report the first failing step."""
from __future__ import annotations

from dataclasses import dataclass, field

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
    """Actions of a plan file (one per line, ';' comments ignored)."""
    with open(path) as f:
        return [normalise_action(l) for l in f if l.split(";")[0].strip()]
