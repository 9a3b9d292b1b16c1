"""plan-and-execute: scene from a PDDL problem, skills from a plan, execution with checks and re-planning,
perception and policy plug-ins chosen by name."""
from pathlib import Path

import numpy as np
import pytest

from domains import BLOCKSWORLD_DOMAIN, DEFAULT_SCENE_PROBLEM
from domains.blocksworld.state import problem_pddl
from perception import PERCEPTION, make_perception
from planner import load_task
from planner.errors import PlanningInputError
from skills.commands import Command
from skills.policy import POLICIES, make_policy
from tamp import pipeline
from tamp.cli import main
from tamp.exitcodes import BAD_INPUT, SUCCESS

QUIET = dict(log=lambda s: None)


def default_task():
    return load_task(BLOCKSWORLD_DOMAIN, DEFAULT_SCENE_PROBLEM)


astar_lmcut = pipeline.make_planner("lmcut", "astar", time_limit=60)


def run_default(task=None, perception="ground-truth", policy="scripted"):
    return pipeline.plan_and_execute(task or default_task(), astar_lmcut, make_perception(perception),
                                     make_policy(policy), **QUIET)


def test_scene_from_the_default_problem():
    towers, cubes = pipeline.scene_from_task(default_task())
    assert towers == [["blue", "red"], ["green"], ["yellow"]]
    assert cubes == ["blue", "green", "red", "yellow"]


def test_a_problem_without_colour_cubes_is_no_scene(capsys, tmp_path):
    problem = tmp_path / "b.pddl"
    problem.write_text(problem_pddl("b", [["b1", "b2"], ["b3"]], [["b3", "b2", "b1"]]))
    with pytest.raises(PlanningInputError, match="named by colour"):
        pipeline.scene_from_task(load_task(BLOCKSWORLD_DOMAIN, problem))
    assert main(["plan-and-execute", "--problem", str(problem)]) == BAD_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "named by colour" in err


def test_a_goal_cube_missing_from_the_scene_is_bad_input(capsys):
    problem = Path(__file__).parent / "data" / "bad" / "scene-goal-cube-not-in-scene.pddl"  # the default scene's,
    # a fifth cube magenta declared and named in the goal
    assert main(["plan-and-execute", "--plan-only", "--problem", str(problem)]) == BAD_INPUT
    err = capsys.readouterr().err
    assert err == (f"tamp plan-and-execute: error: {problem}: the goal fact (on magenta red) names magenta, "
                   "which is not in the scene\n")


def test_plan_pairs_become_commands_with_expected_effects():
    plan = ["(unstack red blue)", "(put-down red)", "(pick-up blue)", "(stack blue red)"]
    assert pipeline.skill_commands(plan) == [
        (Command("blocks", "red", pipeline.ANY_FREE_SLOT), {"(on-table red)", "(handempty)"}),
        (Command("blocks", "blue", "red"), {"(on blue red)", "(handempty)"}),
    ]


def test_the_default_scene_is_built_and_its_goal_reached():
    result = run_default()
    assert result.goal_reached
    assert len(result.plans) == 1 and len(result.skills) == 4
    assert all(r.as_expected and r.outcome.success for r in result.skills)


def test_two_put_downs_of_one_plan_go_to_two_slots(tmp_path):
    """Six cubes in two towers, goal all on the table: each put-down's slot is chosen when its
    skill runs, so no two skills aim at the same slot and no re-plan is needed."""
    problem = tmp_path / "six.pddl"
    problem.write_text(problem_pddl("six", [["red", "green", "blue"], ["yellow", "cyan", "magenta"]],
                                    [["red"], ["green"], ["blue"], ["yellow"], ["cyan"], ["magenta"]]))
    result = run_default(load_task(BLOCKSWORLD_DOMAIN, problem))
    slots = [r.command.place for r in result.skills]
    assert result.goal_reached and len(result.plans) == 1
    assert len(slots) == 4 and len(set(slots)) == 4 and all(s.startswith("slot") for s in slots)


