"""COD / CTOD checkpoints (format "cod/1"): see `planner.checkpoints` for the folder layout and
the checks that raise CheckpointError with one line naming the file and the problem."""
from __future__ import annotations

from pathlib import Path

from planner.checkpoints import load_weights, read_checkpoint_config, write_checkpoint
from planner.errors import CheckpointError

FORMAT = "cod/1"


def save_detector(model, out_dir: str | Path, metadata: dict) -> None:
    """Write config.json (format, model hyper-parameters, `metadata`) + model.safetensors."""
    write_checkpoint(out_dir, model, {"format": FORMAT, "model": model.config.to_dict(), **metadata})


def load_detector(path: str | Path, env: str | None = None):
    """(detector in eval mode, config dict); with `env`, CheckpointError unless it was trained on it."""
    from perception.cod.config import CODConfig
    from perception.cod.model import ConditionedDetector

    config = read_checkpoint_config(path, FORMAT, "COD")
    if env is not None and config.get("env") != env:
        raise CheckpointError(f"a detector trained on {config.get('env')!r}, not {env!r}", str(path))
    try:
        model = ConditionedDetector(CODConfig(**config["model"]))
    except (KeyError, TypeError, ValueError) as e:
        raise CheckpointError(f"bad model section in config.json: {e}", str(Path(path) / "config.json"))
    return load_weights(model, path), config
