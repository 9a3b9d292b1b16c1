"""Every shipped model in checkpoints/ loads with the code of this checkout (a format change that
leaves a shipped folder behind fails here, not in a user's first command), with the weights of
its file, for the env its folder is named after."""
import json
from pathlib import Path

import pytest

CHECKPOINTS = Path(__file__).resolve().parents[1] / "checkpoints"
SHIPPED = sorted(p for p in CHECKPOINTS.iterdir() if (p / "config.json").exists())
ENVS = ("pick-place", "blocks")  # folder names end in the env they were trained on (COD, OCCP)


def test_the_shipped_folders_are_there():
    assert {p.name for p in SHIPPED} >= {"hgn-blocksworld-opt", "hgn-blocksworld-noopt", "cod-blocks",
                                         "cod-pick-place", "ctod-blocks", "ctod-pick-place", "occp-pick-place", "occp-blocks",
                                         "cod-unseen-pick-place", "occp-unseen-pick-place",
                                         "mosaic-recipe-pick-place"}


def _load(folder: Path):
    family = json.loads((folder / "config.json").read_text())["format"].split("/")[0]
    env = next((e for e in ENVS if folder.name.endswith(e)), None)
    if family == "strips-hgn":
        from planner.hgn.checkpoint import load_model
        return load_model(folder)
    if family == "cod":
        from perception.cod.checkpoint import load_detector
        return load_detector(folder, env)
    if family == "occp":
        from skills.policy.occp.checkpoint import load_policy
        return load_policy(folder, env)
    pytest.fail(f"{folder}: no loader for format family {family!r}")


@pytest.mark.parametrize("folder", SHIPPED, ids=lambda p: p.name)
def test_a_shipped_checkpoint_loads_with_its_weights_in_eval_mode(folder):
    torch = pytest.importorskip("torch")
    from safetensors.torch import load_file

    model, _ = _load(folder)
    assert not model.training
    stored = load_file(str(folder / "model.safetensors"))
    state = model.state_dict()
    assert set(state) == set(stored)
    for name, tensor in stored.items():  # equal up to the subnormals loading flushes to 0
        assert torch.allclose(state[name].float(), tensor.float(), rtol=0, atol=1e-37), name
