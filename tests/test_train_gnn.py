"""`tamp generate` and `tamp train-gnn`: uniform generator, cached labels, deterministic resume."""
import json
from collections import Counter

import pytest

from domains.blocksworld.generator import lah, random_state
from planner import load_task
from tamp.cli import main


def test_lah_numbers():
    assert [lah(4, k) for k in range(1, 5)] == [24, 36, 12, 1]
    assert sum(lah(5, k) for k in range(1, 6)) == 501  # BlocksWorld states of 5 blocks


def test_generator_is_uniform_over_states():
    import random
    rng = random.Random(0)
    counts = Counter(tuple(sorted(map(tuple, random_state(["a", "b", "c"], rng)))) for _ in range(13000))
    assert len(counts) == 13  # all states of 3 blocks
    assert max(counts.values()) < 1.15 * 1000 and min(counts.values()) > 0.85 * 1000


def test_generate_writes_parseable_seeded_problems(tmp_path, capsys):
    assert main(["generate", "blocksworld", str(tmp_path / "a"), "--blocks", "3-4", "--per-size", "2", "--seed", "7"]) == 0
    assert main(["generate", "blocksworld", str(tmp_path / "b"), "--blocks", "4", "--per-size", "3", "--seed", "7"]) == 0
    a, b = tmp_path / "a", tmp_path / "b"
    assert sorted(p.name for p in a.glob("bw-*.pddl")) == ["bw-03-00.pddl", "bw-03-01.pddl", "bw-04-00.pddl", "bw-04-01.pddl"]
    assert (a / "bw-04-01.pddl").read_text() == (b / "bw-04-01.pddl").read_text()  # same seed, same problem
    task = load_task(a / "domain.pddl", a / "bw-04-00.pddl")
    assert len(task.goal) == 4 and task.n_facts == 16 + 4 + 4 + 4 + 1


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    pytest.importorskip("torch")
    root = tmp_path_factory.mktemp("hgn")
    common = ["train-gnn", "--train-blocks", "3-4", "--per-size", "3", "--hidden", "8", "--steps", "2",
              "--batch-size", "8", "--jobs", "1", "--data", str(root / "data"), "--seed", "3"]
    assert main(common + ["--epochs", "2", "--out", str(root / "resumed")]) == 0
    assert main(common + ["--epochs", "4", "--out", str(root / "resumed")]) == 0
    assert main(common + ["--epochs", "4", "--out", str(root / "straight")]) == 0
    return root


def test_training_resumes_deterministically(trained):
    from safetensors.torch import load_file
    import torch
    a = load_file(str(trained / "resumed" / "model.safetensors"))
    b = load_file(str(trained / "straight" / "model.safetensors"))
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
    from safetensors import safe_open
    with safe_open(str(trained / "resumed" / ".train-state" / "state.safetensors"), framework="pt") as f:
        state = json.loads(f.metadata()["training"])  # counters travel in the state file's metadata
    assert state["info"]["epoch"] == 4 and len(state["info"]["history"]) == 4


def test_checkpoint_config_describes_training(trained):
    cfg = json.loads((trained / "straight" / "config.json").read_text())
    assert cfg["model"] == {"max_senders": 3, "max_receivers": 3, "hidden": 8, "steps": 2}
    assert cfg["data"]["labels"] == "opt" and cfg["data"]["train_blocks"] == [3, 4]
    assert cfg["data"]["problems_solved"] == 6 and cfg["training"]["weight_decay"] == 2.5e-4
    labels = sorted((trained / "data" / "labels" / "opt").glob("*.json"))
    assert len(labels) == 6 and json.loads(labels[0].read_text())["config"] == "astar-lmcut"


def test_init_from_starts_at_the_given_weights_and_rejects_other_shapes(trained, tmp_path):
    from tamp.exitcodes import BAD_CHECKPOINT
    common = ["train-gnn", "--train-blocks", "3-4", "--per-size", "3", "--steps", "2", "--batch-size", "8",
              "--jobs", "1", "--data", str(trained / "data"), "--seed", "3", "--epochs", "1",
              "--init-from", str(trained / "straight")]
    assert main(common + ["--hidden", "16", "--out", str(tmp_path / "wide")]) == BAD_CHECKPOINT
    assert main(common + ["--hidden", "8", "--lr", "1e-9", "--out", str(tmp_path / "tuned")]) == 0
    from safetensors.torch import load_file
    import torch
    start = load_file(str(trained / "straight" / "model.safetensors"))
    tuned = load_file(str(tmp_path / "tuned" / "model.safetensors"))
    assert all(torch.allclose(start[k], tuned[k], atol=1e-6) for k in start)  # lr ~ 0: still the start


def test_a_corrupt_training_state_is_one_line_naming_no_resume(trained, tmp_path, capsys):
    """A torn state file (a kill mid-write elsewhere, a bad disk) is reported, not a traceback;
    --no-resume starts afresh over it."""
    import shutil

    from tamp.exitcodes import BAD_CHECKPOINT
    run = tmp_path / "run"
    shutil.copytree(trained / "resumed", run)
    state = run / ".train-state" / "state.safetensors"
    state.write_bytes(state.read_bytes()[:100])
    common = ["train-gnn", "--train-blocks", "3-4", "--per-size", "3", "--hidden", "8", "--steps", "2",
              "--batch-size", "8", "--jobs", "1", "--data", str(trained / "data"), "--seed", "3", "--epochs", "5",
              "--out", str(run)]
    capsys.readouterr()
    assert main(common) == BAD_CHECKPOINT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--no-resume" in err and "state.safetensors" in err
    assert main(common + ["--no-resume", "--epochs", "1"]) == 0
