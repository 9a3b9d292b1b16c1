"""The OCCP / MOSAIC control heads: the discretised logistic mixture's likelihood and sampling."""
import math

import numpy as np
import pytest
import torch

from conftest import REPO, TINY_POLICY
from skills.policy import mixture
from skills.policy.occp.config import VARIANTS
from skills.policy.occp.feeds import batch_of


def params(logits, means, log_scales):
    """(1, D, 3K) parameters from per-dimension lists."""
    return torch.tensor([[[*l, *m, *s] for l, m, s in zip(logits, means, log_scales)]], dtype=torch.float64)


def sigmoid(x):
    return 1 / (1 + math.exp(-x))


def test_one_logistic_gives_the_cdf_mass_of_the_bin():
    p = params([[0.0]], [[0.2]], [[math.log(0.5)]])
    half = 1 / 255
    for a in (0.0, 0.2, -0.6):
        expected = sigmoid((a + half - 0.2) / 0.5) - sigmoid((a - half - 0.2) / 0.5)
        got = mixture.log_prob(p, torch.tensor([[a]], dtype=torch.float64)).exp().item()
        assert got == pytest.approx(expected, rel=1e-9)
    assert mixture.log_prob(p, torch.tensor([[-1.0]], dtype=torch.float64)).exp().item() == \
        pytest.approx(sigmoid((-1 + half - 0.2) / 0.5), rel=1e-9)
    assert mixture.log_prob(p, torch.tensor([[1.0]], dtype=torch.float64)).exp().item() == \
        pytest.approx(1 - sigmoid((1 - half - 0.2) / 0.5), rel=1e-9)


def test_the_bins_sum_to_one_and_the_mixture_weights_its_components():
    torch.manual_seed(0)
    p = torch.randn(1, 3, 3 * 4, dtype=torch.float64)
    centres = torch.linspace(-1, 1, 256, dtype=torch.float64)
    total = sum(mixture.log_prob(p, c.repeat(1, 3)).exp() for c in centres)
    assert torch.allclose(total, torch.ones(1, 3, dtype=torch.float64), atol=1e-9)
    two = params([[math.log(0.25), math.log(0.75)]], [[-0.5, 0.5]], [[-2.0, -2.0]])
    a = torch.tensor([[0.5]], dtype=torch.float64)
    one = lambda m: mixture.log_prob(params([[0.0]], [[m]], [[-2.0]]), a).exp()
    assert mixture.log_prob(two, a).exp().item() == pytest.approx((0.25 * one(-0.5) + 0.75 * one(0.5)).item())


def test_the_loss_is_the_mean_negative_log_likelihood_summed_over_dimensions():
    p = torch.randn(5, 7, 3 * 2)
    a = torch.rand(5, 7) * 2 - 1
    assert mixture.nll(p, a).item() == pytest.approx(-mixture.log_prob(p, a).sum(1).mean().item(), rel=1e-6)


def test_samples_follow_the_weights_and_the_mode_is_the_heaviest_mean():
    p = params([[math.log(0.2), math.log(0.8)]], [[-0.5, 0.5]], [[-6.0, -6.0]]).float().expand(20_000, 1, 6)
    draws = mixture.sample(p, torch.Generator().manual_seed(1))
    share_high = (draws > 0).float().mean().item()
    assert share_high == pytest.approx(0.8, abs=0.02)
    assert draws[draws > 0].mean().item() == pytest.approx(0.5, abs=0.01)
    assert mixture.mode(p[:1]).item() == pytest.approx(0.5)
    assert draws.min() >= -1 and draws.max() <= 1


def test_the_mean_weighs_the_component_means_and_leaves_a_split_state():
    """Labels split 0.6 / 0.4 between holding (0) and descending (-0.6): the mode holds, the mean
    moves by the weighted sum; a lone component's mean is its mean; clipped at the edges."""
    p = params([[math.log(0.6), math.log(0.4)], [0.0, -30.0], [0.0, 0.0]],
               [[0.0, -0.6], [0.3, 0.9], [1.5, 2.5]], [[-4.0, -4.0]] * 3)
    assert mixture.mode(p)[0].tolist() == pytest.approx([0.0, 0.3, 1.0])
    assert mixture.mean(p)[0].tolist() == pytest.approx([-0.24, 0.3, 1.0])


def test_the_mass_above_a_threshold_is_the_weighted_logistic_tail():
    """A binary command is decided by P(a > 0): sigma((mu - t) / s) per component, weighted."""
    p = params([[math.log(0.25), math.log(0.75)]], [[-0.5, 0.2]], [[0.0, math.log(0.1)]])
    expected = 0.25 * (1 / (1 + math.exp(0.5))) + 0.75 * (1 / (1 + math.exp(-2.0)))
    assert mixture.mass_above(p).item() == pytest.approx(expected)
    draws = mixture.sample(p.float().expand(40_000, 1, 6), torch.Generator().manual_seed(2))
    assert (draws > 0).float().mean().item() == pytest.approx(expected, abs=0.01)


