"""Every shipped model in checkpoints/ loads with the code of this checkout (a format change that
leaves a shipped folder behind fails here, not in a user's first command)."""
import json
from pathlib import Path

import pytest

CHECKPOINTS = Path(__file__).resolve().parents[1] / "checkpoints"
SHIPPED = sorted(p for p in CHECKPOINTS.iterdir() if (p / "config.json").exists())


def test_the_shipped_folders_are_there():
    assert {p.name for p in SHIPPED} >= {"hgn-blocksworld-opt", "hgn-blocksworld-noopt", "cod-blocks",
                                         "cod-pick-place", "occp-pick-place"}


@pytest.mark.parametrize("folder", SHIPPED, ids=lambda p: p.name)
def test_a_shipped_checkpoint_loads_with_this_code(folder):
    pytest.importorskip("torch")
    family = json.loads((folder / "config.json").read_text())["format"].split("/")[0]
    if family == "strips-hgn":
        from planner.hgn.checkpoint import load_model
        load_model(folder)
    elif family == "cod":
        from perception.cod.checkpoint import load_detector
        load_detector(folder, json.loads((folder / "config.json").read_text())["env"])
    elif family == "occp":
        from skills.policy.occp.checkpoint import load_policy
        load_policy(folder, json.loads((folder / "config.json").read_text())["env"])
    else:
        pytest.fail(f"{folder}: no loader for format family {family!r}")
