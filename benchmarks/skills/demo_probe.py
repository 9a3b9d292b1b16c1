"""Does a policy use its demonstration? On agent episodes (give ones it was not trained on), every
sample is fed a demonstration of its own variation ("own"), then another demonstration of its own
variation ("own, another": what any change of demonstration does), one of another object to the
same place ("other object") and one of the same object to another place ("other place"); last, its
own demonstration with the agent frame of a random sample of another episode, its proprioception
kept ("own; another episode's frame": whether the network looks at its image at all). Printed
per policy, demonstration and module (reaching: the samples up to and including the expert's
first close; placing: after it): the behaviour-cloning NLL of the expert's action, its rise over
the "own" demonstration's, and how far the arm action (the mixture's mode, x y z) moves from the
"own" one's, beside the mean size of the expert's x y z labels. Then each policy's gate on the
control embedding (`ControlModule.z_gate`; the first layer's weights can make up for a small
one: the other-frame row says whether the image reaches the actions) and how much its control
embedding varies across the samples, beside a fresh network's of the same configuration (a
spread near 0: the backbone gives one embedding whatever it is fed; a batch norm keeps each
feature's spread over a training batch at its learned scale, so for it the figure says less and
the other-frame row more); and whether the demonstration tokens hold the pick object and the
place at all (a leave-one-out linear read-out over the probe's demonstrations, beside a fresh
network's: one well above chance with no rise in the rows says the control does not use what the
tokens hold; one at chance may also be a read-out too weak for its few demonstrations, the more
so for a small object whose token changes with the scene). A network that ignores its
demonstration shows no rise and no move; one that follows it shows both for the swaps, most in
the reaching module for "other object", and little for "own, another". Samples whose variation has
fewer than two demonstrations, or none to swap to, are left out of the rows that need them.

Box-fed variants get the samples' ground-truth boxes in every condition (not the detector's, which
would change with the demonstration), so their rows measure what the backbone takes from the
demonstration beyond the boxes.

    python benchmarks/skills/demo_probe.py --policy checkpoints/mosaic-pick-place checkpoints/occp-pick-place \
        --data runs/probe-pp/ur5e.hdf5 runs/probe-pp/panda.hdf5 --env pick-place

It reads the frames cache `tamp train-policy` writes (rendering the datasets first if missing).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch

from perception.pixels import channels_first

SWAPS = ("own", "own, another", "other object", "other place")
OTHER_FRAME = "own; another episode's frame"
BATCH = 128
SPREAD_SAMPLES = 256
READOUT_RIDGE = 0.01


def swapped_demos(samples, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Per entry of SWAPS, one demonstration index per sample (-1 where there is none to take):
    random ones of the sample's own variation (two different ones), of another pick with the same
    place, of the same pick with another place (variations are 'env/pick/place')."""
    parts = lambda v: v.split("/")[1:]
    demo_parts = [parts(v) for v in samples.demo_variation]
    wanted = {"other object": lambda p, q: p[0] != q[0] and p[1] == q[1],
              "other place": lambda p, q: p[0] == q[0] and p[1] != q[1]}
    out = {swap: np.full(len(samples), -1) for swap in SWAPS}
    for v in np.unique(samples.variation):
        mine = np.flatnonzero(samples.variation == v)
        own = np.flatnonzero(samples.demo_variation == v)
        if not len(own):
            continue
        out["own"][mine] = rng.choice(own, len(mine))
        if len(own) > 1:
            out["own, another"][mine] = [rng.choice(own[own != i]) for i in out["own"][mine]]
        for swap, fits in wanted.items():
            pool = [i for i, q in enumerate(demo_parts) if fits(parts(v), q)]
            if pool:
                out[swap][mine] = rng.choice(pool, len(mine))
    return out


def other_frames(samples, rng: np.random.Generator) -> np.ndarray:
    """Per sample, a random sample of another agent episode (its frame stands in for the sample's)."""
    picks = rng.integers(0, len(samples), len(samples))
    for _ in range(100):  # redraw the picks that fell in the sample's own episode
        same = samples.episode[picks] == samples.episode
        if not same.any():
            break
        picks[same] = rng.integers(0, len(samples), same.sum())
    return picks


