"""MOSAIC / OCCP checkpoints (format "occp/3": the flattened spatial read-out, the gated
embedding and the control modules' input statistics; "occp/1" and "occp/2" folders are refused
as another format version): see `planner.checkpoints`
for the folder layout and the checks that raise CheckpointError with one line naming the file
and the problem."""
from __future__ import annotations

from pathlib import Path

from planner.checkpoints import load_weights, read_checkpoint_config, write_checkpoint
from planner.errors import CheckpointError

FORMAT = "occp/3"


def save_policy(model, out_dir: str | Path, metadata: dict) -> None:
    """Write config.json (format, model hyper-parameters, `metadata`) + model.safetensors."""
    write_checkpoint(out_dir, model, {"format": FORMAT, "model": model.config.to_dict(), **metadata})


def load_policy(path: str | Path, env: str | None = None):
    """(policy network in eval mode, config dict); with `env`, CheckpointError unless trained on it."""
    from skills.policy.occp.config import PolicyConfig, saved_model_config
    from skills.policy.occp.model import PolicyNet

    config = read_checkpoint_config(path, FORMAT, "policy")
    if env is not None and config.get("env") != env:
        raise CheckpointError(f"a policy trained on {config.get('env')!r}, not {env!r}", str(path))
    try:
        model = PolicyNet(PolicyConfig(**saved_model_config(config["model"])))
    except (KeyError, TypeError, ValueError) as e:
        raise CheckpointError(f"bad model section in config.json: {e}", str(Path(path) / "config.json"))
    return load_weights(model, path), config


def boxes_differ_only(theirs, ours) -> bool:
    """Whether two policy configurations differ in the boxes fed (-gt-bb or the detector's) alone."""
    same = lambda c: (c.base, c.proprio, c.action_repeat)
    return theirs.gt_boxes != ours.gt_boxes and same(theirs) == same(ours)


def fed_other_boxes(policy, variant: str):
    """`policy`'s weights in the network of `variant`, which differs in the boxes fed alone (the same shapes)."""
    from dataclasses import replace

    from skills.policy.occp.model import PolicyNet

    net = PolicyNet(replace(policy.config, variant=variant))
    net.load_state_dict(policy.state_dict())
    return net.eval()
