"""STRIPS-HGN: hypergraph, batching, loss, checkpoints, the hgn heuristic and its errors."""
import json
import shutil

import pytest

torch = pytest.importorskip("torch")

from conftest import REPO, domain_files, ref_problem, ref_task
from planner.hgn.batching import TaskBatcher, collate
from planner.hgn.checkpoint import CheckpointError, load_model, save_model
from planner.hgn.data import plan_samples
from planner.hgn.hypergraph import ArityError, build_hypergraph
from planner.hgn.model import HGNConfig, STRIPSHGN, hgn_loss
from planner.heuristics import make_heuristic
from planner.sampling import random_walk_states
from planner.search import search
from planner.task import Task
from planner.validate import validate

SHIPPED = REPO / "checkpoints" / "hgn-blocksworld-opt"


def small_task():
    facts = ["(a)", "(b)", "(c)", "(g)"]
    ops = [("(o1)", [0], [1], [0], 1), ("(o2)", [0, 1], [2, 3], [], 2), ("(o3)", [], [0], [], 1)]
    return Task.build("small", facts, ops, init=[0], goal=[3])


def test_hypergraph_of_a_small_task():
    task = small_task()
    hg = build_hypergraph(task)
    assert hg.n_nodes == 4 and hg.n_edges == 3
    assert hg.senders.tolist() == [[0, -1], [0, 1], [-1, -1]]
    assert hg.receivers.tolist() == [[1, -1], [2, 3], [0, -1]]
    assert hg.edge_features.tolist() == [[1, 1, 1], [2, 2, 2], [1, 0, 1]]
    assert hg.global_features.tolist() == [4, 3]
    feats = hg.node_features(task.pack([0, 2])[None], task.n_facts)
    assert feats.tolist() == [[[1, 0], [0, 0], [1, 0], [0, 1]]]
    wide = build_hypergraph(task, 3, 4)
    assert wide.senders.shape == (3, 3) and wide.receivers.shape == (3, 4)
    with pytest.raises(ArityError, match="2 preconditions"):
        build_hypergraph(task, 1, 2)


def random_states(task, n, seed=0):
    return random_walk_states(task, n, seed=seed)


def tiny_model(seed=0, steps=3, hidden=16):
    torch.manual_seed(seed)
    return STRIPSHGN(HGNConfig(max_senders=3, max_receivers=3, hidden=hidden, steps=steps))


def test_batched_scores_equal_unbatched_scores():
    task = ref_task("bw-06-01")
    model = tiny_model().eval()
    hg = build_hypergraph(task, 3, 3)
    feats = hg.node_features(random_states(task, 12), task.n_facts)
    batcher = TaskBatcher(hg)
    with torch.no_grad():
        batched = model(batcher(feats))
        single = torch.cat([model(batcher(f[None])) for f in feats], 1)
        joined = model(collate([(hg, f) for f in feats]))
    assert batched.shape == (3, 12)
    assert torch.allclose(batched, single, atol=1e-5) and torch.allclose(batched, joined, atol=1e-5)
    assert batched[-1].std() > 0  # the states are told apart


def test_mixed_tasks_batch_equals_separate_batches():
    a, b = ref_task("bw-05-00"), ref_task("bw-08-00")
    model = tiny_model(1).eval()
    items = [(build_hypergraph(t, 3, 3), build_hypergraph(t, 3, 3).node_features(t.initial_state()[None], t.n_facts)[0])
             for t in (a, b)]
    with torch.no_grad():
        together = model(collate(items))
        apart = torch.cat([model(collate([it])) for it in items], 1)
    assert torch.allclose(together, apart, atol=1e-5)


@pytest.mark.slow
def test_loss_falls_on_a_tiny_dataset(optimal):
    from planner.oracle import run_fast_downward
    items, labels = [], []
    for name in ("bw-04-01", "bw-05-02", "bw-06-03"):
        task = ref_task(name)
        plan = run_fast_downward(*ref_problem(name)).plan
        assert len(plan) == optimal[name]
        hg = build_hypergraph(task, 3, 3)
        for s in plan_samples(task, plan, name):
            items.append((hg, hg.node_features(s.state[None], task.n_facts)[0]))
            labels.append(s.label)
    y = torch.tensor(labels)
    model = tiny_model(2)
    opt = torch.optim.Adam(model.parameters(), lr=3e-3)
    batch = collate(items)
    first = hgn_loss(model(batch), y).item()
    for _ in range(150):
        loss = hgn_loss(model(batch), y)
        opt.zero_grad()
        loss.backward()
        opt.step()
    assert loss.item() < 0.1 * first