def conditions(samples, rng: np.random.Generator) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per row name, (demonstration index, agent-frame sample index) per sample; a demonstration
    index of -1 leaves the sample out of that row (and of every row where the own one is -1)."""
    swaps = swapped_demos(samples, rng)
    own_frames = np.arange(len(samples))
    return {**{swap: (idx, own_frames) for swap, idx in swaps.items()},
            OTHER_FRAME: (swaps["own"], other_frames(samples, rng))}


@torch.no_grad()
def outputs(net, samples, tokens: torch.Tensor, demo_idx: np.ndarray,
            frame_idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(per-sample NLL of the expert's action, the arm action's mode x y z) with the demonstrations
    `demo_idx` of `tokens` (every demonstration's, computed once) and the agent frames of samples
    `frame_idx`; a -1 index gives a value the rows leave out."""
    from skills.policy import mixture

    demo_idx = np.maximum(demo_idx, 0)
    nll, modes = [], []
    for start in range(0, len(samples), BATCH):
        s = slice(start, start + BATCH)
        z = net.backbone(channels_first(samples.images[frame_idx[s]]), tokens[demo_idx[s]])
        params = net.control_params(z, torch.from_numpy(np.nan_to_num(samples.boxes[s], nan=0.0)),
                                    torch.from_numpy(samples.proprio[s]), torch.from_numpy(samples.placing[s]))
        actions = torch.from_numpy(samples.actions[s])
        nll.append(-mixture.log_prob(params, actions, net.config.bins).sum(-1).numpy())
        modes.append(mixture.mode(params)[:, :3].numpy())
    return np.concatenate(nll), np.concatenate(modes)


def rows(name: str, net, samples, conds: dict[str, tuple[np.ndarray, np.ndarray]],
         tokens: torch.Tensor) -> list[str]:
    """The table rows of one policy: per condition and module, samples, NLL, its rise over the
    own demonstration's and the arm action's move (`tokens`: every demonstration's)."""
    base_nll, base_mode = outputs(net, samples, tokens, *conds["own"])
    label_size = np.abs(samples.actions[:, :3]).mean(1)
    out = []
    for cond, (demo_idx, frame_idx) in conds.items():
        nll, mode = (base_nll, base_mode) if cond == "own" else outputs(net, samples, tokens, demo_idx, frame_idx)
        move = np.abs(mode - base_mode).mean(1)
        for module, where in (("reaching", ~samples.placing), ("placing", samples.placing)):
            m = where & (conds["own"][0] >= 0) & (demo_idx >= 0)
            out.append(f"| {name} | {cond} | {module} | {m.sum()} | {nll[m].mean():.2f} | "
                       f"{nll[m].mean() - base_nll[m].mean():+.2f} | {move[m].mean():.3f} | {label_size[m].mean():.3f} |")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--policy", type=Path, nargs="+", required=True, help="policy checkpoint folders")
    ap.add_argument("--data", type=Path, nargs="+", required=True, help="agent and demonstrator datasets")
    ap.add_argument("--env", required=True, choices=("blocks", "pick-place"))
    ap.add_argument("--cache", type=Path, default=Path("runs/policy-frames"))
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    from skills.policy.occp.checkpoint import load_policy
    from skills.policy.occp.data import load

    torch.set_num_threads(2)
    print("| policy | demonstration | module | samples | NLL | rise | arm move (mode x y z) | expert label size |")
    print("|---|---|---|---|---|---|---|---|")
    gates, loaded = [], {}  # loaded: (samples, conditions) per frame settings, shared by the policies with them
    for path in args.policy:
        net, _ = load_policy(path, args.env)
        c = net.config
        settings = (c.image_size, c.action_repeat, c.demo_frames, c.demo_size)
        if settings not in loaded:
            samples = load(args.data, args.env, args.cache, *settings)
            loaded[settings] = samples, conditions(samples, np.random.default_rng(args.seed))
        samples, conds = loaded[settings]
        fresh = fresh_network(net, args.seed)
        with torch.no_grad():
            tokens = [model.backbone.demo_tokens(channels_first(samples.demos)) for model in (net, fresh)]
        print("\n".join(rows(f"`{path}` ({c.variant})", net, samples, conds, tokens[0])), flush=True)
        spread = [embedding_spread(model, samples, conds["own"][0], t, args.seed) for model, t in zip((net, fresh), tokens)]
        readout = [demo_readout(t.numpy(), samples.demo_variation) for t in tokens]
        gates.append(f"`{path}`: gate {gate_line(net)}; embedding spread {spread[0]:.3f} (fresh network: {spread[1]:.3f}); "
                     f"demonstration tells object {readout[0][0]:.2f} / place {readout[0][1]:.2f} "
                     f"(fresh: {readout[1][0]:.2f} / {readout[1][1]:.2f})")
    print("\nThe control embedding's gate (the factor it enters the control modules with) and its spread across "
          "the samples (per feature the standard deviation over samples, averaged, over the root mean square); "
          f"how well the demonstration tokens of the {len(samples.demos)} demonstrations tell their pick object "
          "and their place (leave-one-out ridge read-out; chance 1 / classes):\n")
    print("\n".join(f"- {line}" for line in gates))


