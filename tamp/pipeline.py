"""plan-and-execute: perceive the scene, plan, execute each pick-and-place, check, re-plan.

Perception and skills are plug-ins chosen by name. Built so far: perception
`ground-truth` (the BlocksWorld facts read off the simulator) and skills
`scripted` (the ground-truth-pose expert); the COD detector and the OCCP
policy take these places when they exist.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from planner.errors import PlanningInputError
from planner.search import SearchResult, search
from skills.checks import SkillOutcome
from skills.commands import Command

PERCEPTION = ("ground-truth",)
SKILLS = ("scripted",)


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


def scene_from_task(task) -> tuple[list[list[str]], list[str]]:
    """(towers bottom to top, cube names) of a BlocksWorld task's initial state; PlanningInputError if
    the state is not a tabletop scene (hand not empty, cubes not named by colour, > 6 cubes or towers)."""
    from skills.sim.objects import COLOURS

    facts = [task.facts[i] for i in task.init]
    atoms = [f.strip("()").split() for f in facts]
    cubes = sorted({a[1] for a in atoms if a[0] in ("on-table", "clear", "holding")}
                   | {a[2] for a in atoms if a[0] == "on"})
    if any(a[0] == "holding" for a in atoms) or "(handempty)" not in facts:
        raise PlanningInputError("the scene's initial state must have the hand empty", task.name)
    unknown = [c for c in cubes if c not in COLOURS]
    if unknown or not 3 <= len(cubes) <= 6:
        raise PlanningInputError(f"a tabletop scene has 3-6 cubes named by colour ({', '.join(COLOURS)}); "
                                 f"got {', '.join(cubes)}", task.name)
    above = {a[2]: a[1] for a in atoms if a[0] == "on"}
    towers = []
    for base in sorted(a[1] for a in atoms if a[0] == "on-table"):
        tower = [base]
        while tower[-1] in above:
            tower.append(above[tower[-1]])
        towers.append(tower)
    if sum(map(len, towers)) != len(cubes) or len(towers) > 6:
        raise PlanningInputError("the initial state is not a set of at most 6 towers", task.name)
    return towers, cubes


def skill_commands(plan: list[str], free_slot) -> list[tuple[Command, set[str]]]:
    """Pair the plan's pick (pick-up / unstack) and place (stack / put-down) actions into commands,
    each with the facts it should make true. `free_slot()` names a free slot for a put-down."""
    steps = [op.strip("()").split() for op in plan]
    commands = []
    for pick, place in zip(steps[0::2], steps[1::2]):
        cube = pick[1]
        if place[0] == "stack":
            commands.append((Command("blocks", cube, place[2]), {f"(on {cube} {place[2]})", "(handempty)"}))
        else:
            commands.append((Command("blocks", cube, free_slot()), {f"(on-table {cube})", "(handempty)"}))
    return commands


def plan_and_execute(task, heuristic, time_limit: float, robot: str = "ur5e", max_skills: int = 40,
                     seed: int = 0, frames: list | None = None, camera_size: int = 128,
                     log=print) -> PipelineResult:
    """Build the task's initial state as a scene, then perceive - plan - act - check until the goal holds.

    With `frames`, every step's front-camera image (ground-truth boxes drawn) is appended to it."""
    from skills.sim import make_env
    from skills.sim.symbolic import symbolic_state

    towers, cubes = scene_from_task(task)
    env = make_env("blocks", robot=robot, cubes=cubes, seed=seed, camera_size=camera_size)
    env.set_scene(towers)
    env.reset()
    result = PipelineResult(goal_reached=False)
    goal = {task.facts[i] for i in task.goal}
    try:
        while len(result.skills) < max_skills:
            perceived = symbolic_state(env)
            if goal <= perceived:
                result.goal_reached = True
                return result
            try:
                start = task.with_init(perceived)
            except KeyError as e:
                result.reason = f"perceived state outside the grounded task: {e}"
                return result
            plan = search(start, heuristic(task), "astar", time_limit=time_limit)
            result.plans.append(plan)
            log(f"plan {len(result.plans)} from the perceived state: {plan.status}, "
                f"{len(plan.plan)} action(s), {plan.expanded} expanded")
            if not plan.solved:
                result.reason = f"no plan from the perceived state ({plan.status})"
                return result
            for command, expected in skill_commands(plan.plan, lambda: env.free_slots()[0]):
                outcome = _execute(env, command, frames)
                after = symbolic_state(env)
                record = SkillRecord(command, outcome, expected, after)
                result.skills.append(record)
                log(f"skill {len(result.skills)}: {command.text()}: "
                    f"{'done' if record.as_expected else 'NOT as expected'} ({outcome.steps} steps)")
                if not record.as_expected:
                    break  # re-plan from what is perceived now
        result.reason = f"gave up after {max_skills} skills"
        return result
    finally:
        env.close()


def _execute(env, command: Command, frames: list | None) -> SkillOutcome:
    """One skill (the scripted expert for now); with `frames`, its images with boxes drawn."""
    from skills.episodes import execute_command, object_labels
    from skills.replay import draw_boxes

    if frames is None:
        return execute_command(env, command)
    record: dict = {}
    outcome = execute_command(env, command, record, render=True, depth=False)
    labels = object_labels(env, command)
    frames += [draw_boxes(image, boxes, labels)
               for image, boxes in zip(record["obs/front_image"], record["boxes/front"])]
    return outcome
