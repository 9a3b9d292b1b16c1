"""Episode datasets: robomimic layout, exact replay, kill-and-resume, bad input."""
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from skills import dataset
from skills.episodes import RETRY_SEED_STRIDE, run_episode
from skills.replay import replay_frames
from skills.sim import make_env

TAMP = [sys.executable, "-m", "tamp.cli"]


def test_rendered_episode_round_trips_and_replays_exactly(tmp_path):
    from skills.collect import env_args

    args = env_args("blocks", "ur5e", 32, True, False, ["red", "green", "blue"], True)
    env = make_env("blocks", robot="ur5e", cubes=args["cubes"], camera_size=32, seed=0)
    episode = run_episode(env, "blocks/red/slot", seed=5)
    out = tmp_path / "d.hdf5"
    dataset.write_part(out, 0, episode, seed=5)
    dataset.assemble(out, 1, args)
    assert not dataset.parts_dir(out).exists()
    ep = dataset.read_episode(out, 0)
    T = ep["attrs"]["num_samples"]
    assert ep["actions"].shape == (T, 7) and ep["phases"].shape == (T,) and ep["dones"][-1] == 1
    assert ep["obs/front_image"].shape == (T, 32, 32, 3) and ep["obs/front_image"].dtype == np.uint8
    assert ep["obs/front_depth"].shape == (T, 32, 32) and ep["obs/robot0_joint_pos"].shape == (T, 6)
    K = np.array(ep["attrs"]["camera_intrinsics"]["front"])
    assert K.shape == (3, 3) and K[0, 2] == K[1, 2] == 16.0  # principal point at the centre of 32 px
    assert ep["obs/front_extrinsics"].shape == (T, 4, 4)
    names = ep["attrs"]["object_names"]
    assert ep["boxes/front"].shape == (T, len(names), 4)
    labels = dict(zip(names, ep["attrs"]["labels"]))
    assert labels["red"] == "target" and labels[ep["attrs"]["command"]["place"]] == "target-place"
    assert list(labels.values()).count("target-place") == 1
    assert ep["attrs"]["success"] is True or ep["attrs"]["success"] == 1
    for t in (0, T // 2, T - 1):  # the stored state reproduces the stored boxes and pixels
        env.restore_state(ep["states"][t])
        np.testing.assert_allclose(env.ground_truth_boxes(), ep["boxes/front"][t], atol=1e-4)
        diff = np.abs(env.camera_image(depth=False)["rgb"].astype(int) - ep["obs/front_image"][t])
        assert diff.mean() < 1.0
    env.close()
    frames = replay_frames(out, 0)
    assert len(frames) == T and frames[0].shape == (32, 32, 3)
    with h5py.File(out) as f:
        assert list(f["mask"]) == ["blocks.red.slot"] and list(f["mask/blocks.red.slot"]) == [b"demo_0"]


def test_action_noise_is_held_per_policy_step_and_spares_the_gripper():
    from skills.action_noise import HOLD_STEPS, ActionNoise

    action = np.array([0.1, -0.2, 0.3, 0.0, 0.0, 0.0, 1.0])
    assert ActionNoise(0.0, seed=1).perturb(action) is action
    noise = ActionNoise(0.3, seed=1)
    executed = np.array([noise.perturb(action) for _ in range(2 * HOLD_STEPS)])
    assert np.all(executed[:, -1] == 1.0) and np.all(np.abs(executed) <= 1.0)
    first, second = executed[:HOLD_STEPS], executed[HOLD_STEPS:]
    assert np.all(first == first[0]) and np.all(second == second[0]) and not np.allclose(first[0], second[0])
    again = ActionNoise(0.3, seed=1)
    np.testing.assert_array_equal(executed, [again.perturb(action) for _ in range(2 * HOLD_STEPS)])


def test_noisy_collection_keeps_the_experts_labels_on_the_perturbed_states():
    """DART: the states leave the clean run's path and every label is the expert's action there."""
    from skills.scripted import ScriptedExpert

    env = make_env("pick-place", robot="ur5e", camera_size=32)
    clean = run_episode(env, "pick-place/red_box/bin1", seed=2, render=False)
    noisy = run_episode(env, "pick-place/red_box/bin1", seed=2, render=False, action_noise=0.2)
    assert noisy.outcome.success
    steps = min(len(clean.steps["states"]), len(noisy.steps["states"]))
    assert not np.allclose(np.asarray(clean.steps["states"][:steps]), np.asarray(noisy.steps["states"][:steps]))
    env.restore_state(noisy.steps["states"][0])
    expert = ScriptedExpert(env, noisy.command)  # replays the expert (still approaching) on the recorded states
    for t in range(12):
        env.restore_state(noisy.steps["states"][t])
        np.testing.assert_allclose(expert.act()[0], noisy.steps["actions"][t], atol=1e-5)
    env.close()


def test_collection_killed_midway_resumes_and_reads_back_whole(tmp_path):
    out = tmp_path / "pp.hdf5"
    cmd = TAMP + ["collect", "--env", "pick-place", "--robot", "panda", "--variations", "1,6",
                  "--episodes", "4", "--no-render", "--seed", "3", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    parts = dataset.parts_dir(out)
    deadline = time.time() + 120
    while not list(parts.glob("demo_*.hdf5")) and time.time() < deadline:
        time.sleep(0.2)
    proc.kill()
    proc.wait()
    kept = len(list(parts.glob("demo_*.hdf5")))
    assert 1 <= kept < 4 and not out.exists()
    (parts / "demo_3.hdf5").write_bytes(b"half-written")  # a torn file must be redone, not trusted
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"{kept} kept from an earlier run" in done.stdout
    info = dataset.summary(out)
    assert info["episodes"] == 4 and info["success_rate"] == 1.0
    assert info["variations"] == {"pick-place/red_box/bin0": 2, "pick-place/green_box/bin1": 2}
    for i in range(4):
        ep = dataset.read_episode(out, i)
        T = ep["attrs"]["num_samples"]
        assert len(ep["actions"]) == len(ep["states"]) == len(ep["obs/robot0_joint_pos"]) == T > 50
        assert (ep["attrs"]["seed"] - (3 * 1_000_003 + i)) % RETRY_SEED_STRIDE == 0
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    assert again.returncode == 0 and "nothing to do" in again.stdout
    for option, value, changed in (("--robot", "ur5e", "env_args"), ("--seed", "4", "seed")):
        i = cmd.index(option) + 1
        done = subprocess.run(cmd[:i] + [value] + cmd[i + 1:], capture_output=True, text=True, timeout=60)
        assert done.returncode == 36, done.stderr
        assert f"a finished dataset collected with other settings ({changed} differ)" in done.stderr
    assert dataset.summary(out)["episodes"] == 4  # untouched


def test_resuming_with_other_settings_is_refused(tmp_path):
    out = tmp_path / "d.hdf5"
    dataset.claim_parts(out, {"env_args": {"robot": "ur5e"}, "seed": 0})
    dataset.claim_parts(out, {"env_args": {"robot": "ur5e"}, "seed": 0})  # the same run again: fine
    done = subprocess.run(TAMP + ["collect", "--robot", "ur5e", "--episodes", "2", "--no-render",
                                  "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 36
    assert "started with other settings (env_args, episodes, variations differ)" in done.stderr


@pytest.mark.parametrize("argv,code,message", [
    (["collect", "info", "missing.hdf5"], 36, "no such dataset"),
    (["collect", "info", "{junk}"], 36, "not a readable HDF5 file"),
    (["collect", "--env", "pick-place", "--variations", "17", "--out", "x.hdf5"], 2, "unknown variation"),
    (["collect", "--cubes", "red,pink,blue", "--out", "x.hdf5"], 2, "distinct cubes named by colour"),
    (["collect", "--episodes", "2", "--no-render", "--out", "."], 36, "a folder, not a dataset file"),
    (["collect", "--episodes", "0", "--out", "x.hdf5"], 2, "finite number > 0"),
    (["collect", "--action-noise", "-0.1", "--out", "x.hdf5"], 2, "finite number >= 0"),
    (["collect", "--action-noise", "nan", "--out", "x.hdf5"], 2, "finite number >= 0"),
    (["collect", "--episodes", "1", "--no-render"], 2, "collect needs --out DATASET.hdf5"),
    (["collect", "replay", "{junk}", "--video", "out.txt"], 2, "--video out.txt: must end in .mp4 or .gif"),
])
def test_collect_bad_input_is_one_line_and_a_distinct_exit_code(tmp_path, argv, code, message):
    junk = tmp_path / "junk.hdf5"
    junk.write_text("not hdf5")
    argv = [a.replace("{junk}", str(junk)) for a in argv]
    done = subprocess.run(TAMP + argv, capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert done.returncode == code
    assert message in done.stderr
    if "finite number" not in message:  # argparse's own errors print the usage first
        lines = [line for line in done.stderr.splitlines() if line.startswith("tamp ")]
        assert len(lines) == 1 and "Traceback" not in done.stderr
    assert not (tmp_path / "x.hdf5").exists()
