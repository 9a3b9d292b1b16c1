"""plan-and-execute: scene from a PDDL problem, skills from a plan, execution with checks and re-planning."""
import pytest

from domains import BLOCKSWORLD_DOMAIN, DEFAULT_SCENE_PROBLEM
from planner import load_task
from planner.errors import PlanningInputError
from planner.heuristics import make_heuristic
from skills.commands import Command
from tamp import pipeline
from tamp.cli import main
from tamp.exitcodes import BAD_INPUT

from conftest import REFERENCE, reference_or_skip


def default_task():
    return load_task(BLOCKSWORLD_DOMAIN, DEFAULT_SCENE_PROBLEM)


def test_scene_from_the_default_problem():
    towers, cubes = pipeline.scene_from_task(default_task())
    assert towers == [["blue", "red"], ["green"], ["yellow"]]
    assert cubes == ["blue", "green", "red", "yellow"]


def test_a_problem_without_colour_cubes_is_no_scene(capsys):
    reference_or_skip()
    problem = REFERENCE / "problems" / "bw-05-00.pddl"
    with pytest.raises(PlanningInputError, match="3-6 cubes named by colour"):
        pipeline.scene_from_task(load_task(REFERENCE / "problems" / "domain.pddl", problem))
    assert main(["plan-and-execute", "--problem", str(problem)]) == BAD_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "named by colour" in err


def test_plan_pairs_become_commands_with_expected_effects():
    plan = ["(unstack red blue)", "(put-down red)", "(pick-up blue)", "(stack blue red)"]
    commands = pipeline.skill_commands(plan, lambda: "slot4")
    assert commands == [
        (Command("blocks", "red", "slot4"), {"(on-table red)", "(handempty)"}),
        (Command("blocks", "blue", "red"), {"(on blue red)", "(handempty)"}),
    ]


def test_the_default_scene_is_built_and_its_goal_reached():
    result = pipeline.plan_and_execute(default_task(), lambda t: make_heuristic("lmcut", t), 60, log=lambda s: None)
    assert result.goal_reached
    assert len(result.plans) == 1 and len(result.skills) == 4
    assert all(r.as_expected and r.outcome.success for r in result.skills)


def test_a_skill_that_goes_wrong_is_noticed_and_the_rest_re_planned(monkeypatch):
    """The first skill puts red on green instead of on a slot: the check fails, and the
    re-plan from the perceived state still reaches the goal."""
    real = pipeline._execute
    calls = []

    def first_one_wrong(env, command, frames):
        calls.append(command)
        if len(calls) == 1:
            command = Command("blocks", command.pick, "green")
        return real(env, command, frames)

    monkeypatch.setattr(pipeline, "_execute", first_one_wrong)
    result = pipeline.plan_and_execute(default_task(), lambda t: make_heuristic("lmcut", t), 60, log=lambda s: None)
    assert not result.skills[0].as_expected and "(on red green)" in result.skills[0].perceived
    assert result.goal_reached and len(result.plans) == 2
    assert all(r.as_expected for r in result.skills[1:])