def gate_line(net) -> str:
    """Each control module's learned gate on the control embedding (`ControlModule.z_gate`)."""
    gates = [f"{name} {m.z_gate.item():+.3f}" for name, m in net.control.items() if m.z_gate is not None]
    return ", ".join(gates) or "none (the control embedding is the module's only input)"


def demo_readout(tokens: np.ndarray, demo_variation: np.ndarray) -> tuple[float, float]:
    """(object, place): the leave-one-out accuracy of telling each demonstration's pick object and
    its place from its tokens (`tokens`: one row per demonstration) by a linear read-out: ridge
    regression, with an unpenalised intercept, on one-hot classes over the flattened, standardised
    tokens, penalty READOUT_RIDGE (the kernel's diagonal is 1 on average); each demonstration is
    predicted by the fit without it (the exact leave-one-out residual of a linear smoother)."""
    n = len(tokens)
    x = tokens.reshape(n, -1).astype(np.float64)
    x = (x - x.mean(0)) / (x.std(0) + 1e-8)
    kernel = x @ x.T / x.shape[1]
    # hat matrix: the centred features' ridge smoother plus the intercept's mean (x is centred, so
    # the two are orthogonal); without the mean a held-out label would be read back from itself.
    # K (K + lambda I)^-1 = (K + lambda I)^-1 K: the two commute, so one solve gives it
    hat = np.linalg.solve(kernel + READOUT_RIDGE * np.eye(n), kernel) + 1.0 / n
    leverage = np.diag(hat)[:, None]  # < 1 for a positive penalty and n > 1
    accuracies = []
    for part in (1, 2):  # variations are 'env/pick/place'
        labels = np.array([v.split("/")[part] for v in demo_variation])
        classes = np.unique(labels)
        y = (labels[:, None] == classes).astype(np.float64)
        held_out = (hat @ y - leverage * y) / (1 - leverage)
        accuracies.append(float(np.mean(held_out.argmax(1) == np.searchsorted(classes, labels))))
    return accuracies[0], accuracies[1]


def fresh_network(net, seed: int):
    """A fresh network of `net`'s configuration, seeded with `seed`, in training mode (a batch norm
    normalises as in training)."""
    from skills.policy.occp.model import PolicyNet

    torch.manual_seed(seed)
    return PolicyNet(net.config)


@torch.no_grad()
def embedding_spread(net, samples, demo_idx: np.ndarray, tokens: torch.Tensor, seed: int) -> float:
    """The control embedding of `net` across up to SPREAD_SAMPLES samples picked with `seed`, each
    with its demonstration `demo_idx` (`tokens`: every demonstration's): per feature the standard
    deviation over samples, averaged, over the root mean square."""
    pick = np.random.default_rng(seed).permutation(np.flatnonzero(demo_idx >= 0))[:SPREAD_SAMPLES]
    z = net.backbone(channels_first(samples.images[pick]), tokens[demo_idx[pick]])
    return (z.std(0).mean() / z.pow(2).mean().sqrt()).item()


if __name__ == "__main__":
    main()
