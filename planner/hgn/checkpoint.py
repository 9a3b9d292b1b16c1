"""STRIPS-HGN checkpoints (format "strips-hgn/1"): see `planner.checkpoints` for the folder layout
and the checks that raise CheckpointError with one line naming the file and the problem."""
from __future__ import annotations

from pathlib import Path

from planner.checkpoints import load_weights, read_checkpoint_config, write_checkpoint
from planner.errors import CheckpointError

FORMAT = "strips-hgn/1"

__all__ = ["CheckpointError", "FORMAT", "load_model", "read_config", "save_model"]


def save_model(model, out_dir: str | Path, metadata: dict) -> None:
    """Write config.json (format, model hyper-parameters, `metadata`) + model.safetensors."""
    write_checkpoint(out_dir, model, {"format": FORMAT, "model": model.config.to_dict(), **metadata})


def read_config(path: str | Path) -> dict:
    return read_checkpoint_config(path, FORMAT, "STRIPS-HGN")


def load_model(path: str | Path):
    """(model in eval mode, config dict) from a checkpoint folder."""
    from planner.hgn.model import HGNConfig, STRIPSHGN

    config = read_config(path)
    try:
        model = STRIPSHGN(HGNConfig(**config["model"]))
    except (KeyError, TypeError) as e:
        raise CheckpointError(f"bad model section in config.json: {e}", str(Path(path) / "config.json"))
    return load_weights(model, path), config
