"""Errors raised on bad planning input; each renders as one line naming file and place."""
from __future__ import annotations


class PlanningInputError(Exception):
    """Malformed or inconsistent input: ``FILE:LINE:COL: message``."""

    def __init__(self, message: str, file: str | None = None, line: int | None = None,
                 column: int | None = None):
        super().__init__(message)
        self.message, self.file, self.line, self.column = message, file, line, column

    def __str__(self) -> str:
        where = ":".join(str(x) for x in (self.file, self.line, self.column) if x is not None)
        return f"{where}: {self.message}" if where else self.message


class UnsupportedFeatureError(PlanningInputError):
    """Valid PDDL that uses a feature this planner does not support."""


class CheckpointError(PlanningInputError):
    """A missing, corrupt or incompatible checkpoint (or training state)."""


class PlanningWarning(UserWarning):
    """Well-formed input that is almost certainly not what was meant (the CLI prints one line)."""