def tiny_batch(n=4, per_demo=2, seed=0):
    g = torch.Generator().manual_seed(seed)
    return {"images": torch.rand(n, 3, 32, 32, generator=g), "demos": torch.rand(n // per_demo, 2, 3, 16, 16, generator=g),
            "per_demo": torch.full((n // per_demo,), per_demo), "boxes": torch.rand(n, 2, 4, generator=g),
            "proprio": torch.randn(n, 15, generator=g), "placing": torch.tensor([False, True] * (n // 2)),
            "actions": torch.rand(n, 7, generator=g) * 2 - 1}


def fitted_losses(net, batch, steps=40) -> list[float]:
    """The behaviour-cloning loss of each of `steps` Adam steps (lr 3e-3) of `net` on `batch`."""
    opt = torch.optim.Adam(net.parameters(), lr=3e-3)
    losses = []
    for _ in range(steps):
        loss = net.loss(batch)
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(loss.item())
    return losses


@pytest.mark.parametrize("variant", VARIANTS)
def test_every_variant_builds_and_a_few_steps_lower_its_loss(variant):
    """(-gt-bb variants have the network of their base; only their boxes' source differs.)"""
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.model import PolicyNet

    torch.manual_seed(0)
    net = PolicyNet(PolicyConfig(variant=variant, **TINY_POLICY))
    batch = tiny_batch()
    losses = fitted_losses(net, batch)
    assert losses[-1] < 0.9 * losses[0]
    tokens = net.backbone.demo_tokens(batch["demos"][:1])
    assert tokens.shape == (1, 2 * 1, 16)  # 2 frames of (16 / 16)^2 tokens
    params = net(batch["images"][:1], tokens, batch["boxes"][:1], batch["proprio"][:1], batch["placing"][:1])
    assert params.shape == (1, 7, 3 * 3)


def test_demonstration_frames_larger_than_the_default_give_more_tokens_and_still_train():
    """demo_size 32 (twice TINY_POLICY's 16): (32 / 16)^2 = 4 tokens a frame; a side that is no
    multiple of the stride is refused by the configuration."""
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.model import PolicyNet

    torch.manual_seed(0)
    net = PolicyNet(PolicyConfig(variant="mosaic", **{**TINY_POLICY, "demo_size": 32}))
    batch = tiny_batch()
    batch["demos"] = torch.rand(2, 2, 3, 32, 32, generator=torch.Generator().manual_seed(1))
    assert net.backbone.demo_pos.shape == (2, 4, 16)  # a position per token, not one broadcast over them
    assert net.backbone.demo_tokens(batch["demos"][:1]).shape == (1, 2 * 4, 16)
    losses = fitted_losses(net, batch)
    assert losses[-1] < 0.9 * losses[0]
    with pytest.raises(ValueError, match="multiples of 16"):
        PolicyConfig(demo_size=40)


def test_only_mosaic_defaults_to_a_batch_norm_and_a_checkpoint_saved_before_the_option_loads_a_layer_norm(tmp_path):
    import json

    from skills.policy.occp.checkpoint import load_policy, save_policy
    from skills.policy.occp.config import VARIANTS, PolicyConfig
    from skills.policy.occp.model import BatchEmbeddingNorm, PolicyNet

    assert [v for v in VARIANTS if PolicyConfig(variant=v).embedding_norm == "batch"] == ["mosaic"]
    assert isinstance(PolicyNet(PolicyConfig(variant="mosaic", **TINY_POLICY)).backbone.out_norm, BatchEmbeddingNorm)
    save_policy(PolicyNet(PolicyConfig(variant="mosaic", embedding_norm="layer", **TINY_POLICY)), tmp_path, {})
    config = json.loads((tmp_path / "config.json").read_text())
    del config["model"]["embedding_norm"]
    (tmp_path / "config.json").write_text(json.dumps(config))
    assert isinstance(load_policy(tmp_path)[0].backbone.out_norm, torch.nn.LayerNorm)
    with pytest.raises(ValueError, match="unknown embedding norm 'group'"):
        PolicyConfig(embedding_norm="group")


def test_a_batch_normed_embedding_trains_and_at_test_each_sample_is_its_own_batch():
    """With embedding_norm "batch": a few steps lower the loss (a one-sample training batch too,
    by the running statistics), and in eval mode a batch's outputs are each sample's alone."""
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.model import PolicyNet

    torch.manual_seed(0)
    net = PolicyNet(PolicyConfig(variant="mosaic", embedding_norm="batch", **TINY_POLICY))
    b = tiny_batch()
    losses = fitted_losses(net, b)
    assert losses[-1] < 0.9 * losses[0]
    tokens = net.backbone.demo_tokens(b["demos"]).repeat_interleave(b["per_demo"], dim=0)
    norm = net.backbone.out_norm
    running = norm.running_mean.clone()
    one = net.backbone(b["images"][:1], tokens[:1])  # training mode, one sample: the running statistics
    assert torch.equal(norm.running_mean, running)
    net.eval()
    assert torch.allclose(one, net.backbone(b["images"][:1], tokens[:1]), atol=1e-6)
    with torch.no_grad():
        together = net.backbone(b["images"], tokens)
        alone = torch.cat([net.backbone(b["images"][i:i + 1], tokens[i:i + 1]) for i in range(len(tokens))])
    assert torch.allclose(together, alone, atol=1e-5)
    assert together.std(0).mean() > 0.1  # not one embedding for every sample


@pytest.mark.parametrize("variant", ["mosaic-p", "mosaic-cod-p"])
def test_with_demo_in_control_the_last_demonstration_frame_is_read_out_beside_the_agent_frame(variant):
    """The control embedding is [agent read-out, last demonstration frame's read-out], both after
    the attention layers: with them, a change of the first demonstration frame reaches both halves;
    with them taken out, the first half sees no demonstration and the second only its last frame.
    The network trains (a few steps lower its loss)."""
    from torch import nn

    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.model import PolicyNet

    torch.manual_seed(0)
    net = PolicyNet(PolicyConfig(variant=variant, demo_in_control=True, **TINY_POLICY))
    e, b = net.config.embedding, tiny_batch()
    assert net.config.control_dim == 2 * e
    bb = net.backbone
    tokens = bb.demo_tokens(b["demos"]).repeat_interleave(b["per_demo"], dim=0)
    first_frame_changed = tokens.clone()
    first_frame_changed[:, 0] = torch.randn(tokens.shape[0], tokens.shape[2])  # frame 0's one token (16 px)
    z, z_changed = bb(b["images"], tokens), bb(b["images"], first_frame_changed)
    assert (z[:, :e] - z_changed[:, :e]).abs().max() > 1e-3 and (z[:, e:] - z_changed[:, e:]).abs().max() > 1e-3
    bb.attention = nn.Identity()
    z = bb(b["images"], tokens)
    agent = bb.token_proj(bb.encoder(b["images"]) + bb.agent_pos)
    assert torch.allclose(z[:, :e], bb.out_norm(bb.readout(agent.flatten(1))), atol=1e-6)
    last = bb.token_proj(tokens[:, -bb.demo_frame_tokens:])
    assert torch.allclose(z[:, e:], bb.demo_readout(last.flatten(1)), atol=1e-6)
    assert torch.equal(bb(b["images"], first_frame_changed), z)
    losses = fitted_losses(PolicyNet(net.config), b)
    assert losses[-1] < 0.9 * losses[0]


@pytest.mark.parametrize("demo_in_control, embedding_norm", [(False, "layer"), (True, "layer"), (True, "batch")])
def test_a_saved_policy_loads_with_the_weights_and_input_statistics_it_was_saved_with(tmp_path, demo_in_control,
                                                                                        embedding_norm):
    """save_policy / load_policy: the loaded network (its control modules' input statistics and a
    BatchNorm's running statistics included) gives bit for bit the outputs of the one in memory."""
    from skills.policy.occp.checkpoint import load_policy, save_policy
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.model import PolicyNet

    torch.manual_seed(0)
    net = PolicyNet(PolicyConfig(variant="mosaic-cod-p", demo_in_control=demo_in_control,
                                 embedding_norm=embedding_norm, **TINY_POLICY))
    b = tiny_batch()
    fitted_losses(net, b)  # moves a BatchNorm's running statistics off their start
    net.eval()
    net.standardise_inputs(b["boxes"] * 3 + 1, b["proprio"] * 2 - 1)  # statistics that are not identity
    save_policy(net, tmp_path / "p", {"env": "pick-place"})
    loaded, config = load_policy(tmp_path / "p", "pick-place")
    assert config["model"] == net.config.to_dict()
    assert net.state_dict().keys() == loaded.state_dict().keys()
    assert all(torch.equal(v, loaded.state_dict()[k]) for k, v in net.state_dict().items())
    tokens = net.backbone.demo_tokens(b["demos"]).repeat_interleave(2, 0)
    args = (b["images"], tokens, b["boxes"], b["proprio"], b["placing"])
    with torch.no_grad():
        assert torch.equal(net(*args), loaded(*args))


def test_the_placing_module_alone_sees_the_place_box():
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.model import PolicyNet

    torch.manual_seed(0)
    net = PolicyNet(PolicyConfig(variant="mosaic-cod", **TINY_POLICY)).eval()
    b = tiny_batch(2)
    tokens = net.backbone.demo_tokens(b["demos"][:1]).repeat(2, 1, 1)
    moved = b["boxes"].clone()
    moved[:, 1] += 0.3  # another place box
    reaching, placing = torch.tensor([False, False]), torch.tensor([True, True])
    with torch.no_grad():
        same = net(b["images"], tokens, b["boxes"], placing=reaching), net(b["images"], tokens, moved, placing=reaching)
        differ = net(b["images"], tokens, b["boxes"], placing=placing), net(b["images"], tokens, moved, placing=placing)
    assert torch.equal(*same) and not torch.allclose(*differ)


def test_the_enable_signal_latches_at_the_first_gripper_close():
    import numpy as np

    from skills.policy.occp.enable import EnableSignal, placing_labels

    signal = EnableSignal()
    seen = [signal.update([0, 0, 0, 0, 0, 0, g]) for g in (-1, -1, 1, -1, -1)]
    assert seen == [False, False, True, True, True]
    assert placing_labels(np.array([-1, -1, 1, 1, -1, -1])).tolist() == [False, False, False, True, True, True]
    assert not placing_labels(np.array([-1, -1])).any()


def test_variant_names_parse_and_bad_ones_are_refused():
    from skills.policy.occp.config import VARIANTS, parse_variant

    assert parse_variant("mosaic-cod-gt-bb-p") == ("mosaic-cod", True, True)
    assert parse_variant("mosaic") == ("mosaic", False, False)
    assert len(VARIANTS) == 10
    for bad in ("mosaic-gt-bb", "occp", "mosaic-cod-p-gt-bb"):
        with pytest.raises(ValueError, match="unknown policy variant"):
            parse_variant(bad)


def test_the_grasp_phase_trains_both_modules_and_nothing_else_is_repeated():
    from skills.policy.occp.data import grasp_for_both_modules
    from skills.policy.occp.enable import placing_labels, reaching_also
    from skills.scripted import PHASES

    phases = np.array([PHASES.index(p) for p in ["approach"] * 3 + ["descend"] * 2 + ["grasp"] * 3 + ["lift"] * 2])
    gripper = np.where(phases >= PHASES.index("grasp"), 1, -1)
    placing = placing_labels(gripper)
    assert placing.tolist() == [False] * 6 + [True] * 4  # the first close (step 5) is the reaching module's
    assert np.flatnonzero(reaching_also(placing, phases)).tolist() == [6, 7]
    steps = synthetic_steps()
    steps.phase[:] = PHASES.index("lift")
    steps.phase[[4, 5]] = PHASES.index("grasp")  # placing samples of episode 1 (3 per episode, the last 2 placing)
    steps.phase[[0]] = PHASES.index("grasp")     # a reaching sample: not repeated
    both, boxes = grasp_for_both_modules(steps, steps.boxes)
    assert len(both) == len(steps) + 2 and boxes.shape == (len(steps) + 2, 2, 4)
    np.testing.assert_array_equal(both.images[-2:], steps.images[[4, 5]])
    assert both.placing[-2:].tolist() == [False, False] and both.placing[:len(steps)].tolist() == steps.placing.tolist()
    assert both.episode[-2:].tolist() == [1, 1] and both.demos is steps.demos


def test_step_labels_average_the_arm_and_take_the_last_gripper_command():
    import numpy as np

    from skills.policy.occp.data import step_labels

    actions = np.zeros((10, 7), np.float32)
    actions[:, 0] = np.arange(10) / 10
    actions[:, -1] = [-1, -1, -1, 1, 1, 1, 1, 1, -1, -1]
    starts, labels = step_labels(actions, 4)
    assert starts.tolist() == [0, 4, 8]
    assert np.allclose(labels[:, 0], [0.15, 0.55, 0.85])  # mean of steps 0-3, 4-7, 8-9
    assert labels[:, -1].tolist() == [1, 1, -1]  # the gripper at steps 3, 7, 9


def synthetic_steps(n=24, seed=0):
    """Two variations, 4 episodes each of n / 8 samples, and two demonstrations per variation."""
    import numpy as np

    from skills.policy.occp.data import PolicySteps

    rng = np.random.default_rng(seed)
    per = n // 8
    return PolicySteps(
        images=rng.integers(0, 255, (n, 32, 32, 3), dtype=np.uint8),
        boxes=rng.random((n, 2, 4), dtype=np.float32), proprio=rng.standard_normal((n, 15)).astype(np.float32),
        actions=rng.uniform(-1, 1, (n, 7)).astype(np.float32), placing=np.arange(n) % per >= per // 2,
        phase=np.where(np.arange(n) % per >= per // 2, 4, 0).astype(np.int8),
        episode=np.repeat(np.arange(8), per), step=np.tile(np.arange(per) * 4, 8),
        variation=np.repeat(["blocks/red/green", "blocks/green/slot"] * 4, per),
        demos=rng.integers(0, 255, (4, 2, 16, 16, 3), dtype=np.uint8),
        demo_variation=np.array(["blocks/red/green", "blocks/green/slot"] * 2))


def test_held_out_variations_are_the_whole_validation_split_and_absent_from_training():
    """`holdout_variations` (Table 3.12's training without some variations): every sample of the
    held-out variation is validation, none of it is trained on, and no demonstration group of
    the training batches is of it."""
    from skills.demo_groups import make_groups, split_episodes
    from skills.policy.occp.config import PolicyTrainConfig

    steps = synthetic_steps()
    train_idx, val_idx = split_episodes(steps, PolicyTrainConfig(holdout_variations=["blocks/green/slot"]))
    assert np.array_equal(val_idx, np.flatnonzero(steps.variation == "blocks/green/slot"))
    assert np.array_equal(train_idx, np.flatnonzero(steps.variation == "blocks/red/green"))
    groups = make_groups(steps, train_idx, 2, np.random.default_rng(0))
    assert {steps.demo_variation[d] for d, _ in groups} == {"blocks/red/green"}


def train_killed_then_resumed(monkeypatch, train, out):
    """`train(out)` killed right after its first epoch's state is on disk, then run again (resuming);
    the second run's summary."""
    import skills.policy.occp.train as policy_train

    real_save = policy_train.save_training_state

    def save_then_die(*args):
        real_save(*args)
        raise KeyboardInterrupt  # the kill

    monkeypatch.setattr(policy_train, "save_training_state", save_then_die)
    with pytest.raises(KeyboardInterrupt):
        train(out)
    monkeypatch.setattr(policy_train, "save_training_state", real_save)
    return train(out)


def training_states(*outs) -> list[dict]:
    from safetensors.torch import load_file

    return [load_file(str(out / ".train-state" / "state.safetensors")) for out in outs]


def test_policy_training_resumes_where_it_stopped_and_reloads_identically(tmp_path, monkeypatch):
    import skills.policy.occp.train as policy_train
    from skills.policy.occp.checkpoint import load_policy
    from skills.policy.occp.config import PolicyConfig, PolicyTrainConfig

    steps = synthetic_steps()
    model_cfg = PolicyConfig(variant="mosaic-cod", **TINY_POLICY)
    cfg = PolicyTrainConfig(epochs=2, demos_per_batch=2, steps_per_demo=2, warmup_steps=2, val_fraction=0.25,
                            seed=1)
    train = lambda out: policy_train.train(steps, steps.boxes, model_cfg, cfg, out, {"env": "blocks"}, progress=False)
    summary = train_killed_then_resumed(monkeypatch, train, tmp_path / "resumed")
    train(tmp_path / "straight")
    a, b = training_states(tmp_path / "resumed", tmp_path / "straight")
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
    assert summary["epochs"] == 2 and len(summary["history"]) == 2
    net, config = load_policy(tmp_path / "straight", "blocks")
    again, _ = load_policy(tmp_path / "straight", "blocks")
    batch = batch_of(steps, [(0, [0, 1])], steps.boxes)
    tokens = net.backbone.demo_tokens(batch["demos"]).repeat(2, 1, 1)
    with torch.no_grad():
        args = (batch["images"], tokens, batch["boxes"], batch["proprio"], batch["placing"])
        assert torch.equal(net(*args), again(*args))
    assert config["format"] == "occp/3" and config["model"]["variant"] == "mosaic-cod"
    with pytest.raises(Exception, match="trained on 'blocks', not 'pick-place'"):
        load_policy(tmp_path / "straight", "pick-place")


def test_training_only_the_placing_module_leaves_the_rest_as_it_was_and_resumes(tmp_path, monkeypatch):
    """`modules=["place"]`: the backbone and the reaching module keep their weights bit for bit, the
    placing module's training loss falls, and a run killed after epoch 1 ends as a straight run."""
    import skills.policy.occp.train as policy_train
    from skills.policy.occp.checkpoint import load_policy
    from skills.policy.occp.config import PolicyConfig, PolicyTrainConfig
    from skills.policy.occp.model import PolicyNet

    steps = synthetic_steps()
    torch.manual_seed(0)
    start = PolicyNet(PolicyConfig(variant="mosaic-cod", **TINY_POLICY))
    cfg = PolicyTrainConfig(epochs=6, demos_per_batch=2, steps_per_demo=4, lr=3e-3, warmup_steps=1,
                            val_fraction=0.25, seed=1, modules=["place"])
    with pytest.raises(ValueError, match="needs a trained policy"):
        policy_train.train(steps, steps.boxes, start.config, cfg, tmp_path / "x", {}, progress=False)
    summary = policy_train.train(steps, steps.boxes, start.config, cfg, tmp_path / "straight", {"env": "blocks"},
                                 progress=False, start=start)
    net, config = load_policy(tmp_path / "straight", "blocks")
    before, after = start.state_dict(), net.state_dict()
    changed = {k for k in before if not torch.equal(before[k], after[k])}
    assert changed and all(k.startswith("control.place.") for k in changed)
    assert "control.place.net.0.weight" in changed
    losses = [h["train_loss"] for h in summary["history"]]
    assert losses[-1] < losses[0]
    assert config["training"]["modules"] == ["place"]
    real_save = policy_train.save_training_state

    def save_then_die(*args):
        real_save(*args)
        raise KeyboardInterrupt

    monkeypatch.setattr(policy_train, "save_training_state", save_then_die)
    with pytest.raises(KeyboardInterrupt):
        policy_train.train(steps, steps.boxes, start.config, cfg, tmp_path / "resumed", {"env": "blocks"},
                           progress=False, start=start)
    epochs_run = []
    monkeypatch.setattr(policy_train, "save_training_state",
                        lambda *args: (epochs_run.append(args[-1]["epoch"]), real_save(*args)))
    policy_train.train(steps, steps.boxes, start.config, cfg, tmp_path / "resumed", {"env": "blocks"},
                       progress=False, start=start)
    assert epochs_run == [2, 3, 4, 5, 6]
    a, b = training_states(tmp_path / "resumed", tmp_path / "straight")
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def test_the_embedding_feed_scores_what_the_frame_feed_scores_and_refits_a_one_module_policy(tmp_path):
    """The validation loss on cached control embeddings equals the whole network's on the frames
    (the same demonstrations), and `mosaic`'s one module refits alone."""
    import skills.policy.occp.train as policy_train
    from skills.demo_groups import split_episodes
    from skills.policy.occp.config import PolicyConfig, PolicyTrainConfig
    from skills.policy.occp.feeds import EmbeddingFeed, FrameFeed
    from skills.policy.occp.model import PolicyNet

    steps = synthetic_steps()
    torch.manual_seed(0)
    net = PolicyNet(PolicyConfig(variant="mosaic-cod", **TINY_POLICY))
    cfg = PolicyTrainConfig(demos_per_batch=2, steps_per_demo=4, val_fraction=0.25, seed=1, modules=["place"])
    train_idx, val_idx = split_episodes(steps, cfg)
    frames = FrameFeed(net, steps, steps.boxes, cfg, train_idx, val_idx).val_loss()
    embedded = EmbeddingFeed(net, steps, steps.boxes, cfg, train_idx, val_idx, progress=False).val_loss()
    assert embedded == pytest.approx(frames, rel=1e-5)
    mosaic = PolicyNet(PolicyConfig(variant="mosaic", **TINY_POLICY))
    cfg = PolicyTrainConfig(epochs=1, demos_per_batch=2, steps_per_demo=4, warmup_steps=1, seed=1, modules=["control"])
    policy_train.train(steps, steps.boxes, mosaic.config, cfg, tmp_path / "m", {"env": "blocks"}, progress=False,
                       start=mosaic)
    from skills.policy.occp.checkpoint import load_policy
    after = load_policy(tmp_path / "m", "blocks")[0].state_dict()
    changed = {k for k, v in mosaic.state_dict().items() if not torch.equal(v, after[k])}
    assert changed and all(k.startswith("control.control.") for k in changed)


@pytest.mark.parametrize("argv, code, message", [
    (["--variant", "mosaic-cod"], 2, "is fed the detector's boxes: give --cod DIR"),
    (["--variant", "mosaic-cod", "--cod", "{tmp}/none"], 35, "checkpoint folder not found"),
    (["--variant", "mosaic-cod", "--cod", "{repo}/checkpoints/cod-blocks", "--demo-size", "32"], 2,
     "--demo-size 32: the detector {repo}/checkpoints/cod-blocks takes demonstration frames of 64"),
    (["--variant", "mosaic-cod-gt-bb", "--env", "pick-place"], 36, "a blocks dataset, not pick-place"),
    (["--variant", "mosaic-cod-gt-bb", "--cod", "{tmp}/none"], 2, "sees no detector boxes: --cod is for the others"),
    (["--variant", "mosaic-cod-gt-bb", "--modules", "place"], 2, "--modules trains some modules on a trained backbone"),
    (["--variant", "mosaic-p", "--place-box", "held"], 2, "sees no detector boxes: --place-box is for the others"),
    (["--variant", "mosaic-cod-gt-bb", "--only-boxed-places"], 2, "--only-boxed-places is for the others"),
    (["--variant", "mosaic-p", "--modules", "control", "--inverse-weight", "1"], 2,
     "--inverse-weight / --contrastive-weight train the backbone: not with --modules"),
])
def test_train_policy_bad_input_is_one_line_before_any_rendering(tmp_path, capsys, argv, code, message):
    from tamp.cli import main

    data = tmp_path / "d.hdf5"
    assert main(["collect", "--episodes", "1", "--no-render", "--out", str(data)]) == 0
    capsys.readouterr()
    argv = [a.replace("{tmp}", str(tmp_path)).replace("{repo}", str(REPO)) for a in argv]
    message = message.replace("{repo}", str(REPO))
    env = [] if "--env" in argv else ["--env", "blocks"]
    assert main(["train-policy", *env, *argv, "--data", str(data), "--out", str(tmp_path / "p"),
                 "--cache", str(tmp_path / "cache")]) == code
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err
    assert not (tmp_path / "cache").exists() and not (tmp_path / "p").exists()


@pytest.mark.parametrize("argv, code, message", [
    (["--policy", "{tmp}/none", "--env", "blocks"], 35, "checkpoint folder not found"),
    (["--policy", "{tmp}/blocks-policy", "--env", "pick-place"], 35, "a policy trained on 'blocks', not 'pick-place'"),
    (["--policy", "{tmp}/blocks-policy", "--env", "blocks", "--variations", "99"], 2, "unknown variation"),
    (["--policy", "scripted", "--env", "pick-place", "--variations", "17"], 2, "unknown variation"),
    (["--policy", "scripted", "--env", "blocks", "--cubes", "red,pink,blue"], 2, "distinct cubes named by colour"),
    (["--policy", "scripted", "--env", "blocks", "--arm-action", "mean"], 2, "the scripted policy has no mixture"),
])
def test_eval_skill_bad_input_is_one_line_before_any_simulation(tmp_path, capsys, monkeypatch, argv, code, message):
    """A missing checkpoint, a policy of the other env, an unknown variation or cube set, an arm
    action for the scripted policy: one line and the documented exit code, and no simulator is made."""
    import skills.sim
    from skills.policy.occp.checkpoint import save_policy
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.model import PolicyNet
    from tamp.cli import main

    save_policy(PolicyNet(PolicyConfig(variant="mosaic-cod-gt-bb", **TINY_POLICY)), tmp_path / "blocks-policy",
                {"env": "blocks"})
    monkeypatch.setattr(skills.sim, "make_env", lambda *a, **k: pytest.fail("a simulator was made"))
    assert main(["eval-skill", *[a.replace("{tmp}", str(tmp_path)) for a in argv]]) == code
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err


def test_resuming_into_a_folder_of_another_network_is_refused_before_any_rendering(tmp_path, capsys):
    """A `mosaic` run saved with a layer norm (the default before --embedding-norm) is not resumed
    as the batch-normed network `mosaic` now gets: one line, exit 2, the folder untouched."""
    from skills.policy.occp.checkpoint import save_policy
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.model import PolicyNet
    from tamp.cli import main

    data = tmp_path / "d.hdf5"
    assert main(["collect", "--episodes", "1", "--no-render", "--out", str(data)]) == 0
    save_policy(PolicyNet(PolicyConfig(variant="mosaic", embedding_norm="layer")), tmp_path / "p", {"env": "blocks"})
    before = (tmp_path / "p" / "config.json").read_text()
    capsys.readouterr()
    assert main(["train-policy", "--env", "blocks", "--variant", "mosaic", "--data", str(data), "--out",
                 str(tmp_path / "p"), "--cache", str(tmp_path / "cache")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "holds a network with embedding_norm 'layer', not 'batch'" in err
    assert (tmp_path / "p" / "config.json").read_text() == before and not (tmp_path / "cache").exists()


@pytest.mark.parametrize("option, message", [
    (["--demo-in-control"], "is a network without the demonstration's embedding"),
    (["--embedding-norm", "batch"], "has a layer norm"),
    (["--demo-size", "32"], "takes demonstration frames of 16")])
def test_a_network_option_the_start_policy_lacks_is_refused_before_any_rendering(tmp_path, capsys, option, message):
    from skills.policy.occp.checkpoint import save_policy
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.model import PolicyNet
    from tamp.cli import main

    data = tmp_path / "d.hdf5"
    assert main(["collect", "--episodes", "1", "--no-render", "--out", str(data)]) == 0
    save_policy(PolicyNet(PolicyConfig(variant="mosaic-p", **TINY_POLICY)), tmp_path / "start", {"env": "blocks"})
    capsys.readouterr()
    for start in ("--init-from", "--backbone-from"):
        assert main(["train-policy", "--env", "blocks", "--variant", "mosaic-p", *option, start,
                     str(tmp_path / "start"), "--data", str(data), "--out", str(tmp_path / "p"),
                     "--cache", str(tmp_path / "cache")]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err
    assert not (tmp_path / "cache").exists() and not (tmp_path / "p").exists()


def test_plan_and_execute_refuses_a_pick_place_policy_before_any_simulation(tmp_path, capsys, monkeypatch):
    """plan-and-execute runs blocks skills: `--skills occp` with a policy trained on pick-place is
    one line and exit code 35 (a bad checkpoint), and no simulator is made."""
    import skills.sim
    from skills.policy.occp.checkpoint import save_policy
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.model import PolicyNet
    from tamp.cli import main

    save_policy(PolicyNet(PolicyConfig(variant="mosaic-cod-gt-bb", **TINY_POLICY)), tmp_path / "pp-policy",
                {"env": "pick-place"})
    monkeypatch.setattr(skills.sim, "make_env", lambda *a, **k: pytest.fail("a simulator was made"))
    assert main(["plan-and-execute", "--skills", "occp", "--skills-model", str(tmp_path / "pp-policy")]) == 35
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "a policy trained on 'pick-place', not 'blocks'" in err


def test_train_policy_end_to_end_on_two_tiny_datasets(tmp_path, capsys):
    """One agent and one demonstrator episode of one variation: rendered at the policy's rate,
    trained one epoch, written as a loadable checkpoint."""
    import json

    from skills.policy.occp.checkpoint import load_policy
    from tamp.cli import main

    for robot in ("ur5e", "panda"):
        assert main(["collect", "--robot", robot, "--variations", "1", "--episodes", "1", "--no-render",
                     "--out", str(tmp_path / f"{robot}.hdf5")]) == 0
    assert main(["train-policy", "--variant", "mosaic-cod-gt-bb", "--env", "blocks", "--data",
                 str(tmp_path / "ur5e.hdf5"), str(tmp_path / "panda.hdf5"), "--epochs", "1", "--action-repeat", "8",
                 "--out", str(tmp_path / "p"), "--cache", str(tmp_path / "cache")]) == 0
    assert "best validation loss" in capsys.readouterr().out
    net, config = load_policy(tmp_path / "p", "blocks")
    assert config["model"]["action_repeat"] == 8 and config["data"]["agent_episodes"] == 1
    assert 15 <= config["data"]["samples"] <= 30  # ~160 steps / 8
    # one episode: nothing held out; its grasp-phase samples train both modules
    assert config["training"]["train_samples"] == config["data"]["samples"] + config["data"]["grasp_samples_for_both_modules"]
    assert json.loads((tmp_path / "p" / "config.json").read_text())["training"]["epochs_trained"] == 1
    for module in net.control.values():  # the training samples' statistics, stored with the weights
        assert not torch.equal(module.extra_std, torch.ones_like(module.extra_std))
    # training on from those weights: another variant is refused before any work, the same one starts there
    common = ["--env", "blocks", "--data", str(tmp_path / "ur5e.hdf5"), str(tmp_path / "panda.hdf5"), "--epochs", "1",
              "--action-repeat", "8", "--cache", str(tmp_path / "cache"), "--init-from", str(tmp_path / "p")]
    assert main(["train-policy", "--variant", "mosaic-ctod-gt-bb", *common, "--out", str(tmp_path / "q")]) == 2
    assert "variant and action repeat ('mosaic-cod-gt-bb', 8)" in capsys.readouterr().err
    assert not (tmp_path / "q").exists()
    assert main(["train-policy", "--variant", "mosaic-cod-gt-bb", *common, "--out", str(tmp_path / "q")]) == 0
    capsys.readouterr()
    assert json.loads((tmp_path / "q" / "config.json").read_text())["init_from"] == str(tmp_path / "p")
    assert main(["train-policy", "--variant", "mosaic-cod-gt-bb", *common, "--modules", "place,grip",
                 "--out", str(tmp_path / "q2")]) == 2
    assert "--modules: grip is not a control module of mosaic-cod-gt-bb (reach, place)" in capsys.readouterr().err
    assert main(["train-policy", "--variant", "mosaic-cod-gt-bb", *common, "--modules", "place",
                 "--out", str(tmp_path / "q2")]) == 0
    capsys.readouterr()
    assert json.loads((tmp_path / "q2" / "config.json").read_text())["training"]["modules"] == ["place"]
    p_net, q2_net = load_policy(tmp_path / "p", "blocks")[0], load_policy(tmp_path / "q2", "blocks")[0]
    assert all(torch.equal(v, q2_net.state_dict()[k]) for k, v in p_net.state_dict().items()
               if not k.startswith("control.place."))
    # a policy fed the detector's boxes refits into its -gt-bb variant (the same weights, other boxes)
    from skills.policy.occp.checkpoint import save_policy
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.model import PolicyNet
    save_policy(PolicyNet(PolicyConfig(variant="mosaic-cod", action_repeat=8)), tmp_path / "det", {"env": "blocks"})
    common[-1] = str(tmp_path / "det")
    assert main(["train-policy", "--variant", "mosaic-cod-gt-bb", *common, "--out", str(tmp_path / "q3")]) == 2
    assert "with --modules, a variant fed the other boxes" in capsys.readouterr().err
    assert main(["train-policy", "--variant", "mosaic-cod-gt-bb", *common, "--modules", "place",
                 "--out", str(tmp_path / "q3")]) == 0
    capsys.readouterr()
    q3_net, q3_config = load_policy(tmp_path / "q3", "blocks")
    assert q3_config["model"]["variant"] == "mosaic-cod-gt-bb" and q3_config["cod"] is None
    det_net = load_policy(tmp_path / "det", "blocks")[0]
    assert all(torch.equal(v, q3_net.state_dict()[k]) for k, v in det_net.state_dict().items()
               if not k.startswith("control.place."))
    common[-1] = str(tmp_path / "p")
    # fed the detector's boxes: the held place box rule and the off-place samples left out are
    # recorded, the policy reads its rule at test, and a refit from it keeps that rule
    detector = ["--cod", "checkpoints/cod-blocks", "--modules", "place"]
    assert main(["train-policy", "--variant", "mosaic-cod", *common, *detector, "--place-box", "held",
                 "--only-boxed-places", "--out", str(tmp_path / "h")]) == 0
    assert "placing samples left out" in capsys.readouterr().out
    held = json.loads((tmp_path / "h" / "config.json").read_text())
    data = held["data"]
    assert held["place_box"] == "held" and held["training"]["train_samples"] == \
        data["samples"] + data["grasp_samples_for_both_modules"] - data["placing_samples_off_place_left_out"]
    from skills.policy.learned import LearnedPolicy
    assert LearnedPolicy(tmp_path / "h").place_box == "held"
    with pytest.raises(ValueError, match="unknown arm action 'median'"):
        LearnedPolicy(tmp_path / "h", arm_action="median")
    common[-1] = str(tmp_path / "h")
    assert main(["train-policy", "--variant", "mosaic-cod", *common, *detector, "--out", str(tmp_path / "h2")]) == 0
    capsys.readouterr()
    assert json.loads((tmp_path / "h2" / "config.json").read_text())["place_box"] == "held"
    common[-1] = str(tmp_path / "p")
    # a policy of the other env is a start too (transfer), and recorded as such
    import shutil
    shutil.copytree(tmp_path / "p", tmp_path / "pp")
    pp_config = json.loads((tmp_path / "pp" / "config.json").read_text())
    (tmp_path / "pp" / "config.json").write_text(json.dumps({**pp_config, "env": "pick-place"}))
    common[-1] = str(tmp_path / "pp")
    assert main(["train-policy", "--variant", "mosaic-cod-gt-bb", *common, "--out", str(tmp_path / "r")]) == 0
    capsys.readouterr()
    written = json.loads((tmp_path / "r" / "config.json").read_text())
    assert (written["env"], written["init_from_env"]) == ("blocks", "pick-place")
    # a baseline on another variant's backbone: those weights (at a negligible rate), fresh control modules
    base = [*common[:-2], "--out", str(tmp_path / "s")]
    assert main(["train-policy", "--variant", "mosaic", *base, "--backbone-from", str(tmp_path / "p"),
                 "--init-from", str(tmp_path / "p")]) == 2
    assert "--backbone-from starts fresh control modules: not with --init-from" in capsys.readouterr().err
    assert main(["train-policy", "--variant", "mosaic", *base, "--backbone-from", str(tmp_path / "p"),
                 "--lr", "1e-9", "--seed", "1"]) == 0  # another seed: a fresh backbone would differ from p's
    capsys.readouterr()
    s_net, s_config = load_policy(tmp_path / "s", "blocks")
    assert (s_config["model"]["variant"], s_config["backbone_from"], s_config["backbone_from_variant"]) == \
        ("mosaic", str(tmp_path / "p"), "mosaic-cod-gt-bb")
    p_backbone = p_net.backbone.state_dict()
    assert all(torch.allclose(v, p_backbone[k], atol=1e-6) for k, v in s_net.backbone.state_dict().items())
    assert list(s_net.control) == ["control"]
    # with --modules, fresh control modules on the frozen backbone: p's backbone bit for bit
    assert main(["train-policy", "--variant", "mosaic-p", *base[:-1], str(tmp_path / "f"), "--backbone-from",
                 str(tmp_path / "p"), "--modules", "control", "--seed", "1"]) == 0
    capsys.readouterr()
    f_net, f_config = load_policy(tmp_path / "f", "blocks")
    assert f_config["training"]["modules"] == ["control"] and f_config["model"]["variant"] == "mosaic-p"
    assert all(torch.equal(v, p_backbone[k]) for k, v in f_net.backbone.state_dict().items())
    assert main(["train-policy", "--variant", "mosaic-cod-gt-bb", *base[:-1], str(tmp_path / "g"), "--backbone-from",
                 str(tmp_path / "p"), "--modules", "reach"]) == 2  # a fresh placing module left untrained
    assert "the control modules start fresh, so train all of mosaic-cod-gt-bb's (reach,place)" in \
        capsys.readouterr().err
    # the checkpoint as a skill policy: eval-skill's JSON
    assert main(["eval-skill", "--policy", str(tmp_path / "p"), "--env", "blocks", "--variations", "1",
                 "--episodes", "1", "--repeats", "1", "--json", "--video", str(tmp_path / "videos")]) == 0
    result = json.loads(capsys.readouterr().out)
    for key in ("reaching", "picking", "success", "reaching_wrong", "picking_wrong", "success_wrong_object",
                "place_wrong_correct_object"):
        assert 0 <= result[key] <= 1 and f"{key}_std" in result
    assert result["ms_per_step"] > 0 and result["episodes"] == 1
    # the rollout's video: one frame per policy step, at 256 px, named by its outcome
    import imageio.v2 as imageio

    (video,) = (tmp_path / "videos").iterdir()
    assert video.name == f"{result['variations'][0].replace('/', '-')}-r0-e00-{'success' if result['success'] else 'fail'}.mp4"
    frames = imageio.mimread(video)
    assert frames[0].shape == (256, 256, 3) and len(frames) == result["policy_steps"] > 1
    assert main(["eval-skill", "--policy", "scripted", "--env", "blocks", "--video", str(tmp_path / "v2")]) == 2
    assert "renders no frames" in capsys.readouterr().err
    # rendering the datasets in two processes gives the samples the one process of training gave
    from skills.policy.occp import data

    c = net.config
    paths = [tmp_path / "ur5e.hdf5", tmp_path / "panda.hdf5"]
    sizes = (c.image_size, c.action_repeat, c.demo_frames, c.demo_size)
    one = data.load(paths, "blocks", tmp_path / "cache", *sizes)
    two = data.load(paths, "blocks", tmp_path / "cache2", *sizes, workers=2)
    assert len(list((tmp_path / "cache2").iterdir())) == 2
    for key in ("images", "boxes", "actions", "proprio", "demos"):
        np.testing.assert_array_equal(getattr(one, key), getattr(two, key))
    # another demonstration size renders the demonstrator's clips again, not the agent's samples
    before = set((tmp_path / "cache2").iterdir())
    small = data.load(paths, "blocks", tmp_path / "cache2", c.image_size, c.action_repeat, c.demo_frames, 32)
    assert [f.name.split("-")[0] for f in set((tmp_path / "cache2").iterdir()) - before] == ["panda"]
    assert small.demos.shape[2:4] == (32, 32)
    # and another action repeat the agent's samples, not the clips
    before = set((tmp_path / "cache2").iterdir())
    data.load(paths, "blocks", tmp_path / "cache2", c.image_size, c.action_repeat + 1, c.demo_frames, c.demo_size)
    assert [f.name.split("-")[0] for f in set((tmp_path / "cache2").iterdir()) - before] == ["ur5e"]


class _Swapped:
    """The scripted expert carrying out another command than the one given: a deliberately wrong policy."""

    cameras = ()

    def __init__(self, swap):
        from skills.policy.scripted import ScriptedPolicy

        self.inner, self.swap = ScriptedPolicy(), swap

    def reset(self, env, command):
        self.inner.reset(env, self.swap(command))

    def act(self, observation):
        return self.inner.act(observation)

    @property
    def done(self):
        return self.inner.done


def test_the_skill_metrics_count_right_and_wrong_policies_exactly():
    from skills.commands import Command
    from skills.policy.scripted import ScriptedPolicy
    from skills.sim import make_env
    from skills.skill_eval import evaluate_skill

    wrong_object = _Swapped(lambda c: Command(c.env, "green_box" if c.pick != "green_box" else "red_box", c.place))
    wrong_place = _Swapped(lambda c: Command(c.env, c.pick, "bin3" if c.place != "bin3" else "bin2"))
    env = make_env("pick-place")
    try:
        runs = {name: evaluate_skill(policy, env, ["pick-place/red_box/bin0"], episodes=1, repeats=2, seed=0)
                for name, policy in (("expert", ScriptedPolicy()), ("object", wrong_object), ("place", wrong_place))}
    finally:
        env.close()
    rates = lambda r: tuple(r[k] for k in ("reaching", "picking", "success", "reaching_wrong", "picking_wrong",
                                            "success_wrong_object", "place_wrong_correct_object"))
    assert rates(runs["expert"]) == (1, 1, 1, 0, 0, 0, 0)
    assert rates(runs["object"]) == (0, 0, 0, 1, 1, 1, 0)
    assert rates(runs["place"]) == (1, 1, 0, 0, 0, 0, 1)
    assert runs["expert"]["success_std"] == 0 and runs["expert"]["episodes"] == 2


def test_a_free_slot_command_succeeds_on_any_slot_free_at_the_start():
    from skills.commands import Command
    from skills.episodes import execute_command
    from skills.sim import make_env

    env = make_env("blocks", cubes=["red", "green", "blue"], seed=0)
    try:
        for goes_to, success in (("slot4", True), ("blue", False)):  # another free slot; onto a cube
            env.set_scene([["red"], ["green", "blue"]], ["slot0", "slot1"])
            env.reset()
            policy = _Swapped(lambda c: Command(c.env, c.pick, goes_to))
            outcome = execute_command(env, Command("blocks", "red", "slot3"), policy)
            assert (outcome.picked, outcome.success, outcome.place_wrong) == (True, success, not success)
    finally:
        env.close()


def test_a_split_of_the_variations_rolls_out_the_same_scenes_and_demonstrations(monkeypatch):
    """Scene seeds hash the variation's key; the k-th demonstration of a variation has one seed
    whatever else the process demonstrated (the skills benchmark splits variations over workers)."""
    import argparse

    import skills.demonstrations
    from skills.skill_eval import episode_seed
    from tamp.arguments import plugin_context

    seeds = [episode_seed(0, r, v, e) for r in range(3) for v in ("a/b/c", "a/c/b") for e in range(10)]
    assert len(set(seeds)) == len(seeds) and min(seeds) >= 2**31
    seen = []
    monkeypatch.setattr(skills.demonstrations, "demonstrate", lambda v, c, seed, **kw: seen.append((v, seed)))
    both, alone = (plugin_context(argparse.Namespace(seed=3))["demonstration"] for _ in range(2))
    for v in ("blocks/red/green", "blocks/green/red", "blocks/red/green"):
        both(v, None, 4, 64)
    alone("blocks/red/green", None, 4, 64)
    alone("blocks/red/green", None, 4, 64)
    assert [s for v, s in seen[:3] if v == "blocks/red/green"] == [s for _, s in seen[3:]]
    assert len({s for _, s in seen}) == 3


def test_merged_parts_give_the_rates_of_one_run():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from benchmarks.skills.run import merge
    from skills.skill_eval import METRICS

    def part(variations, rates, steps, ms):
        return {"per_repeat": {k: rates for k in METRICS}, "episodes": 10 * variations * 2, "repeats": 2,
                "variations": [f"v{i}" for i in range(variations)], "sim_errors": 1, "seconds": 5.0,
                "policy_steps": steps, "ms_per_step": ms}

    merged = merge([part(3, [1.0, 0.0], 100, 10.0), part(1, [0.0, 0.0], 300, 20.0)])
    assert merged["per_repeat"]["success"] == [0.75, 0.0]
    assert merged["success"] == 0.375 and merged["success_std"] == 0.375
    assert merged["episodes"] == 80 and merged["sim_errors"] == 2 and len(merged["variations"]) == 4
    assert merged["ms_per_step"] == 17.5


def test_a_checkpoint_of_an_older_format_version_asks_to_be_trained_again(tmp_path):
    import json

    from planner.errors import CheckpointError
    from skills.policy.occp.checkpoint import load_policy

    (tmp_path / "config.json").write_text(json.dumps({"format": "occp/1"}))
    with pytest.raises(CheckpointError, match=r"another format version \('occp/1'; this code reads 'occp/3'\): "
                                              "train it again"):
        load_policy(tmp_path)
    (tmp_path / "config.json").write_text(json.dumps({"format": "cod/1"}))
    with pytest.raises(CheckpointError, match="not a policy checkpoint"):
        load_policy(tmp_path)


def test_the_embedding_gate_starts_closed_and_passes_the_image_once_open():
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.model import PolicyNet

    torch.manual_seed(0)
    b = tiny_batch()
    for variant, gated in (("mosaic-cod", True), ("mosaic", False)):
        net = PolicyNet(PolicyConfig(variant=variant, **TINY_POLICY))
        tokens = net.backbone.demo_tokens(b["demos"]).repeat_interleave(b["per_demo"], dim=0)
        out = lambda images: net(images, tokens, b["boxes"], b["proprio"], b["placing"])
        other = torch.rand_like(b["images"])
        assert torch.equal(out(b["images"]), out(other)) == gated
        if gated:
            with torch.no_grad():
                for module in net.control.values():
                    module.z_gate.fill_(1.0)
            assert not torch.equal(out(b["images"]), out(other))
            out(b["images"]).sum().backward()
            assert net.backbone.encoder.net[0].weight.grad.abs().sum() > 0


@pytest.mark.parametrize("variant", ["mosaic-cod-p", "mosaic-ctod", "mosaic-p"])
def test_standardising_the_inputs_keeps_the_outputs_and_centres_the_first_layer(variant):
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.model import PolicyNet

    torch.manual_seed(0)
    b = tiny_batch()
    b["proprio"] = 0.5 + 0.01 * torch.randn_like(b["proprio"])  # end-effector-like: large mean, small spread
    net = PolicyNet(PolicyConfig(variant=variant, **TINY_POLICY)).eval()
    tokens = net.backbone.demo_tokens(b["demos"]).repeat_interleave(b["per_demo"], dim=0)
    out = lambda: net(b["images"], tokens, b["boxes"], b["proprio"], b["placing"])
    before = out()
    net.standardise_inputs(b["boxes"], b["proprio"])
    torch.testing.assert_close(out(), before, atol=1e-4, rtol=1e-4)
    net.standardise_inputs(b["boxes"] * 2, b["proprio"] + 1)  # again, from other statistics
    torch.testing.assert_close(out(), before, atol=1e-4, rtol=1e-4)
    weights = {k: v.clone() for k, v in net.state_dict().items() if "extra_" not in k}
    net.standardise_inputs(b["boxes"], b["proprio"], keep_outputs=False)  # a fresh model: weights kept as drawn
    assert all(torch.equal(v, net.state_dict()[k]) for k, v in weights.items())
    assert not torch.allclose(out(), before, atol=1e-3)
    net.standardise_inputs(b["boxes"] * 2, b["proprio"] + 1)
    module = net.control["reach" if variant.startswith("mosaic-cod") else "control"]
    if variant.endswith("-p"):
        torch.testing.assert_close(module.extra_mean[-15:], b["proprio"].mean(0) + 1)
        assert (module.extra_std[-15:] < 0.05).all()  # the small spread is scaled up, not left as is
    if variant != "mosaic-p":
        torch.testing.assert_close(module.extra_mean[:4], 2 * b["boxes"][:, 0].mean(0))


def test_the_grasp_is_held_until_the_end_effector_has_risen_release_lift():
    from skills.policy.learned import RELEASE_STEPS, LearnedPolicy
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.enable import EnableSignal

    def policy(variant):
        p = object.__new__(LearnedPolicy)  # the decision alone: no checkpoint needed
        p.c, p.enable, p.rng, p.release_lift = PolicyConfig(variant=variant), EnableSignal(), np.random.default_rng(0), 0.05
        p.released, p.done, p.grasp_z, p.lifted = 0, False, None, 0.0
        return p

    p = policy("mosaic-cod-p")
    assert p._gripper(0.0, 0.30) == -1.0 and p.grasp_z is None  # reaching, no close drawn on mass 0
    assert p._gripper(1.0, 0.10) == 1.0 and p.enable.placing and p.grasp_z == 0.10  # the grasp
    assert [p._gripper(0.0, z) for z in (0.11, 0.149, 0.12)] == [1.0] * 3  # held: not 5 cm above yet
    assert abs(p.lifted - 0.049) < 1e-9
    assert p._gripper(0.0, 0.16) == -1.0  # lifted 6 cm: the release is drawn (mass 0: it opens)
    assert [p._gripper(1.0, 0.05) for _ in range(RELEASE_STEPS - 1)] == [-1.0] * (RELEASE_STEPS - 1)
    assert p.done  # open for RELEASE_STEPS policy steps: the skill ends
    one_module = policy("mosaic-ctod-p")  # the same rule for one control module: held until lifted
    assert one_module._gripper(1.0, 0.10) == 1.0 and one_module._gripper(0.0, 0.12) == 1.0
    assert one_module._gripper(0.0, 0.16) == -1.0 and one_module._gripper(1.0, 0.16) == -1.0


def test_the_gripper_events_are_drawn_from_the_mass_and_the_release_latches():
    from skills.policy.learned import LearnedPolicy
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.enable import EnableSignal

    policy = object.__new__(LearnedPolicy)  # the decision alone: no checkpoint needed
    policy.c, policy.enable, policy.released = PolicyConfig(variant="mosaic-cod-p"), EnableSignal(), 0
    policy.rng, policy.release_lift, policy.lifted = np.random.default_rng(0), 0.05, 0.0
    draws = [policy._closes(0.2) for _ in range(2000)]
    assert abs(np.mean(draws) - 0.2) < 0.03  # reaching: a close with probability 0.2 per policy step
    assert not any(policy._closes(0.0) for _ in range(100)) and all(policy._closes(1.0) for _ in range(100))
    policy.enable.update([0, 0, 0, 0, 0, 0, 1])  # placing from now on
    policy.lifted = 0.049  # not lifted far enough yet: the grasp holds whatever the mass
    assert all(policy._closes(0.0) for _ in range(100))
    policy.lifted = 0.05  # lifted: an open with probability 1 - mass
    draws = [policy._closes(0.7) for _ in range(2000)]
    assert abs(np.mean(draws) - 0.7) < 0.03 and all(policy._closes(1.0) for _ in range(100))
    policy.released = 1  # once open, it stays open, whatever the mass
    assert not any(policy._closes(1.0) for _ in range(100))
    policy.released, policy.enable = 0, EnableSignal()  # a new skill: a close is drawn again
    draws = [policy._closes(0.2) for _ in range(2000)]
    assert abs(np.mean(draws) - 0.2) < 0.03


@pytest.mark.parametrize("rule, arm", [("mode", [0.0, 0.3, 1.0]), ("mean", [-0.24, 0.3, 1.0])])
def test_a_rollout_reads_its_arm_action_by_its_rule_from_the_run_context(tmp_path, rule, arm):
    """The policy made from a run's context (`plugin_context` with --arm-action) acts with the
    mixture's mode or mean on its arm dimensions; the gripper is decided apart."""
    import argparse
    from types import SimpleNamespace

    from skills.policy import make_policy
    from skills.policy.occp.checkpoint import save_policy
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.model import PolicyNet
    from tamp.arguments import plugin_context

    config = PolicyConfig(variant="mosaic-p", **TINY_POLICY)
    save_policy(PolicyNet(config), tmp_path / "p", {"env": "blocks"})
    context = plugin_context(argparse.Namespace(seed=0, env="blocks", arm_action=rule), tmp_path / "p")
    context["demonstration"] = lambda variation, cubes, frames, size: np.zeros((frames, size, size, 3), np.uint8)
    policy = make_policy("occp", context)
    policy.reset(SimpleNamespace(flat_state=lambda: np.zeros(3)), SimpleNamespace(variation="v"))
    split_state = params([[math.log(0.6), math.log(0.4)], [0.0, -30.0], [0.0, 0.0]],
                         [[0.0, -0.6], [0.3, 0.9], [1.5, 2.5]], [[-4.0, -4.0]] * 3).float()
    policy.net = lambda *inputs: torch.cat([split_state, split_state[:, :1].expand(1, 4, 6)], 1)  # 7 dims
    observation = {"front_image": np.zeros((32, 32, 3), np.uint8), "robot0_joint_pos": np.zeros(6),
                   "robot0_gripper_qpos": np.zeros(6), "robot0_eef_pos": np.zeros(3)}
    action, _ = policy.act(observation)
    assert policy.arm_action == rule and action[:3].tolist() == pytest.approx(arm, abs=1e-6)
    assert action[6] in (-1.0, 1.0)


def test_the_held_place_box_is_the_most_confident_before_the_grasp_and_kept_after_and_truth_is_the_sims(monkeypatch):
    from types import SimpleNamespace

    import skills.policy.learned as learned
    from skills.policy.occp.boxes import HeldPlaceBox
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.enable import EnableSignal

    frames = iter([  # (target, place) boxes and scores of four frames, the grasp before the third
        ([0.1, 0.1, 0.2, 0.2], [0.5, 0.5, 0.6, 0.6], 0.7),
        ([0.1, 0.1, 0.2, 0.2], [0.3, 0.3, 0.4, 0.4], 0.9),
        ([0.1, 0.2, 0.2, 0.3], [0.7, 0.7, 0.8, 0.8], 0.99),  # placing: ignored however confident
        ([0.1, 0.3, 0.2, 0.4], [np.nan] * 4, 0.0)])

    def scored(detector, image, embedding):
        target, place, score = next(frames)
        return np.array([target, place], np.float32), np.array([0.8, score], np.float32)

    monkeypatch.setattr(learned, "scored_boxes", scored)

    def policy(rule):
        p = object.__new__(learned.LearnedPolicy)
        p.c, p.detector, p.embedding, p.enable = PolicyConfig(variant="mosaic-cod-p"), object(), None, EnableSignal()
        p.place_box, p.held_place = rule, HeldPlaceBox()
        return p

    held, image = policy("held"), np.zeros((8, 8, 3), np.uint8)
    fed = [held._boxes(image) for _ in range(2)]
    held.enable.update([1])  # the grasp: the placing module acts from now on
    fed += [held._boxes(image) for _ in range(2)]
    np.testing.assert_allclose([f[1] for f in fed], [[0.5, 0.5, 0.6, 0.6]] + [[0.3, 0.3, 0.4, 0.4]] * 3)
    np.testing.assert_allclose(fed[3][0], [0.1, 0.3, 0.2, 0.4])  # the target box stays the frame's own
    frames = iter([([0.1, 0.1, 0.2, 0.2], [0.5, 0.5, 0.6, 0.6], 0.7), ([0.1, 0.1, 0.2, 0.2], [0.3, 0.3, 0.4, 0.4], 0.2)])
    each = policy("each-step")
    np.testing.assert_allclose([each._boxes(image)[1] for _ in range(2)], [[0.5, 0.5, 0.6, 0.6], [0.3, 0.3, 0.4, 0.4]])
    frames = iter([([0.1, 0.1, 0.2, 0.2], [0.5, 0.5, 0.6, 0.6], 0.7)])
    truth = policy("truth")  # the detector's target box, the simulator's place box
    truth.env = SimpleNamespace(object_names=lambda: ["red", "green", "slot1"],
                                ground_truth_boxes=lambda camera: np.array([[0, 0, 1, 1], [2, 2, 4, 4], [4, 4, 8, 8]]))
    truth.command = SimpleNamespace(pick="red", place="slot1")
    np.testing.assert_allclose(truth._boxes(image), [[0.1, 0.1, 0.2, 0.2], [0.5, 0.5, 1.0, 1.0]])


def test_training_holds_the_place_box_as_the_policy_does_episode_by_episode_in_step_order():
    from types import SimpleNamespace

    from skills.policy.occp.boxes import HeldPlaceBox, held_place_boxes

    rng = np.random.default_rng(0)
    episode, step = np.repeat([3, 7], 6), np.tile(np.arange(0, 24, 4), 2)
    placing = np.tile([False, False, False, True, True, True], 2)
    boxes, scores = rng.random((12, 4)).astype(np.float32), rng.random(12).astype(np.float32)
    expected = np.empty_like(boxes)
    for e in (3, 7):  # the policy's incremental rule, one skill per episode
        hold = HeldPlaceBox()
        for i in np.flatnonzero(episode == e):
            expected[i] = hold(boxes[i], scores[i], placing[i])
    order = rng.permutation(12)  # the samples of a dataset need not come in episode and step order
    steps = SimpleNamespace(episode=episode[order], step=step[order], placing=placing[order])
    np.testing.assert_array_equal(held_place_boxes(boxes[order], scores[order], steps), expected[order])
    best = [int(np.argmax(np.where(~placing & (episode == e), scores, -1))) for e in (3, 7)]
    np.testing.assert_array_equal(expected[[5, 11]], boxes[best])  # the last placing sample: the best before


def test_only_placing_samples_whose_place_box_misses_the_experts_place_are_off_place():
    from types import SimpleNamespace

    from skills.policy.occp.boxes import off_place

    truth = np.array([[0.2, 0.2, 0.3, 0.3]] * 5, np.float32)
    steps = SimpleNamespace(placing=np.array([False, True, True, True, True]),
                            boxes=np.stack([np.zeros_like(truth), truth], 1))
    fed = np.stack([np.zeros_like(truth), np.array([
        [0.6, 0.6, 0.7, 0.7],      # reaching: never off, wherever its place box is
        [0.21, 0.2, 0.31, 0.3],    # IoU 0.82: on the place
        [0.25, 0.2, 0.35, 0.3],    # IoU 1/3: another place
        [np.nan] * 4,              # no place box
        [0.6, 0.6, 0.7, 0.7]], np.float32)], 1)
    np.testing.assert_array_equal(off_place(steps, fed), [False, False, True, True, True])


class _CountingDetector:
    """A stand-in detector whose boxes depend on the frame, the demonstration and a weight; it counts its calls."""

    def __init__(self, weight: float):
        from types import SimpleNamespace

        self.config, self.calls = SimpleNamespace(classes=("target", "target-place")), 0
        self.weight = torch.tensor([weight])

    def state_dict(self):
        return {"weight": self.weight}

    def embed_demo(self, clip):
        return clip.mean().reshape(1, 1)

    def detect(self, image, embedding):
        self.calls += 1
        x = float(image.mean() + embedding.sum() + self.weight)
        boxes = torch.tensor([[x, x, x + 2, x + 2], [x + 1, x, x + 3, x + 2]])
        return [{"boxes": boxes, "labels": torch.tensor([1, 2]), "scores": torch.tensor([0.9, x % 1])}]


def test_detector_boxes_are_cached_per_detector_and_samples_and_give_what_detecting_gives(tmp_path):
    from skills.policy.occp.boxes import detector_boxes
    from skills.policy.occp.data import PolicySteps

    rng, n = np.random.default_rng(0), 6
    steps = PolicySteps(rng.integers(0, 255, (n, 8, 8, 3), np.uint8), np.zeros((n, 2, 4), np.float32),
                        np.zeros((n, 15), np.float32), np.zeros((n, 7), np.float32), np.tile([False, False, True], 2),
                        np.zeros(n, np.int8), np.repeat([0, 1], 3), np.tile([0, 4, 8], 2),
                        np.array(["a"] * 3 + ["b"] * 3), rng.integers(0, 255, (2, 4, 8, 8, 3), np.uint8),
                        np.array(["a", "b"]))
    detector = _CountingDetector(0.0)
    for rule in ("each-step", "held"):
        fresh = detector_boxes(steps, detector, place_box=rule)
        assert detector.calls == 6
        first = detector_boxes(steps, detector, place_box=rule, cache=tmp_path)
        again = detector_boxes(steps, detector, place_box=rule, cache=tmp_path)
        assert detector.calls == 12 - 6 * (rule == "held")  # the held rule reads the boxes cached for each-step
        np.testing.assert_array_equal(first, fresh)
        np.testing.assert_array_equal(again, fresh)
        detector.calls = 0
    assert not np.array_equal(detector_boxes(steps, detector, place_box="held"),
                              detector_boxes(steps, detector, place_box="each-step"))  # the rules differ here
    other = _CountingDetector(0.5)  # other weights: detected again
    assert not np.array_equal(detector_boxes(steps, other, cache=tmp_path), fresh) and other.calls == 6
    steps.images[0] += 1  # another frame: detected again
    detector.calls = 0
    detector_boxes(steps, detector, cache=tmp_path)
    assert detector.calls == 6 and len(list(tmp_path.glob("boxes-*.npz"))) == 3
    steps.demos[1] += 1  # another demonstration: detected again
    counted = []
    detector_boxes(steps, detector, cache=tmp_path, progress=counted.append)
    assert detector.calls == 12 and sum(counted) == 6
    counted.clear()  # from the cache: the progress counts every sample at once
    detector_boxes(steps, detector, cache=tmp_path, progress=counted.append)
    assert detector.calls == 12 and counted == [6]
    for file in tmp_path.glob("boxes-*.npz"):
        file.write_bytes(b"torn")  # a file that does not read: detected again, and rewritten
    redone = detector_boxes(steps, detector, cache=tmp_path)
    assert detector.calls == 18
    np.testing.assert_array_equal(redone, detector_boxes(steps, detector))
    assert len(list(tmp_path.glob("boxes-*.npz"))) == 4 and detector_boxes(steps, detector, cache=tmp_path) is not None
    assert detector.calls == 24  # the rewritten file served the last call


def test_with_held_out_variations_the_last_epoch_is_written_and_the_lowest_only_reported():
    from skills.demo_groups import writes_model
    from skills.policy.occp.config import PolicyTrainConfig
    from tamp.arguments import epoch_summary

    plain, held = PolicyTrainConfig(), PolicyTrainConfig(holdout_variations=["pick-place/red_box/bin0"])
    assert writes_model(0.5, 1.0, plain) and not writes_model(1.5, 1.0, plain)
    assert writes_model(1.5, 1.0, held)  # no epoch is chosen on the test variations
    summary = {"best_val_loss": 1.0, "epochs": 3,
               "history": [{"epoch": 1, "val_loss": 2.0}, {"epoch": 2, "val_loss": 1.0}, {"epoch": 3, "val_loss": 4.0}]}
    assert epoch_summary(summary, False) == "best validation loss 1.0000 after 3 epochs"
    assert epoch_summary(summary, True) == ("validation loss on the held-out variations 4.0000 after 3 epochs "
                                            "(the model written; lowest 1.0000 at epoch 2)")


def test_windows_are_consecutive_steps_of_one_episode_and_cover_every_sample_once():
    import numpy as np

    from skills.demo_groups import make_groups

    steps = synthetic_steps(n=48)  # 8 episodes of 6 samples, steps 0, 4, ..., 20
    shuffled = np.random.default_rng(3).permutation(len(steps))
    groups = make_groups(steps, shuffled, 4, np.random.default_rng(0), windows=True)
    assert sorted(np.concatenate([g for _, g in groups]).tolist()) == list(range(48))
    for demo, g in groups:
        assert len(set(steps.episode[g])) == 1 and 1 <= len(g) <= 4
        assert (np.diff(steps.step[g]) == 4).all()
        assert steps.demo_variation[demo] == steps.variation[g[0]]
    other = make_groups(steps, shuffled, 4, np.random.default_rng(1), windows=True)
    cuts = lambda gs: sorted(tuple(g) for _, g in gs)
    assert cuts(other) != cuts(groups)  # the cut points move with the rng


def test_successor_pairs_are_the_next_policy_step_in_the_same_window_and_positives_stay_in_it():
    from skills.policy.occp.auxiliary import other_copies, successor_pairs, window_positives

    batch = {"group": torch.tensor([0, 0, 0, 1, 1, 2]), "episode": torch.tensor([5, 5, 5, 7, 7, 5]),
             "step": torch.tensor([0, 4, 8, 0, 8, 12])}
    now, then = successor_pairs(batch, 4)
    assert list(zip(now.tolist(), then.tolist())) == [(0, 1), (1, 2)]  # 8 -> 12 is another window
    torch.manual_seed(0)
    draws = torch.stack([window_positives(batch["group"]) for _ in range(200)])
    assert set(draws[:, 0].tolist()) == {0, 1, 2} and set(draws[:, 3].tolist()) == {3, 4}
    assert set(draws[:, 5].tolist()) == {5}
    copied = {"group": torch.tensor([0, 0, 0]), "episode": torch.tensor([2, 2, 2]), "step": torch.tensor([0, 4, 4])}
    assert list(zip(*successor_pairs(copied, 4))) == [(0, 1)]  # a grasp-phase copy: the first one
    mask = other_copies(copied, torch.tensor([1, 2, 0]))
    assert mask.tolist() == [[False, False, True], [False, True, False], [False, False, False]]


def test_the_strong_view_shifts_each_image_by_at_most_a_sixteenth_and_jitters_each_on_its_own(monkeypatch):
    from skills.policy.occp import auxiliary

    dot = torch.zeros(64, 3, 32, 32)
    dot[:, :, 16, 16] = 1.0
    monkeypatch.setattr(auxiliary, "JITTER", 0.0)
    torch.manual_seed(0)
    dx, dy = torch.randint(0, 5, (2, 64)).tolist()  # the draws strong_view makes: window corners in
    torch.manual_seed(0)  # the image padded by 32 / 16 = 2 pixels
    lit = (auxiliary.strong_view(dot) == 1.0).nonzero().tolist()  # (image, channel, row, col)
    assert sorted({(i, c) for i, c, _, _ in lit}) == [(i, c) for i in range(64) for c in range(3)]  # one each
    assert {(i, r, c) for i, _, r, c in lit} == {(i, 18 - dy[i], 18 - dx[i]) for i in range(64)}
    assert len(set(zip(dx, dy))) > 10  # the shift is drawn per image
    monkeypatch.setattr(auxiliary, "JITTER", 0.2)
    grey = auxiliary.strong_view(torch.full((64, 3, 8, 8), 0.5))
    assert torch.equal(grey, grey[:, :1, :1, :1].expand_as(grey))  # a shift of a flat image is flat
    assert grey.min() >= 0.5 * 0.8 - 1e-6 and grey.max() <= 0.5 * 1.2 + 1e-6 and grey.unique().numel() > 10


@pytest.mark.parametrize("demo_in_control", [False, True])
def test_the_auxiliary_losses_fall_on_a_tiny_batch_and_the_target_follows_by_ema(demo_in_control):
    from skills.policy.occp.auxiliary import MOMENTUM, MosaicAuxiliary
    from skills.policy.occp.config import PolicyConfig
    from skills.policy.occp.model import PolicyNet

    torch.manual_seed(0)
    net = PolicyNet(PolicyConfig(variant="mosaic-p", demo_in_control=demo_in_control, **TINY_POLICY))
    aux = MosaicAuxiliary(net, 1.0, 1.0)
    batch = {**tiny_batch(n=8, per_demo=4), "group": torch.tensor([0] * 4 + [1] * 4),
             "episode": torch.tensor([0] * 4 + [1] * 4), "step": torch.tensor([0, 4, 8, 12] * 2)}
    opt = torch.optim.Adam(list(net.parameters()) + aux.trainable(), lr=3e-3)
    inverse, contrast = [], []
    for _ in range(40):
        z = net.embed(batch)
        losses = aux.inverse_loss(net, batch, z), aux.contrastive_loss(batch, z)
        opt.zero_grad()
        sum(losses).backward()
        opt.step()
        aux.update_target(net)
        inverse.append(losses[0].item())
        contrast.append(losses[1].item())
    assert inverse[-1] < 0.9 * inverse[0] and sum(contrast[-5:]) < 0.9 * sum(contrast[:5])
    before = [t.clone() for t in aux.target_backbone.parameters()]
    aux.update_target(net)
    for t, b, o in zip(aux.target_backbone.parameters(), before, net.backbone.parameters()):
        assert torch.allclose(t, MOMENTUM * b + (1 - MOMENTUM) * o, atol=1e-7)
    assert max((b - o).abs().max().item() for b, o in zip(before, net.backbone.parameters())) > 1e-3
    assert not any(p.requires_grad for p in aux.target_backbone.parameters())
    assert not hasattr(MosaicAuxiliary(net, 1.0, 0.0), "target_backbone")  # only what a weight uses


def test_training_with_the_auxiliary_losses_resumes_where_it_stopped_and_ships_the_policy_alone(tmp_path, monkeypatch):
    import skills.policy.occp.train as policy_train
    from safetensors.torch import load_file
    from skills.policy.occp.checkpoint import load_policy
    from skills.policy.occp.config import PolicyConfig, PolicyTrainConfig

    steps = synthetic_steps(n=48)
    model_cfg = PolicyConfig(variant="mosaic-p", **TINY_POLICY)
    cfg = PolicyTrainConfig(epochs=2, demos_per_batch=2, steps_per_demo=3, warmup_steps=2, val_fraction=0.25,
                            seed=1, inverse_weight=1.0, contrastive_weight=1.0)
    train = lambda out: policy_train.train(steps, steps.boxes, model_cfg, cfg, out, {"env": "blocks"}, progress=False)
    train_killed_then_resumed(monkeypatch, train, tmp_path / "resumed")
    summary = train(tmp_path / "straight")
    a, b = training_states(tmp_path / "resumed", tmp_path / "straight")
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
    assert any(k.startswith("model.aux.target_backbone.") for k in a)
    shipped = load_file(str(tmp_path / "straight" / "model.safetensors"))
    assert not any("aux" in k or "target" in k for k in shipped)
    net, config = load_policy(tmp_path / "straight", "blocks")
    assert config["training"]["inverse_weight"] == 1.0 and summary["epochs"] == 2
    from planner.errors import CheckpointError

    other = PolicyTrainConfig(**{**cfg.__dict__, "epochs": 3, "contrastive_weight": 0.5})
    with pytest.raises(CheckpointError, match="--contrastive-weight 1, not 1 / 0.5: give those or --no-resume"):
        policy_train.train(steps, steps.boxes, model_cfg, other, tmp_path / "straight", {"env": "blocks"},
                           progress=False)
    assert "train_auxiliary_loss" in summary["history"][0]
    with pytest.raises(ValueError, match="auxiliary losses train the backbone"):
        policy_train.train(steps, steps.boxes, model_cfg, PolicyTrainConfig(modules=["control"], inverse_weight=1.0),
                           tmp_path / "x", {"env": "blocks"}, start=net, progress=False)