def test_loss_is_mean_squared_error_over_steps():
    out = torch.tensor([[1.0, 2.0], [3.0, 4.0]])
    assert hgn_loss(out, torch.tensor([1.0, 0.0])).item() == pytest.approx((0 + 4 + 4 + 16) / 4)


def test_saved_model_reloads_to_identical_outputs(tmp_path):
    task = ref_task("bw-07-02")
    model = tiny_model(3).eval()
    save_model(model, tmp_path / "m", {"domain": "blocksworld"})
    again, config = load_model(tmp_path / "m")
    hg = build_hypergraph(task, 3, 3)
    batch = TaskBatcher(hg)(hg.node_features(random_states(task, 5), task.n_facts))
    with torch.no_grad():
        assert torch.equal(model(batch), again(batch))
    assert config["domain"] == "blocksworld" and config["model"]["steps"] == 3


@pytest.mark.skipif(not SHIPPED.exists(), reason="shipped checkpoint not built yet")
@pytest.mark.parametrize("steps", [1, 10])
def test_hgn_heuristic_solves_a_problem_and_the_plan_validates(steps):
    from planner import load_task
    for task in (load_task(*domain_files("blocksworld", "scene-default")), ref_task("bw-07-04")):
        h = make_heuristic("hgn", task, model=SHIPPED, steps=steps)
        r = search(task, h, "astar", heuristic_name="hgn", time_limit=120)
        assert r.solved and validate(task, r.plan).valid


def test_bad_checkpoints_give_clear_errors(tmp_path):
    task = ref_task("bw-05-00")
    with pytest.raises(CheckpointError, match="checkpoint folder not found"):
        make_heuristic("hgn", task, model=tmp_path / "nope")
    model = tiny_model()
    save_model(model, tmp_path / "ok", {})
    corrupt = tmp_path / "corrupt"
    shutil.copytree(tmp_path / "ok", corrupt)
    (corrupt / "model.safetensors").write_bytes(b"\x00garbage" * 10)
    with pytest.raises(CheckpointError, match="corrupt weights"):
        make_heuristic("hgn", task, model=corrupt)
    (corrupt / "config.json").write_text("{not json")
    with pytest.raises(CheckpointError, match="corrupt config.json"):
        make_heuristic("hgn", task, model=corrupt)
    for m in (0, 4):
        with pytest.raises(CheckpointError, match=f"--hgn-steps {m} outside the trained range 1..3"):
            make_heuristic("hgn", task, model=tmp_path / "ok", steps=m)
    narrow = tmp_path / "narrow"
    save_model(STRIPSHGN(HGNConfig(max_senders=1, max_receivers=1, hidden=8, steps=2)), narrow, {})
    with pytest.raises(CheckpointError, match="model does not fit this task"):
        make_heuristic("hgn", task, model=narrow)
    mismatch = tmp_path / "mismatch"
    shutil.copytree(tmp_path / "ok", mismatch)
    cfg = json.loads((mismatch / "config.json").read_text())
    cfg["model"]["hidden"] = 8
    (mismatch / "config.json").write_text(json.dumps(cfg))
    with pytest.raises(CheckpointError, match="weights do not match config.json"):
        make_heuristic("hgn", task, model=mismatch)


def test_cli_reports_bad_checkpoint_with_exit_code(capsys, tmp_path):
    from tamp.cli import main
    from tamp.exitcodes import BAD_CHECKPOINT
    dom, prob = domain_files("blocksworld", "scene-default")
    code = main(["plan", str(dom), str(prob), "--heuristic", "hgn", "--model", str(tmp_path / "missing")])
    err = capsys.readouterr().err
    assert code == BAD_CHECKPOINT and err.count("\n") == 1 and "checkpoint folder not found" in err
