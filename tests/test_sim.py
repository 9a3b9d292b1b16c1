"""Simulation: scenes from BlocksWorld states, camera model and ground-truth boxes, scripted expert."""
import random

import numpy as np
import pytest

from domains.blocksworld.generator import random_state
from skills.checks import EpisodeMonitor
from skills.commands import Command, select_variations, variations
from skills.episodes import run_episode
from skills.scripted import ScriptedExpert
from skills.sim import camera as cam
from skills.sim import make_env
from domains.blocksworld.state import state_facts
from perception.ground_truth import ground_truth_facts

FIVE = ["red", "green", "blue", "yellow", "cyan"]


@pytest.fixture(scope="module")
def blocks5():
    env = make_env("blocks", cubes=FIVE, robot="ur5e", seed=0)
    yield env
    env.close()


def _settle(env, steps=20):
    hold = np.zeros(env.action_dim)
    hold[-1] = -1.0
    for _ in range(steps):
        env.step(hold)


def test_scene_from_a_blocksworld_state_reads_back_as_that_state(blocks5):
    rng = random.Random(7)
    seen_towers = set()
    for _ in range(4):
        towers = random_state(FIVE, rng)
        seen_towers.add(len(towers))
        blocks5.set_scene(towers, [f"slot{i}" for i in rng.sample(range(6), len(towers))])
        blocks5.reset()
        _settle(blocks5)
        assert ground_truth_facts(blocks5) == set(state_facts(towers)), towers
    assert len(seen_towers) > 1  # not only one shape of state


def test_scene_rejects_cubes_the_env_does_not_have(blocks5):
    with pytest.raises(ValueError, match="differ"):
        blocks5.set_scene([["red", "green"], ["blue"]])
    with pytest.raises(ValueError, match="slots"):
        blocks5.set_scene([FIVE], ["slot0", "slot9"])


def test_camera_model_projects_in_the_top_left_image_convention():
    pos, target = np.array([1.0, 0.0, 1.0]), np.array([0.0, 0.0, 1.0])
    quat = cam.look_at_quat(pos, target)
    w, x, y, z = quat
    xmat = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    K, pose = cam.intrinsic_matrix(90.0, 100, 100), cam.extrinsic_matrix(pos, xmat)
    centre, right, up = cam.project(np.array([[0, 0, 1.0], [0, 0.5, 1.0], [0, 0, 1.5]]), K, pose)
    np.testing.assert_allclose(centre, [50, 50], atol=1e-9)
    # looking along -x: world +y is to the camera's right, world +z is up (smaller row index)
    np.testing.assert_allclose(right, [50 + 0.5 * 50, 50], atol=1e-9)  # f = 50 px at fov_y = 90°
    np.testing.assert_allclose(up, [50, 50 - 0.5 * 50], atol=1e-9)
    assert np.isnan(cam.project(np.array([[2.0, 0, 1.0]]), K, pose)).all()  # behind the camera


def test_projected_boxes_match_the_segmentation_of_every_cube():
    env = make_env("blocks", cubes=FIVE + ["magenta"], robot="panda", seed=3, camera_size=128)
    env.reset()
    _settle(env, 10)
    boxes = env.ground_truth_boxes()
    full = env.camera_image(segmentation=True)["segmentation"]
    saved = env.flat_state()
    for i, cube in enumerate(env.cubes):
        ids = env.object_geom_ids(cube)
        ys, xs = np.nonzero(np.isin(full, ids))
        assert len(xs) > 0, f"{cube} not visible"
        x1, y1, x2, y2 = boxes[i]
        assert x1 - 1 <= xs.min() and xs.max() + 1 <= x2 + 1 and y1 - 1 <= ys.min() and ys.max() + 1 <= y2 + 1
        for other in env.cubes:  # the cube's own silhouette, no other cube in front of it
            if other != cube:
                env.set_object_pose(other, (0.0, 3.0, 0.1))
        env.sim.forward()
        alone = env.camera_image(segmentation=True)["segmentation"]
        ys, xs = np.nonzero(np.isin(alone, ids))
        assert cam.box_iou(boxes[i], [xs.min(), ys.min(), xs.max() + 1, ys.max() + 1]) >= 0.8, cube
        env.restore_state(saved)
    env.close()


@pytest.mark.parametrize("env_name,robot,variation", [
    ("blocks", "ur5e", "blocks/red/green"),
    ("blocks", "panda", "blocks/blue/slot"),
    ("pick-place", "ur5e", "pick-place/green_box/bin3"),
    ("pick-place", "panda", "pick-place/yellow_box/bin0"),
])
def test_scripted_expert_completes_a_command(env_name, robot, variation):
    env = make_env(env_name, robot=robot, seed=1)
    episode = run_episode(env, variation, seed=11, render=False)
    out = episode.outcome
    assert (out.reached, out.picked, out.success) == (True, True, True), out
    assert not (out.reached_wrong or out.picked_wrong or out.success_wrong_object or out.place_wrong), out
    assert out.steps < 300
    assert sorted(set(episode.steps["phases"])) == list(range(8))  # every phase, in order
    assert list(episode.steps["phases"]) == sorted(episode.steps["phases"])
    env.close()


