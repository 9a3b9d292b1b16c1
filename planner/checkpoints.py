"""Model checkpoints: a folder with `config.json` (format tag, every hyper-parameter, provenance)
and `model.safetensors` (the weights). No pickles: loading is safe for files from strangers.

The pair is replaced so that a reader, even after a kill mid-write, finds the old pair or the new
one: the new weights go to `model.next.safetensors`, then `config.json` (naming the weights'
SHA-256) replaces the old one, then the weights take their name; a reader uses whichever weights
file has the hash config.json names (checkpoints written before the hash was recorded load as
they are).

Every way such a folder can be wrong (missing, not a folder, corrupt JSON, another format,
corrupt weights, weights that do not fit the config) raises CheckpointError with one line
naming the file and the problem. Each model family (STRIPS-HGN, COD) wraps these with its format
tag and model class.
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from planner.errors import CheckpointError
from planner.files import atomic_path, write_atomic


WEIGHTS, NEXT_WEIGHTS = "model.safetensors", "model.next.safetensors"


def write_checkpoint(out_dir: str | Path, model, config: dict) -> None:
    """Write `model`'s weights and `config` (plus the weights' `weights_sha256`) into `out_dir`,
    replacing an earlier pair as the module docstring says."""
    from safetensors.torch import save_file

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / NEXT_WEIGHTS) as tmp:
        save_file({k: v.detach().contiguous() for k, v in model.state_dict().items()}, str(tmp))
    write_atomic(out / "config.json", json.dumps({**config, "weights_sha256": _sha256(out / NEXT_WEIGHTS)},
                                                 indent=2) + "\n")
    os.replace(out / NEXT_WEIGHTS, out / WEIGHTS)


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def weights_sha256(path: str | Path) -> str | None:
    """SHA-256 of a checkpoint folder's weights: the one its config.json records, else of its
    weights file (checkpoints written before configs recorded it); None where neither reads."""
    path = Path(path)
    try:
        recorded = json.loads((path / "config.json").read_text()).get("weights_sha256")
        return recorded or _sha256(weights_file(path))
    except (OSError, ValueError, AttributeError):
        return None


def _readable(file: Path) -> bool:
    """Whether `file` is a readable safetensors file."""
    from safetensors import SafetensorError, safe_open

    try:
        with safe_open(str(file), "pt"):
            return True
    except (SafetensorError, OSError, ValueError):
        return False


def weights_file(path: Path) -> Path:
    """The weights that belong to `path`/config.json (see the module docstring)."""
    try:
        expected = json.loads((path / "config.json").read_text()).get("weights_sha256")
    except (OSError, ValueError, AttributeError):
        expected = None
    if expected is None:
        return path / WEIGHTS
    for name in (WEIGHTS, NEXT_WEIGHTS):
        if (path / name).exists() and _sha256(path / name) == expected:
            return path / name
    if not (path / WEIGHTS).exists() or not _readable(path / WEIGHTS):
        return path / WEIGHTS  # reported as missing, or as corrupt, by the loader
    raise CheckpointError(f"{WEIGHTS} is not the one config.json names (its SHA-256 differs): "
                          "replaced by hand, or damaged", str(path / WEIGHTS))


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
        if isinstance(found, str) and found.split("/")[0] == fmt.split("/")[0]:
            raise CheckpointError(f"a {what} checkpoint of another format version ({found!r}; this code reads "
                                  f"{fmt!r}): train it again", str(cfg_file))
        raise CheckpointError(f"not a {what} checkpoint (format {found!r}, expected {fmt!r})", str(cfg_file))
    return config


def load_weights(model, path: str | Path):
    """Load the weights of checkpoint folder `path` (`weights_file`) into `model` (strict), flush
    subnormal weights, eval mode."""
    from safetensors import SafetensorError
    from safetensors.torch import load_file

    weights = weights_file(Path(path))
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
