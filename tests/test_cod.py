"""The Conditioned Object Detector: shapes, conditioning, learning, checkpoints, resume, scene to facts."""
import numpy as np
import pytest
import torch

from perception.cod.checkpoint import load_detector, save_detector
from perception.cod.config import CODConfig
from perception.cod.data import MAX_BOXES, FrameSet
from perception.cod.model import ConditionedDetector
from perception.cod.train import CODTrainConfig, step_loss, train
from perception.pixels import channels_first
from skills.commands import Command
from tamp.cli import main
from tamp.exitcodes import BAD_CHECKPOINT, BAD_DATASET, BAD_INPUT, USAGE

TINY = dict(width=8, embedding=16, image_size=64, demo_size=32, box_head=32, anchor_sizes=(8, 16),
            picks=("blue", "red"), places=("slot",))
SQUARES = {"red": ((230, 30, 30), (8, 8, 24, 24)), "blue": ((30, 30, 230), (36, 36, 52, 52))}


def synthetic_frames(n=16) -> FrameSet:
    """Images with a red and a blue square, each twice: as variation 'red' (red is the target) and
    as 'blue' (blue is): only the demonstration, a clip tinted by its variation's colour, tells
    which square is the target."""
    rng = np.random.default_rng(0)
    images = np.full((n, 64, 64, 3), 200, np.uint8)
    boxes = np.full((n, MAX_BOXES, 4), np.nan, np.float32)
    labels = np.full((n, MAX_BOXES), -1, np.int8)
    variation = np.array(["blocks/red/slot", "blocks/blue/slot"] * (n // 2))
    for i in range(n):
        shift = rng.integers(-3, 4, 2) if i % 2 == 0 else shift
        for k, (name, (colour, box)) in enumerate(SQUARES.items()):
            x1, y1, x2, y2 = np.array(box) + np.r_[shift, shift]
            images[i, y1:y2, x1:x2] = colour
            boxes[i, k] = (x1, y1, x2, y2)
            labels[i, k] = 0 if f"blocks/{name}/slot" == variation[i] else 1  # target / no-target
    demos = np.stack([np.broadcast_to(np.array(SQUARES[v][0], np.uint8), (4, 32, 32, 3)) for v in ("red", "blue")])
    return FrameSet(images, boxes, labels, np.arange(n), np.ones(n, bool), variation, demos.copy(),
                    np.array(["blocks/red/slot", "blocks/blue/slot"]))


def tiny_model(seed=0, **changes):
    torch.manual_seed(seed)
    return ConditionedDetector(CODConfig(**{**TINY, **changes}))


def clip(frames, k):
    return channels_first(frames.demos[k])[None]


def image(frames, i):
    return channels_first(frames.images[i])[None]


def test_detections_have_torchvision_shapes():
    model = tiny_model().eval()
    frames = synthetic_frames(2)
    embedding = model.embed_demo(clip(frames, 0))
    assert embedding.shape == (1, 16)
    det = model.detect(torch.cat([image(frames, 0), image(frames, 1)]), embedding[0])
    assert len(det) == 2
    for d in det:
        assert d["boxes"].shape[1] == 4 and len(d["boxes"]) == len(d["labels"]) == len(d["scores"])
        assert set(d["labels"].tolist()) <= {1, 2, 3, 4}


def train_tiny(**changes):
    """(a tiny detector trained 100 steps on the synthetic frames, the frames, the step losses)."""
    frames = synthetic_frames()
    model = tiny_model(**changes)
    opt = torch.optim.AdamW(model.parameters(), lr=3e-3)
    groups = [(0, np.array([0, 2, 4, 6])), (1, np.array([1, 3, 5, 7]))]  # the same 4 images, both ways
    model.train()
    losses = []
    for _ in range(100):
        loss = step_loss(model, frames, groups)
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(loss.item())
    return model.eval(), frames, losses


@pytest.fixture(scope="module")
def trained_tiny():
    return train_tiny()


def test_loss_falls_on_a_tiny_dataset(trained_tiny):
    _, _, losses = trained_tiny
    assert np.mean(losses[-5:]) < 0.5 * np.mean(losses[:3])


def test_film_conditioning_changes_the_target_box(trained_tiny):
    """The same image, two demonstrations: the top 'target' box moves from one square to the other."""
    assert_target_follows_the_demonstration(*trained_tiny[:2])


def test_a_detector_conditioned_on_the_read_command_learns_the_same_task():
    model, frames, _ = train_tiny(condition="command")
    with torch.no_grad():
        condition = model.condition(model.embed_demo(torch.cat([clip(frames, 0), clip(frames, 1)])))
    assert condition.shape == (2, 3) and model.film[0].in_features == 3  # 2 picks, 1 place side by side
    assert condition[:, :2].argmax(1).tolist() == [1, 0]  # the red clip read as red, the blue one as blue
    assert_target_follows_the_demonstration(model, frames)
    with pytest.raises(ValueError, match="needs the command heads' vocabulary"):
        tiny_model(condition="command", picks=(), places=())


def test_a_split_detector_reads_the_pick_off_the_first_frames_and_its_target_classes_ignore_the_place(tmp_path):
    model = tiny_model(condition="split", pick_frames=2).eval()
    frames = synthetic_frames(2)
    demo = clip(frames, 0)
    later = demo.clone()
    later[:, 2:] = 1.0 - later[:, 2:]  # frames after the grasp changed
    with torch.no_grad():
        a, b = model.embed_demo(demo), model.embed_demo(later)
        assert a.shape == (1, 32)  # the pick's embedding, then the place's
        assert torch.equal(a[:, :16], b[:, :16]) and not torch.allclose(a[:, 16:], b[:, 16:])
        b = a.clone()
        b[:, 16:] += 3.0  # another place, the same pick
        images = model.head.transform(list(image(frames, 0)))[0].tensors
        proposals = [torch.tensor([[8.0, 8, 24, 24], [36, 36, 52, 52], [4, 30, 30, 60]])]
        logits = []
        for embedding in (a, b):
            maps = {"0": model.features(images, embedding)}
            roi = model.head.roi_heads
            logits.append(roi.box_predictor(roi.box_head(roi.box_roi_pool(maps, proposals, [(64, 64)])))[0])
    assert logits[0].shape == (3, 5)
    assert torch.equal(logits[0][:, :3], logits[1][:, :3])  # background, target, no-target: the pick's alone
    assert (logits[0][:, 3:] - logits[1][:, 3:]).abs().max() > 1e-3  # the place classes read the place
    save_detector(model, tmp_path / "split", {"env": "pick-place"})
    again, _ = load_detector(tmp_path / "split", "pick-place")
    x = torch.cat([image(frames, 0), image(frames, 1)])
    assert torch.equal(again.embed_demo(demo), a)
    for d, e in zip(model.detect(x, a[0]), again.detect(x, a[0])):
        assert torch.equal(d["boxes"], e["boxes"]) and torch.equal(d["scores"], e["scores"])
    with pytest.raises(ValueError, match="pick_frames"):
        tiny_model(condition="split", pick_frames=5)
    for bad in (dict(variant="ctod"), dict(embedding_channels=0)):
        with pytest.raises(ValueError, match="variant cod, embedding_channels > 0"):
            tiny_model(condition="split", **bad)


def test_a_split_detector_learns_the_same_task():
    model, frames, losses = train_tiny(condition="split")
    assert np.mean(losses[-5:]) < 0.5 * np.mean(losses[:3])
    assert_target_follows_the_demonstration(model, frames)


def assert_target_follows_the_demonstration(model, frames):
    tops = []
    for k in (0, 1):
        det = model.detect(image(frames, 8), model.embed_demo(clip(frames, k))[0])[0]
        target = det["boxes"][det["labels"] == 1]
        assert len(target), f"no target box for demonstration {k}"
        tops.append(target[0].numpy())
    red, blue = frames.boxes[8, 0], frames.boxes[8, 1]
    assert np.abs(tops[0] - red).max() < 6 and np.abs(tops[1] - blue).max() < 6


def test_saved_detector_reloads_to_identical_outputs(trained_tiny, tmp_path):
    model, frames, _ = trained_tiny
    save_detector(model, tmp_path / "cod", {"env": "blocks"})
    again, config = load_detector(tmp_path / "cod", "blocks")
    emb = model.embed_demo(clip(frames, 1))[0]
    a, b = model.detect(image(frames, 3), emb)[0], again.detect(image(frames, 3), again.embed_demo(clip(frames, 1))[0])[0]
    assert torch.equal(a["boxes"], b["boxes"]) and torch.equal(a["scores"], b["scores"])
    assert config["model"]["width"] == 8 and config["format"] == "cod/1"
    with pytest.raises(Exception, match="trained on 'blocks', not 'pick-place'"):
        load_detector(tmp_path / "cod", "pick-place")


def test_training_resumes_where_it_stopped(tmp_path, monkeypatch):
    """A run killed after its first epoch, rerun with the same settings, ends bit for bit where an
    uninterrupted run ends."""
    import perception.cod.train as cod_train
    from safetensors.torch import load_file

    frames = synthetic_frames()
    cfg = CODTrainConfig(epochs=2, demos_per_batch=2, frames_per_demo=2, warmup_steps=2, val_fraction=0.25, seed=1)
    real_save = cod_train.save_training_state

    def save_then_die(*args):
        real_save(*args)
        raise KeyboardInterrupt  # the kill, right after epoch 1's state is on disk

    monkeypatch.setattr(cod_train, "save_training_state", save_then_die)
    with pytest.raises(KeyboardInterrupt):
        train(frames, CODConfig(**TINY), cfg, tmp_path / "resumed", {}, progress=False)
    monkeypatch.setattr(cod_train, "save_training_state", real_save)
    summary = train(frames, CODConfig(**TINY), cfg, tmp_path / "resumed", {}, progress=False)
    train(frames, CODConfig(**TINY), cfg, tmp_path / "straight", {}, progress=False)
    a = load_file(str(tmp_path / "resumed" / ".train-state" / "state.safetensors"))
    b = load_file(str(tmp_path / "straight" / ".train-state" / "state.safetensors"))
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
    assert summary["epochs"] == 2 and len(summary["history"]) == 2


def test_the_command_stage_trains_the_demonstration_encoder_alone_and_a_resume_skips_it(tmp_path, monkeypatch):
    """`command_epochs` passes teach the video encoder (max-pooled) and the command heads which
    colour each demonstration picks, before detection; the detection layers keep their weights
    (lr ~ 0 here), and a resumed run does not run the stage again."""
    import perception.cod.train as cod_train

    frames = synthetic_frames()
    cfg = CODTrainConfig(epochs=1, demos_per_batch=2, frames_per_demo=2, warmup_steps=1, lr=1e-12, seed=1,
                         command_epochs=40, command_lr=1e-2)
    start = tiny_model()
    start.config = CODConfig(**TINY, video_pool="max")
    start.reset_video()
    summary = train(frames, start.config, cfg, tmp_path / "run", {}, progress=False, start=start)
    losses = summary["command_losses"]
    assert len(losses) == 40 and losses[-1] < 0.1 * losses[0]
    model, config = load_detector(tmp_path / "run")
    assert config["model"]["video_pool"] == "max"
    with torch.no_grad():
        picks = [model.config.picks[int(model.aux_pick(model.embed_demo(clip(frames, k))).argmax())] for k in (0, 1)]
    assert picks == ["red", "blue"]
    moved = {name for name, w in model.state_dict().items() if not torch.allclose(w, start.state_dict()[name], atol=1e-6)}
    assert moved and all(name.startswith(("video.", "aux_")) for name in moved)

    def rerun(*args, **kwargs):
        raise AssertionError("the command stage ran again on resume")

    monkeypatch.setattr(cod_train, "train_commands", rerun)
    again = train(frames, start.config, CODTrainConfig(**{**cfg.__dict__, "epochs": 2}), tmp_path / "run", {},
                  progress=False)
    assert again["epochs"] == 2 and again["command_losses"] == losses


def test_a_detector_config_written_before_video_pool_reads_as_mean_pooled(tmp_path):
    import json

    save_detector(tiny_model(), tmp_path / "old", {"env": "blocks"})
    config = json.loads((tmp_path / "old" / "config.json").read_text())
    del config["model"]["video_pool"]
    (tmp_path / "old" / "config.json").write_text(json.dumps(config))
    model, _ = load_detector(tmp_path / "old", "blocks")
    assert model.config.video_pool == "mean" and model.video.pool == "mean"
    with pytest.raises(ValueError, match="unknown video_pool 'sum'"):
        CODConfig(**TINY, video_pool="sum")


def test_train_cod_pools_as_its_start_or_the_run_it_resumes_else_max(tmp_path):
    import argparse

    from tamp.commands.train_cod import _pool_of

    args = lambda out, no_resume=False: argparse.Namespace(out=out, no_resume=no_resume)
    assert _pool_of(None, args(tmp_path / "fresh")) == "max"
    save_detector(tiny_model(), tmp_path / "old", {"env": "blocks"})  # a mean-pooled run in OUT
    assert _pool_of(None, args(tmp_path / "old")) == "mean"
    assert _pool_of(None, args(tmp_path / "old", no_resume=True)) == "max"
    start = ConditionedDetector(CODConfig(**TINY, video_pool="max"))
    assert _pool_of(start, args(tmp_path / "old")) == "max"


def test_max_pooling_reads_the_strongest_position_where_mean_pooling_averages():
    """The same weights and clip: the max-pooled embedding is the head of the feature maxima, and
    differs from the mean-pooled one."""
    mean = tiny_model().eval()
    peak = ConditionedDetector(CODConfig(**TINY, video_pool="max")).eval()
    peak.load_state_dict(mean.state_dict())
    frames = clip(synthetic_frames(2), 0)
    with torch.no_grad():
        x = (frames - 0.5) / 0.25
        x = x.permute(0, 2, 1, 3, 4)
        features = peak.video.convs(torch.cat([x, x - x[:, :, :1]], dim=1))
        assert torch.allclose(peak.embed_demo(frames), peak.video.head(features.amax(dim=(2, 3, 4))))
        assert torch.allclose(mean.embed_demo(frames), mean.video.head(features.mean(dim=(2, 3, 4))))
        assert not torch.allclose(peak.embed_demo(frames), mean.embed_demo(frames))


def test_bad_checkpoints_are_one_line(tmp_path, capsys):
    assert main(["eval-cod", "--model", str(tmp_path / "none"), "--env", "blocks"]) == BAD_CHECKPOINT
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "config.json").write_text('{"format": "cod/1", "env": "blocks", "model": {"width": 8}}')
    (bad / "model.safetensors").write_bytes(b"not weights")
    assert main(["eval-cod", "--model", str(bad), "--env", "blocks"]) == BAD_CHECKPOINT
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and "checkpoint folder not found" in err[0] and "corrupt weights" in err[1]


def test_train_cod_refuses_a_dataset_of_the_other_env(tmp_path, capsys):
    assert main(["collect", "--env", "pick-place", "--episodes", "1", "--no-render", "--out",
                 str(tmp_path / "pp.hdf5")]) == 0
    capsys.readouterr()
    code = main(["train-cod", "--env", "blocks", "--data", str(tmp_path / "pp.hdf5"), "--out", str(tmp_path / "m"),
                 "--cache", str(tmp_path / "cache")])
    err = capsys.readouterr().err
    assert code == BAD_DATASET and "a pick-place dataset, not blocks" in err and err.count("\n") == 1
    code = main(["train-cod", "--env", "pick-place", "--data", str(tmp_path / "pp.hdf5"), "--out", str(tmp_path / "m"),
                 "--cache", str(tmp_path / "cache"), "--reinit-video"])
    err = capsys.readouterr().err
    assert code == USAGE and "--reinit-video needs --init-from" in err and err.count("\n") == 1
    save_detector(tiny_model(), tmp_path / "start", {"env": "pick-place"})
    code = main(["train-cod", "--env", "pick-place", "--data", str(tmp_path / "pp.hdf5"), "--out", str(tmp_path / "m"),
                 "--cache", str(tmp_path / "cache"), "--init-from", str(tmp_path / "start"), "--width", "8",
                 "--image-size", "64", "--condition", "command"])
    err = capsys.readouterr().err
    assert code == USAGE and "conditioned on its embedding, not --condition command" in err and err.count("\n") == 1
    code = main(["train-cod", "--env", "pick-place", "--data", str(tmp_path / "pp.hdf5"), "--out", str(tmp_path / "m"),
                 "--cache", str(tmp_path / "cache"), "--variant", "ctod", "--condition", "split"])
    err = capsys.readouterr().err
    assert code == USAGE and "--condition split" in err and err.count("\n") == 1


@pytest.mark.parametrize("goal, message", [("pink on red", "no block 'pink'"), ("red on red", "on itself"),
                                           ("red on green, red on blue", "also asked")])
def test_impossible_goals_are_bad_input(goal, message, capsys):
    code = main(["perceive", "--perception", "ground-truth", "--cubes", "red,green,blue", "--goal", goal])
    err = capsys.readouterr().err
    assert code == BAD_INPUT and message in err and err.count("\n") == 1


def test_perceive_cubes_outside_the_colours_are_a_usage_error(capsys):
    code = main(["perceive", "--perception", "ground-truth", "--cubes", "red,pink,blue"])
    err = capsys.readouterr().err
    assert code == USAGE and err.count("\n") == 1 and "--cubes:" in err and "pink" in err


def test_perceive_prints_the_facts_and_the_problem(capsys):
    assert main(["perceive", "--perception", "ground-truth", "--cubes", "red,green,blue", "--seed", "2",
                 "--goal", "red on green, green on blue"]) == 0
    out = capsys.readouterr().out
    assert "(handempty)" in out and "(:goal (and" in out and "(on red green)" in out and "(on green blue)" in out


def _goal_read_off(out: str) -> list[str]:
    line = next(l for l in out.splitlines() if l.startswith("goal read off the goal image: "))
    return line.split(": ", 1)[1].split(", ")


def test_perceive_reads_the_goal_off_the_image_of_another_arrangement(capsys):
    """--goal-seed: the goal is the on / on-table facts perceived in another random scene of the
    same cubes, and the problem's goal is exactly those facts."""
    assert main(["perceive", "--perception", "ground-truth", "--cubes", "red,green,blue", "--seed", "5"]) == 0
    facts = {line for line in capsys.readouterr().out.splitlines() if line.startswith(("(on ", "(on-table "))}
    assert main(["perceive", "--perception", "ground-truth", "--cubes", "red,green,blue", "--seed", "2",
                 "--goal-seed", "5"]) == 0
    out = capsys.readouterr().out
    goal = _goal_read_off(out)
    start = {line for line in out.split("goal read off")[0].splitlines() if line.startswith(("(on ", "(on-table "))}
    assert set(goal) == facts and len(facts) == 3 and start != facts  # seed 2's arrangement is another
    assert out.split("(:goal (and")[1].split() == [w for f in goal for w in f.split()] + [")))"]


def test_perceive_reads_the_goal_off_the_last_image_of_an_episode(tmp_path, capsys):
    """--goal-step -1: the goal read off an expert episode's last image holds its command."""
    data = tmp_path / "blocks.hdf5"
    assert main(["collect", "--env", "blocks", "--cubes", "red,green,blue", "--variations", "blocks/red/green",
                 "--episodes", "1", "--no-render", "--out", str(data)]) == 0
    capsys.readouterr()
    assert main(["perceive", "--perception", "ground-truth", "--dataset", str(data), "--goal-step", "-1"]) == 0
    out = capsys.readouterr().out
    assert "(on red green)" in _goal_read_off(out) and "(on red green)" in out.split("(:goal (and")[1]
    assert "(on red green)" not in out.split("goal read off")[0]  # the start: red not yet on green


    # a goal image that is no hand-empty state (a step with the cube in the gripper) is bad input
    from perception.ground_truth import ground_truth_facts
    from skills import dataset
    from skills.collect import make_env_from_args

    episode = dataset.read_episode(data, 0)
    env = make_env_from_args(episode["env_args"])
    env.reset()
    for step, state in enumerate(episode["states"]):
        env.restore_state(state)
        if "(holding red)" in ground_truth_facts(env):
            break
    env.close()
    code = main(["perceive", "--perception", "ground-truth", "--dataset", str(data), "--goal-step", str(step)])
    err = capsys.readouterr().err
    assert code == BAD_INPUT and err.count("\n") == 1 and f"--goal-step {step}: the perceived scene:" in err
    code = main(["perceive", "--perception", "ground-truth", "--dataset", str(data), "--goal-step", "100000"])
    out, err = capsys.readouterr()
    assert code == USAGE and err.count("\n") == 1 and "--goal-step 100000: the episode has" in err
    assert out == ""  # refused before the start scene is perceived


def test_perceive_goal_step_needs_a_dataset(capsys):
    code = main(["perceive", "--perception", "ground-truth", "--goal-step", "-1"])
    err = capsys.readouterr().err
    assert code == USAGE and err.count("\n") == 1 and "--goal-step: needs --dataset" in err


def test_scene_to_facts_recovers_the_state_from_boxes_and_depth():
    """Ground-truth boxes + the rendered depth + the camera model give exactly the true state, on
    random 3-6-cube scenes (towers up to 6 high)."""
    import random

    from domains.blocksworld.tabletop import COLOURS
    from perception.ground_truth import ground_truth_facts
    from perception.scene_state import scene_facts
    from skills.sim import make_env

    rng = random.Random(3)
    checked = 0
    for trial in range(4):
        cubes = rng.sample(list(COLOURS), 3 + trial)
        env = make_env("blocks", cubes=cubes, seed=trial)
        for _ in range(3):
            env.reset_settled()
            frame = env.camera_image("front")
            intrinsics, pose = env.camera_model("front")
            boxes = env.ground_truth_boxes("front")[:len(cubes)]
            assert scene_facts(boxes, frame["rgb"], frame["depth"], intrinsics, pose, cubes) == ground_truth_facts(env), env.scene
            checked += 1
        env.close()
    assert checked == 12


def _level(x, y, k):
    from domains.blocksworld.tabletop import CUBE_HALF, TABLE_TOP_Z

    return np.array([x, y, TABLE_TOP_Z + CUBE_HALF + 2 * CUBE_HALF * k])


def test_a_cube_hidden_behind_a_tower_is_filled_in_only_where_certain():
    from perception.scene_state import facts_with_hidden

    cubes = ["red", "green", "blue", "yellow"]
    seen = {"red": _level(0.07, 0, 0), "green": _level(0.07, 0, 1), "blue": _level(-0.07, 0, 1)}
    facts = facts_with_hidden(seen, cubes)  # blue floats: the unseen yellow is under it
    assert {"(on blue yellow)", "(on-table yellow)", "(clear blue)", "(on green red)"} <= facts
    assert "(clear yellow)" not in facts
    seen["blue"] = _level(-0.07, 0, 0)
    facts = facts_with_hidden(seen, cubes)  # nothing lacks a support: yellow is alone on the table
    assert {"(on-table yellow)", "(clear yellow)", "(on-table blue)"} <= facts
    del seen["blue"]
    assert not any("yellow" in f or "blue" in f for f in facts_with_hidden(seen, cubes))  # two unseen: unknown


def test_boxes_are_named_by_the_best_assignment_not_greedily():
    from perception.scene_state import name_boxes

    yellow, magenta = np.zeros((20, 20), bool), np.zeros((20, 20), bool)
    magenta[0:12, :] = True   # the upper cube, mostly inside the lower cube's box too
    yellow[12:16, :] = True   # the lower cube's thin visible strip
    boxes = np.array([[0, 1, 20, 11], [0, 0, 20, 16]], float)  # upper box; lower box, holding more magenta
    # greedily the lower box would take magenta (240 pixels) and leave the upper one unnamed
    assert name_boxes(boxes, {"yellow": yellow, "magenta": magenta}) == {0: "magenta", 1: "yellow"}


def test_init_from_starts_from_the_given_weights(tmp_path):
    frames = synthetic_frames()
    cfg = CODTrainConfig(epochs=1, demos_per_batch=2, frames_per_demo=2, warmup_steps=1, lr=1e-12, seed=1)
    train(frames, CODConfig(**TINY), cfg, tmp_path / "a", {}, progress=False)
    start, _ = load_detector(tmp_path / "a")
    train(frames, start.config, CODTrainConfig(**{**cfg.__dict__, "seed": 2}), tmp_path / "b", {}, progress=False,
          start=start)
    fresh = ConditionedDetector(start.config)
    b, _ = load_detector(tmp_path / "b")
    for (name, w), w0, wf in zip(b.state_dict().items(), start.state_dict().values(), fresh.state_dict().values()):
        assert torch.allclose(w, w0, atol=1e-6), name  # lr ~ 0: still the start's weights
    assert not all(torch.equal(w0, wf) for w0, wf in zip(start.state_dict().values(), fresh.state_dict().values()))


def test_a_free_slot_command_has_every_slot_free_at_the_start_as_its_place():
    from perception.cod.data import episode_labels
    from skills.episodes import object_labels
    from skills.sim import make_env

    env = make_env("blocks", cubes=["red", "green", "blue"], seed=0)
    try:
        env.set_scene([["red"], ["green", "blue"]], ["slot0", "slot1"])  # red alone on slot0
        env.reset()
        first = env.flat_state()
        attrs = {"variation": "blocks/red/slot", "labels": object_labels(env, Command("blocks", "red", "slot3"))}
        env.set_object_pose("red", (0.0, 0.0, 1.1))  # a later frame: red lifted, slot0 empty
        labels = dict(zip(env.object_names(), episode_labels(env, first, attrs)))
        assert {n for n, l in labels.items() if l == "target-place"} == {"slot2", "slot3", "slot4", "slot5"}
        assert labels["slot0"] == labels["slot1"] == "no-target-place"  # red's own slot was not free
        assert labels["red"] == "target" and {labels["green"], labels["blue"]} == {"no-target"}
        cube_attrs = {"variation": "blocks/red/green", "labels": object_labels(env, Command("blocks", "red", "green"))}
        assert episode_labels(env, first, cube_attrs) == cube_attrs["labels"]
    finally:
        env.close()


def test_a_place_counts_when_it_overlaps_any_of_its_true_boxes():
    from perception.cod.evaluate import ClassScore

    score = ClassScore()
    truths = np.array([[0, 0, 10, 10], [20, 0, 30, 10]], float)
    score.add(np.array([20, 0, 30, 10.0]), truths, reaching=False)  # the second free slot
    score.add(np.array([40, 0, 50, 10.0]), truths, reaching=True)   # neither
    score.add(None, truths, reaching=True)
    s = score.summary()
    assert (score.tp, score.fp, score.fn, score.fp_reaching) == (1, 1, 1, 1)
    assert s["precision@0.5"] == 0.5 and s["recall@0.5"] == 0.5 and s["iou_avg"] == 0.5


def test_the_command_heads_reading_counts_the_pick_and_the_place_apart():
    from types import SimpleNamespace

    from perception.cod.evaluate import _command_read_right

    model = SimpleNamespace(config=SimpleNamespace(picks=("blue_box", "red_box"), places=("bin0", "bin1")),
                            read_command=lambda e: (torch.tensor([1]), torch.tensor([0])))  # red_box, bin0
    assert _command_read_right(model, torch.zeros(4), "pick-place/red_box/bin1").tolist() == [1, 0]
    assert _command_read_right(model, torch.zeros(4), "pick-place/blue_box/bin0").tolist() == [0, 1]


def test_the_first_frame_is_scored_apart_as_well_as_with_the_rest():
    from types import SimpleNamespace

    from perception.cod.config import COD_CLASSES
    from perception.cod.evaluate import ClassScore, score_frames

    target = COD_CLASSES.index("target")
    right, wrong = [0.0, 0, 10, 10], [50.0, 50, 60, 60]
    boxes_by_frame = iter([right, wrong, wrong])  # the detector is right on the first frame only
    model = SimpleNamespace(config=SimpleNamespace(classes=["target"]), detect=lambda image, embedding: [
        {"boxes": torch.tensor([next(boxes_by_frame)]), "labels": torch.tensor([1]), "scores": torch.tensor([0.9])}])
    truth = np.array([[right]] * 3)
    scores, first = {"target": ClassScore()}, {"target": ClassScore()}
    score_frames(model, np.zeros((3, 8, 8, 3), np.uint8), truth, np.full((3, 1), target), [1, 1, 0], None,
                 scores, first)
    assert (scores["target"].tp, scores["target"].fp) == (1, 2)
    assert (first["target"].tp, first["target"].fp) == (1, 0)


def test_a_choice_of_variations_draws_only_those_and_all_draws_as_before():
    import random

    from perception.cod.evaluate import draw_variation
    from skills.commands import variations

    every = variations("pick-place")
    chosen = [every[0], every[15]]
    assert {draw_variation(random.Random(s), "pick-place", (), chosen) for s in range(40)} == set(chosen)
    a, b = random.Random(3), random.Random(3)  # 'all' keeps the seeds' episodes of the shipped results
    assert [draw_variation(a, "pick-place", (), None) for _ in range(20)] == [b.choice(every) for _ in range(20)]
    cubes = ("red", "cyan", "blue")
    assert draw_variation(random.Random(1), "blocks", cubes, None) in variations("blocks", cubes)


def test_eval_cod_prints_the_documented_keys_and_draws_the_first_episode(trained_tiny, tmp_path, capsys):
    import json

    import imageio.v2 as imageio

    model, _, _ = trained_tiny
    save_detector(model, tmp_path / "cod", {"env": "blocks"})
    assert main(["eval-cod", "--model", str(tmp_path / "cod"), "--env", "blocks", "--episodes", "1",
                 "--frames", "2", "--json", "--image", str(tmp_path / "sheet.png")]) == 0
    result = json.loads(capsys.readouterr().out)
    for name in ("target", "target-place"):
        assert {"precision@0.5", "recall@0.5", "iou_avg"} <= set(result[name])
        assert result[name]["frames"] == 2  # each frame holds one target and at least one place
        assert result["first_frame"][name]["frames"] == 1  # the episode's first frame, scored apart too
    assert result["ms_per_frame"] > 0 and result["frames"] == 2
    assert imageio.imread(tmp_path / "sheet.png").shape == (2 * 192, 4 * 192, 3)  # 4 demo frames; 2 frames
