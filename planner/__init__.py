"""Symbolic planning: PDDL to STRIPS, search, classical and learned heuristics."""
from planner.errors import PlanningInputError, UnsupportedFeatureError
from planner.task import Task
from planner.pddl import load_task

__all__ = ["Task", "load_task", "PlanningInputError", "UnsupportedFeatureError"]
