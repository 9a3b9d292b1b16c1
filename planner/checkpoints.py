"""Model checkpoints: a folder with `config.json` (format tag, every hyper-parameter, provenance)
and `model.safetensors` (the weights). No pickles: loading is safe for files from strangers.

Every way such a folder can be wrong (missing, not a folder, corrupt JSON, another format,
corrupt weights, weights that do not fit the config) raises CheckpointError with one line
naming the file and the problem. Each model family (STRIPS-HGN, COD) wraps these with its format
tag and model class.
"""
from __future__ import annotations

import json
from pathlib import Path

from planner.errors import CheckpointError
from planner.files import atomic_path, write_atomic


def write_checkpoint(out_dir: str | Path, model, config: dict) -> None:
    """Write `model`'s weights and `config` into `out_dir` (each file atomically; weights first)."""
    from safetensors.torch import save_file

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "model.safetensors") as tmp:
        save_file({k: v.detach().contiguous() for k, v in model.state_dict().items()}, str(tmp))
    write_atomic(out / "config.json", json.dumps(config, indent=2) + "\n")


def read_checkpoint_config(path: str | Path, fmt: str, what: str) -> dict:
    """The config.json of checkpoint folder `path`, checked to carry format tag `fmt` (a `what`)."""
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
    if not isinstance(config, dict) or config.get("format") != fmt:
        found = config.get("format") if isinstance(config, dict) else None
        raise CheckpointError(f"not a {what} checkpoint (format {found!r}, expected {fmt!r})", str(cfg_file))
    return config


def load_weights(model, path: str | Path):
    """Load `path`/model.safetensors into `model` (strict), flush subnormal weights, eval mode."""
    from safetensors import SafetensorError
    from safetensors.torch import load_file

    weights = Path(path) / "model.safetensors"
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
    flush_subnormals(model)
    return model.eval()


def flush_subnormals(model) -> None:
    """Set the weights below float32's smallest normal number to zero, in place.

    Weight decay leaves many weights of a trained network subnormal (about 4% of the shipped
    STRIPS-HGN opt model's); CPUs compute with subnormal operands many times slower, which made
    scoring 3-5x slower. Zeroing them changes no output (they are below 1.2e-38)."""
    import torch

    tiny = torch.finfo(torch.float32).tiny
    with torch.no_grad():
        for p in model.parameters():
            p.masked_fill_(p.abs() < tiny, 0.0)
