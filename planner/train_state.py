"""A training run's resumable state (weights, optimiser, scheduler, counters) as ONE safetensors
file, `state.safetensors`, written atomically after every epoch: a kill leaves the previous
epoch's state or this one's, never a mix. The counters and the optimiser's hyper-parameters are
JSON in the file's metadata; nothing is pickled."""
from __future__ import annotations

import json
from pathlib import Path

import torch

from planner.errors import CheckpointError
from planner.files import atomic_path

STATE_FILE = "state.safetensors"


def save_training_state(path: Path, model, opt, sched, info: dict) -> None:
    """Write the state of `model`, `opt`, `sched` and the JSON-able `info` to path/state.safetensors."""
    from safetensors.torch import save_file

    path.mkdir(parents=True, exist_ok=True)
    tensors = {f"model.{k}": v.detach().contiguous() for k, v in model.state_dict().items()}
    opt_state = opt.state_dict()
    for i, st in opt_state["state"].items():
        for k, v in st.items():
            tensors[f"opt.{i}.{k}"] = torch.as_tensor(v).contiguous()
    meta = {"info": info, "param_groups": opt_state["param_groups"], "scheduler": sched.state_dict()}
    with atomic_path(path / STATE_FILE) as tmp:
        save_file(tensors, str(tmp), metadata={"training": json.dumps(meta)})


def load_training_state(path: Path, model, opt, sched) -> dict | None:
    """Restore a saved state into `model`, `opt`, `sched` and return its `info`; None if there is none.
    CheckpointError (naming --no-resume) if the file is corrupt or from another run's shape."""
    from safetensors import SafetensorError, safe_open

    file = path / STATE_FILE
    if not file.exists():
        return None
    try:
        with safe_open(str(file), framework="pt") as f:
            meta = json.loads(f.metadata()["training"])
            tensors = {k: f.get_tensor(k) for k in f.keys()}
        model.load_state_dict({k[6:]: v for k, v in tensors.items() if k.startswith("model.")})
        state: dict = {}
        for k, v in tensors.items():
            if k.startswith("opt."):
                _, i, name = k.split(".", 2)
                state.setdefault(int(i), {})[name] = v
        opt.load_state_dict({"state": state, "param_groups": meta["param_groups"]})
        sched.load_state_dict(meta["scheduler"])
    except (SafetensorError, OSError, KeyError, TypeError, ValueError, RuntimeError) as e:
        first = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise CheckpointError(f"corrupt or foreign training state ({first}); delete it or pass --no-resume",
                              str(file))
    return meta["info"]


def warmup_cosine(opt, warmup_steps: int, total_steps: int):
    """A LambdaLR scheduler: linear warm-up over `warmup_steps`, then cosine decay to 0 at `total_steps`."""
    import math

    return torch.optim.lr_scheduler.LambdaLR(opt, lambda s: min(1.0, (s + 1) / warmup_steps)
                                             * 0.5 * (1 + math.cos(math.pi * min(s, total_steps) / total_steps)))
