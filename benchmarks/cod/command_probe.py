"""How well a detector's demonstration encoder reads a command from a clip alone: the video
encoder and the command heads trained on the command loss (`tamp train-cod --command-epochs`),
then the share of held-out demonstrations, of other cube sets and scenes, whose pick and place
the heads name. Chooses `--video-pool` for the blocks detector:

    python benchmarks/cod/command_probe.py --pools mean max --epochs 30 \\
        --train runs/occp-blocks-data/panda-*.hdf5 runs/cod-blocks-demos/panda-{?,[0-3]?}.hdf5 \\
        --test runs/cod-blocks-demos/panda-4[0-7].hdf5

With `--holdout-variations` (pick-place) the held-out demonstrations are those of the given
variations in the --train datasets, trained on never: whether the encoder reads a pick and a
place it has seen, only not together (the thesis' generalisation test, Table 3.12):

    python benchmarks/cod/command_probe.py --pools mean max --train runs/cod-pick-place/panda.hdf5 \\
        --holdout-variations 1,6,11,16

Clips are rendered (or read from --cache, the cache `tamp train-cod` uses) at the detector's
default sizes: 4 frames of 64 px, from a 128 px camera.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np


def load_clips(paths: list[Path], cache: Path, workers: int) -> tuple[np.ndarray, np.ndarray]:
    """(clips, variation keys) of the successful demonstrations of demonstrator datasets."""
    from perception.cod.config import CODConfig
    from perception.cod.data import LABELS_VERSION, RENDER_DEPENDS, render_dataset
    from skills.render_cache import cached_all

    c = CODConfig()  # the settings of `tamp train-cod` (8 agent frames an episode), so its cache serves
    settings = dict(image_size=c.image_size, agent_frames=8, demo_frames=c.demo_frames, demo_size=c.demo_size)
    arrays = [a for a in cached_all(paths, cache, settings, render_dataset, {"labels": LABELS_VERSION}, None, workers,
                                    RENDER_DEPENDS) if "demos" in a]
    return np.concatenate([a["demos"] for a in arrays]), np.concatenate([a["demo_variation"] for a in arrays]).astype(str)


def accuracy(model, clips: np.ndarray, variations) -> tuple[float, float]:
    """(pick, place) share of `clips` whose command the heads name."""
    import torch

    from perception.cod.train import command_targets
    from perception.pixels import channels_first

    picks, places = command_targets(model.config, variations)
    model.eval()
    with torch.no_grad():
        embedding = torch.cat([model.embed_demo(channels_first(clips[i:i + 64])) for i in range(0, len(clips), 64)])
        read_picks, read_places = model.read_command(embedding)
        return (read_picks == picks).float().mean().item(), (read_places == places).float().mean().item()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--train", type=Path, nargs="+", required=True, metavar="DATASET")
    parser.add_argument("--test", type=Path, nargs="+", default=[], metavar="DATASET")
    parser.add_argument("--holdout-variations", default="", metavar="SPEC",
                        help="(pick-place) hold out these variations of the --train datasets instead of --test")
    parser.add_argument("--pools", nargs="+", default=["mean", "max"])
    parser.add_argument("--clip-frames", type=int, default=None, metavar="K",
                        help="read only the first K frames of each clip (e.g. 2: the pick shown, the place not yet)")
    parser.add_argument("--epochs", type=int, default=30)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--cache", type=Path, default=Path("runs/cod-frames"))
    parser.add_argument("--render-workers", type=int, default=2)
    args = parser.parse_args()

    import torch

    from perception.cod.config import CODConfig
    from perception.cod.model import ConditionedDetector
    from perception.cod.train import CODTrainConfig, command_parts, train_commands

    if bool(args.test) == bool(args.holdout_variations):
        parser.error("give either --test or --holdout-variations")
    torch.set_num_threads(2)
    train_clips, train_keys = load_clips(args.train, args.cache, args.render_workers)
    if args.test:
        test_clips, test_keys = load_clips(args.test, args.cache, args.render_workers)
    else:
        from tamp.arguments import UsageError, holdout_variations

        try:
            held = np.isin(train_keys, holdout_variations("pick-place", args.holdout_variations))
        except UsageError as e:
            parser.error(str(e))
        if not held.any():
            parser.error(f"--holdout-variations {args.holdout_variations}: no demonstration of the --train data")
        test_clips, test_keys = train_clips[held], train_keys[held]
        train_clips, train_keys = train_clips[~held], train_keys[~held]
    if args.clip_frames:
        train_clips, test_clips = train_clips[:, :args.clip_frames], test_clips[:, :args.clip_frames]
    parts = {command_parts(v) for v in np.concatenate([train_keys, test_keys])}
    picks, places = {p for p, _ in parts}, {q for _, q in parts}
    print(f"{len(train_clips)} training and {len(test_clips)} held-out demonstrations of {train_clips.shape[1]} "
          f"frames, {args.epochs} epochs, seed {args.seed}\n")
    print("| video pool | pick, held out | place, held out | pick, training | place, training | seconds |\n"
          "|---|---|---|---|---|---|")
    for pool in args.pools:
        torch.manual_seed(args.seed)
        model = ConditionedDetector(CODConfig(video_pool=pool, picks=tuple(sorted(picks)), places=tuple(sorted(places))))
        start = time.perf_counter()
        train_commands(model, train_clips, train_keys, CODTrainConfig(command_epochs=args.epochs, seed=args.seed),
                       progress=False)
        seconds = time.perf_counter() - start
        pick, place = accuracy(model, test_clips, test_keys)
        fitted = accuracy(model, train_clips, train_keys)
        print(f"| {pool} | {pick:.3f} | {place:.3f} | {fitted[0]:.3f} | {fitted[1]:.3f} | {seconds:.0f} |", flush=True)


if __name__ == "__main__":
    main()
