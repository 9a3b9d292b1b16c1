"""STRIPS-HGN checkpoints: a folder with config.json and model.safetensors (no pickles).

`load_model` checks everything a stranger's folder can get wrong and raises
CheckpointError with one line naming the file and the problem.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

from planner.errors import PlanningInputError

FORMAT = "strips-hgn/1"


class CheckpointError(PlanningInputError):
    """A missing, corrupt or incompatible checkpoint."""


def save_model(model, out_dir: str | Path, metadata: dict) -> None:
    """Write config.json + model.safetensors atomically (temporary names, then rename)."""
    from safetensors.torch import save_file
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    config = {"format": FORMAT, "model": model.config.to_dict(), **metadata}
    tmp_w, tmp_c = out / ".model.safetensors.tmp", out / ".config.json.tmp"
    save_file({k: v.detach().contiguous() for k, v in model.state_dict().items()}, str(tmp_w))
    tmp_c.write_text(json.dumps(config, indent=2) + "\n")
    os.replace(tmp_w, out / "model.safetensors")
    os.replace(tmp_c, out / "config.json")


def read_config(path: str | Path) -> dict:
    path = Path(path)
    if not path.is_dir():
        raise CheckpointError("checkpoint folder not found" if not path.exists() else
                              "a checkpoint is a folder with config.json and model.safetensors", str(path))
    cfg_file = path / "config.json"
    try:
        config = json.loads(cfg_file.read_text())
    except FileNotFoundError:
        raise CheckpointError("config.json missing", str(path))
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise CheckpointError(f"corrupt config.json: {e}", str(cfg_file))
    if not isinstance(config, dict) or config.get("format") != FORMAT:
        raise CheckpointError(f"not a STRIPS-HGN checkpoint (format {config.get('format') if isinstance(config, dict) else None!r}, "
                              f"expected {FORMAT!r})", str(cfg_file))
    return config


def load_model(path: str | Path):
    """(model in eval mode, config dict) from a checkpoint folder."""
    from safetensors import SafetensorError
    from safetensors.torch import load_file

    from planner.hgn.model import HGNConfig, STRIPSHGN
    path = Path(path)
    config = read_config(path)
    try:
        model = STRIPSHGN(HGNConfig(**config["model"]))
    except (KeyError, TypeError) as e:
        raise CheckpointError(f"bad model section in config.json: {e}", str(path / "config.json"))
    weights = path / "model.safetensors"
    if not weights.exists():
        raise CheckpointError("model.safetensors missing", str(path))
    try:
        state = load_file(str(weights))
    except (SafetensorError, OSError, ValueError) as e:
        raise CheckpointError(f"corrupt weights: {' '.join(str(e).split())}", str(weights))
    try:
        model.load_state_dict(state, strict=True)
    except RuntimeError as e:
        first = str(e).splitlines()[0] if str(e) else "mismatch"
        raise CheckpointError(f"weights do not match config.json: {first}", str(weights))
    model.eval()
    return model, config