def test_a_skill_that_goes_wrong_is_noticed_and_the_rest_re_planned(monkeypatch):
    """The first skill puts red on green instead of on a slot: the check fails, and the
    re-plan from the perceived state still reaches the goal."""
    real = pipeline._execute
    calls = []

    def first_one_wrong(env, command, policy, frames):
        calls.append(command)
        if len(calls) == 1:
            command = Command("blocks", command.pick, "green")
        return real(env, command, policy, frames)

    monkeypatch.setattr(pipeline, "_execute", first_one_wrong)
    result = run_default()
    assert not result.skills[0].as_expected and "(on red green)" in result.skills[0].perceived
    assert result.goal_reached and len(result.plans) == 2
    assert all(r.as_expected for r in result.skills[1:])


class CountingPerception:
    """A new perception: ground truth, counting its calls."""

    def __init__(self):
        from perception.ground_truth import ground_truth_facts
        self.facts, self.calls = ground_truth_facts, 0

    def __call__(self, env):
        self.calls += 1
        return self.facts(env)


class LoggingPolicy:
    """A new policy: the scripted expert behind the policy interface, logging what it is asked.
    It asks for the front camera for its first 5 steps only (rendering is slow)."""

    def __init__(self):
        self.inner, self.commands, self.images, self.cameras = make_policy("scripted"), [], 0, ("front",)
        self.starts = []  # the end effector's (position, rotation) at each skill's start

    def reset(self, env, command):
        self.commands.append(command)
        self.starts.append((env.eef_pos(), env.eef_rot()))
        self.inner.reset(env, command)

    def act(self, observation):
        if "front_image" in observation:
            self.images += observation["front_image"].shape == (48, 48, 3)
            self.cameras = () if self.images == 5 else self.cameras
        return self.inner.act(observation)

    @property
    def done(self):
        return self.inner.done


def test_a_new_perception_and_policy_are_one_registry_line_each(monkeypatch, capsys):
    made = {}
    monkeypatch.setitem(PERCEPTION, "counting", lambda context: made.setdefault("perception", CountingPerception()))
    monkeypatch.setitem(POLICIES, "logging", lambda context: made.setdefault("policy", LoggingPolicy()))
    assert main(["plan-and-execute", "--perception", "counting", "--skills", "logging",
                 "--camera-size", "48"]) == SUCCESS
    out = capsys.readouterr().out
    assert "perception counting, skills logging" in out and "Goal reached: yes" in out
    assert [c.pick for c in made["policy"].commands] == ["red", "blue", "green", "yellow"]
    assert made["policy"].images == 5  # the observation carried the 48 px image while it was asked for
    assert made["perception"].calls == 1 + 4  # before the plan, and after each skill
    (home, home_rot), *later = made["policy"].starts  # every skill starts at the pose of the first
    from skills.homing import POS_TOLERANCE, ROT_TOLERANCE
    from skills.scripted import rotation_error
    assert all(np.linalg.norm(pos - home) < POS_TOLERANCE for pos, _ in later)
    assert all(np.linalg.norm(rotation_error(home_rot, rot)) < ROT_TOLERANCE for _, rot in later)


def test_unknown_plug_in_names_are_usage_errors(capsys):
    for option in ("--perception", "--skills", "--heuristic", "--robot"):
        with pytest.raises(SystemExit) as e:
            main(["plan-and-execute", option, "nonsense"])
        assert e.value.code == 2
    assert "invalid choice: 'nonsense'" in capsys.readouterr().err
    with pytest.raises(KeyError, match="unknown perception"):
        make_perception("nonsense")
    with pytest.raises(KeyError, match="unknown policy"):
        make_policy("nonsense")


def test_the_arm_returns_to_its_start_pose_from_where_a_skill_left_it():
    from skills.homing import at_home, home_pose, return_home
    from skills.sim import make_env

    env = make_env("blocks", robot="ur5e", cubes=["red", "green", "blue"], seed=3, camera_size=32)
    try:
        env.reset()
        home = home_pose(env)
        away = np.array([0.6, -0.6, -0.8, 0.3, 0.0, 0.4, 1.0])  # down, sideways and turned, gripper closed
        for _ in range(15):
            env.step(away)
        assert not at_home(env, home)
        steps = []
        assert return_home(env, home, on_step=lambda: steps.append(env.eef_pos()))
        assert at_home(env, home) and 0 < len(steps) < 200
        assert min(p[2] for p in steps) >= steps[0][2] - 0.01  # it rose first, never went lower
        assert return_home(env, home, on_step=lambda: steps.append(None)) and steps[-1] is not None  # there: no step
    finally:
        env.close()