def test_checks_flag_the_wrong_object():
    """The expert moves green onto the slot while the command asked for red: the 'wrong' metrics fire."""
    env = make_env("blocks", robot="ur5e", seed=2)
    env.set_scene([["red"], ["green"], ["blue"], ["yellow"]], ["slot0", "slot1", "slot2", "slot3"])
    env.reset()
    done = Command("blocks", "green", "slot5")
    monitor = EpisodeMonitor(env, Command("blocks", "red", "slot5"))
    expert = ScriptedExpert(env, done)
    while not expert.done:
        env.step(expert.act()[0])
        monitor.update()
    _settle(env, 10)
    out = monitor.finish()
    assert (out.reached, out.picked, out.success) == (False, False, False)
    assert out.reached_wrong and out.picked_wrong and out.success_wrong_object
    env.close()


def test_envs_are_registered_with_robosuite_and_render_the_wrist_camera():
    import robosuite

    import skills.sim.pick_place  # noqa: F401  (defining the env registers it)

    env = robosuite.make("PickPlaceBins", robot="ur5e", eye_in_hand=True, camera_size=48)
    env.reset()
    frame = env.camera_image("robot0_eye_in_hand")
    assert frame["rgb"].shape == (48, 48, 3) and frame["depth"].shape == (48, 48)
    K, pose = env.camera_model("robot0_eye_in_hand")
    assert np.linalg.norm(pose[:3, 3] - env.eef_pos()) < 0.25  # the wrist camera rides on the arm
    assert env.proprioception()["robot0_joint_pos"].shape == (6,)
    env.close()


def test_variations_and_their_selection():
    assert len(variations("pick-place")) == 16
    assert variations("pick-place")[5] == "pick-place/green_box/bin1"  # box i, bin j -> 4 i + j + 1
    assert len(variations("blocks")) == 16 and "blocks/red/slot" in variations("blocks")
    assert select_variations("pick-place", "1,16") == ["pick-place/red_box/bin0", "pick-place/yellow_box/bin3"]
    with pytest.raises(ValueError, match="unknown variation"):
        select_variations("pick-place", "17")
    assert Command("blocks", "red", "slot3").variation == "blocks/red/slot"


def test_an_env_renders_the_same_after_another_env_has_rendered_and_closed():
    """robosuite renders into whichever GL context is current; each env makes its own current
    (a demonstrator env made for a demonstration clip must not spoil the agent env's images)."""
    agent = make_env("blocks", cubes=["red", "green", "blue"], seed=0, camera_size=48)
    agent.reset()
    before = agent.camera_image("front")
    demonstrator = make_env("blocks", robot="panda", cubes=["red", "green", "blue"], seed=1, camera_size=64)
    demonstrator.reset()
    demonstrator.camera_image("front")
    demonstrator.close()
    after = agent.camera_image("front")
    assert np.array_equal(before["rgb"], after["rgb"]) and np.array_equal(before["depth"], after["depth"])
    agent.close()


def test_a_scene_the_simulator_aborts_while_settling_is_drawn_again_as_the_seeds_next(monkeypatch):
    import mujoco

    plain, flaky = make_env("blocks", seed=5), make_env("blocks", seed=5)
    try:
        plain.reset()
        plain.reset()  # the second arrangement seed 5 draws
        steps = {"n": 0}
        step = flaky.step

        def aborts_once(action):
            steps["n"] += 1
            if steps["n"] == 3:
                raise mujoco.FatalError("mj_narrowphase: collision function returned 9 contacts")
            return step(action)

        monkeypatch.setattr(flaky, "step", aborts_once)
        assert flaky.reset_settled() == 1 and flaky.scene == plain.scene
        monkeypatch.setattr(flaky, "step", lambda action: (_ for _ in ()).throw(mujoco.FatalError("always")))
        with pytest.raises(mujoco.FatalError):
            flaky.reset_settled(attempts=2)
    finally:
        plain.close()
        flaky.close()


def test_the_scripted_expert_puts_a_sixth_cube_on_a_tower_of_five_and_the_tower_stands():
    """benchmarks/scripted_expert/tower_heights.py's episode at height 6 (its tower of five set up)."""
    from benchmarks.scripted_expert.tower_heights import one_episode
    from domains.blocksworld.tabletop import COLOURS

    env = make_env("blocks", robot="ur5e", cubes=list(COLOURS), seed=0)
    try:
        assert one_episode(env, 6, random.Random(0)) == {"success": True, "standing": True}
    finally:
        env.close()
