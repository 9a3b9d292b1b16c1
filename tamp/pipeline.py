"""plan-and-execute: perceive the scene, plan, execute each pick-and-place, check, re-plan.

The three parts are plug-ins: a perception (`perception.PERCEPTION`), a planner
(any `Task -> SearchResult`, e.g. A* with a heuristic of `planner.heuristics`)
and a skill policy (`skills.policy.POLICIES`). Each cycle perceives the
BlocksWorld facts, plans once from them, and executes the plan's pick / place
pairs as skills; after each skill the perceived facts must contain its
expected effects, otherwise the loop re-plans from what it perceives. Each
skill starts with the arm at its start pose, where every training and
evaluation episode of a skill starts (`skills.homing`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from domains.blocksworld.tabletop import scene_towers
from planner.errors import PlanningInputError
from planner.search import SearchResult
from planner.task import Task
from skills.checks import SkillOutcome
from skills.homing import MAX_HOME_STEPS, home_pose, return_home
from skills.commands import Command

Planner = Callable[[Task], SearchResult]
ANY_FREE_SLOT = "slot"  # a put-down's place until the skill runs and picks a free slot


def make_planner(heuristic: str = "lmcut", algorithm: str = "astar", weight: float = 1.0,
                 time_limit: float | None = None, **options) -> Planner:
    """The `search` of `algorithm` with a fresh `heuristic` (its `options`) on each task: a
    re-plan's task has another initial state, and a heuristic may hold its task's data."""
    from planner.heuristics import make_heuristic
    from planner.search import search

    return lambda task: search(task, make_heuristic(heuristic, task, **options), algorithm, weight=weight,
                               time_limit=time_limit, heuristic_name=heuristic)


@dataclass
class SkillRecord:
    command: Command
    outcome: SkillOutcome
    expected: set[str]
    perceived: set[str]

    @property
    def as_expected(self) -> bool:
        return self.expected <= self.perceived


@dataclass
class PipelineResult:
    goal_reached: bool
    skills: list[SkillRecord] = field(default_factory=list)
    plans: list[SearchResult] = field(default_factory=list)
    reason: str = ""


def scene_from_task(task: Task, where: str | None = None) -> tuple[list[list[str]], list[str]]:
    """(towers bottom to top, cube names) of a BlocksWorld task's initial state; PlanningInputError if
    the state is not a tabletop scene (hand not empty, cubes not named by colour, > 6 cubes or towers)
    or the goal names a cube that is not in it (the error names `where`, default the task's name)."""
    where = where or task.name
    try:
        towers, cubes = scene_towers(task.facts[i] for i in task.init)
    except ValueError as e:
        raise PlanningInputError(f"not a tabletop scene: {e}", where)
    for fact in (task.facts[i] for i in task.goal):
        missing = [a for a in fact.strip("()").split()[1:] if a not in cubes]
        if missing:
            raise PlanningInputError(f"the goal fact {fact} names {missing[0]}, which is not in the scene", where)
    return towers, cubes


def skill_commands(plan: list[str]) -> list[tuple[Command, set[str]]]:
    """Pair the plan's pick (pick-up / unstack) and place (stack / put-down) actions into commands,
    each with the facts it should make true. A put-down's place is `ANY_FREE_SLOT`, resolved when
    its skill runs (`resolve_slot`), so two put-downs of one plan go to two different slots."""
    steps = [op.strip("()").split() for op in plan]
    commands = []
    for pick, place in zip(steps[0::2], steps[1::2]):
        cube = pick[1]
        if place[0] == "stack":
            commands.append((Command("blocks", cube, place[2]), {f"(on {cube} {place[2]})", "(handempty)"}))
        else:
            commands.append((Command("blocks", cube, ANY_FREE_SLOT), {f"(on-table {cube})", "(handempty)"}))
    return commands


def resolve_slot(env, command: Command) -> Command:
    """`command` with `ANY_FREE_SLOT` replaced by the env's first free slot now."""
    if command.place != ANY_FREE_SLOT:
        return command
    return Command(command.env, command.pick, env.free_slots()[0])


def describe_plan(result: SearchResult) -> list[str]:
    """The plan, Fast Downward's statistics lines and the skills it makes, as printed lines."""
    lines = list(result.plan) + result.fd_lines()
    if result.solved:
        skills = skill_commands(result.plan)
        lines.append(f"{len(skills)} pick-and-place skill(s):")
        lines += [f"  {i}. {command.text()}" for i, (command, _) in enumerate(skills, 1)]
    return lines


def plan_and_execute(task: Task, planner: Planner, perception, policy, robot: str = "ur5e",
                     max_skills: int = 40, seed: int = 0, frames: list | None = None, camera_size: int = 128,
                     log=print) -> PipelineResult:
    """Build the task's initial state as a scene, then perceive - plan - act - check until the goal holds.

    With `frames`, every step's front-camera image is appended to it (in the skills with the
    ground-truth boxes drawn, on the way back to the start pose without boxes)."""
    from skills.sim import make_env

    towers, cubes = scene_from_task(task)
    env = make_env("blocks", robot=robot, cubes=cubes, seed=seed, camera_size=camera_size)
    env.set_scene(towers)
    env.reset()
    home = home_pose(env)
    result = PipelineResult(goal_reached=False)
    goal = {task.facts[i] for i in task.goal}
    try:
        perceived = perception(env)
        while len(result.skills) < max_skills:
            if goal <= perceived:
                result.goal_reached = True
                return result
            try:
                start = task.with_init(perceived)
            except KeyError as e:
                result.reason = f"perceived state outside the grounded task: {e}"
                return result
            plan = planner(start)
            result.plans.append(plan)
            log(f"plan {len(result.plans)} from the perceived state: {plan.status}, "
                f"{len(plan.plan)} action(s), {plan.expanded} expanded")
            if not plan.solved:
                result.reason = f"no plan from the perceived state ({plan.status})"
                return result
            for command, expected in skill_commands(plan.plan):
                command = resolve_slot(env, command)
                if result.skills and not return_home(env, home, on_step=_frame_adder(env, frames)):
                    log(f"the arm did not get back to its start pose in {MAX_HOME_STEPS} steps")
                outcome = _execute(env, command, policy, frames)
                perceived = perception(env)
                record = SkillRecord(command, outcome, expected, perceived)
                result.skills.append(record)
                log(f"skill {len(result.skills)}: {command.text()}: "
                    f"{'done' if record.as_expected else 'NOT as expected'} ({outcome.steps} steps)")
                if not record.as_expected:
                    break  # re-plan from what is perceived now
        result.reason = f"gave up after {max_skills} skills"
        return result
    finally:
        env.close()


def _frame_adder(env, frames: list | None):
    """With `frames`, a callable that appends the front camera's image now (no boxes), else None."""
    if frames is None:
        return None
    return lambda: frames.append(env.camera_image("front", depth=False)["rgb"])


def _execute(env, command: Command, policy, frames: list | None) -> SkillOutcome:
    """One skill of `policy`; with `frames`, its images with ground-truth boxes drawn."""
    from skills.episodes import execute_command, object_labels

    if frames is None:
        return execute_command(env, command, policy)
    from skills.replay import draw_boxes

    record: dict = {}
    outcome = execute_command(env, command, policy, record, render=True, depth=False)
    labels = object_labels(env, command)
    frames += [draw_boxes(image, boxes, labels)
               for image, boxes in zip(record["obs/front_image"], record["boxes/front"])]
    return outcome
