"""`tamp train-cod`: train the Conditioned Object Detector (COD / CTOD) on episode datasets."""
from __future__ import annotations

import sys
from pathlib import Path

from tamp.arguments import (UsageError, add_subcommand, add_verbose, apply_verbose, epoch_summary,
                            holdout_variations, non_negative, positive)
from tamp.exitcodes import SUCCESS


def add_parser(sub) -> None:
    from perception.cod.config import CONDITIONS, CODConfig, VARIANTS, VIDEO_POOLS
    from skills.sim import ENVS

    d = CODConfig()
    p = add_subcommand(sub, "train-cod", "train the conditioned object detector",
                       "Pair agent (UR5e) and demonstrator (Panda) episodes of the same command variation, render "
                       "the frames the detector uses from the stored states (cached in --cache), train, and write "
                       "OUT/config.json + OUT/model.safetensors (best validation loss; with --holdout-variations the "
                       "last epoch's: no epoch is chosen on the test variations). Resumes a run in OUT.")
    p.add_argument("--env", choices=list(ENVS), required=True, help="the task the datasets hold")
    p.add_argument("--data", type=Path, nargs="+", required=True, metavar="DATASET",
                   help="agent and demonstrator datasets (tamp collect, --no-render is enough)")
    p.add_argument("--variant", choices=list(VARIANTS), default="cod",
                   help="cod: target and place boxes; ctod: target only")
    p.add_argument("--out", type=Path, required=True, help="checkpoint folder")
    p.add_argument("--width", type=positive(int), default=d.width, help="channels of the first stage (w, 2w, 4w)")
    p.add_argument("--image-size", type=positive(int), default=d.image_size, metavar="PX", help="agent image size")
    p.add_argument("--agent-frames", type=positive(int), default=8, help="frames rendered per agent episode")
    p.add_argument("--epochs", type=positive(int), default=8, help="passes over the training frames")
    p.add_argument("--lr", type=positive(float), default=1e-3, help="AdamW peak learning rate")
    p.add_argument("--holdout-variations", default="", metavar="SPEC",
                   help="variations validated on and never trained on: comma-separated keys or 1-based indices "
                        "(pick-place: the thesis' 1-16; the thesis' generalisation test holds out 1,6,11,16) "
                        "(default: none)")
    p.add_argument("--seed", type=int, default=0, help="seed of the split, initialisation and batches")
    p.add_argument("--cache", type=Path, default=Path("runs/cod-frames"), help="rendered frames, per dataset")
    p.add_argument("--render-workers", type=positive(int), default=1, metavar="N",
                   help="render the datasets not in --cache yet in N processes (one dataset each)")
    p.add_argument("--init-from", type=Path, default=None, metavar="DIR",
                   help="start from this detector's weights (its --variant, --width and --image-size must be the ones given), "
                        "e.g. to train on relabelled or more data")
    p.add_argument("--video-pool", choices=list(VIDEO_POOLS), default=None,
                   help="how the demonstration encoder pools over time and space (default: max, or --init-from's)")
    p.add_argument("--reinit-video", action="store_true",
                   help="with --init-from: fresh weights for the demonstration encoder and the command heads")
    p.add_argument("--condition", choices=list(CONDITIONS), default=None,
                   help="what conditions the detector: the demonstration's embedding, the command heads' "
                        "pick and place distributions read from it, or (split, cod only) a pick embedding of the "
                        "clip's first frames for the target classes and a place embedding for the place classes "
                        "(default: embedding, or --init-from's)")
    p.add_argument("--command-epochs", type=non_negative(int), default=0, metavar="N",
                   help="first train the demonstration encoder alone for N passes on what each command picks and places")
    p.add_argument("--no-resume", action="store_true", help="start afresh even if OUT holds a training state")
    add_verbose(p)
    p.set_defaults(run=run)


def _pool_of(start, args) -> str:
    """The demonstration encoder's pooling when --video-pool is not given: the start's, else that
    of the run being resumed in OUT (a config.json written before the option reads as mean), else max."""
    if start is not None:
        return start.config.video_pool
    config = args.out / "config.json"
    if not args.no_resume and config.exists():
        import json

        try:
            return json.loads(config.read_text()).get("model", {}).get("video_pool", "mean")
        except (OSError, ValueError, AttributeError):
            pass  # an unreadable OUT is reported where the training state is read
    return "max"


def run(args) -> int:
    from dataclasses import replace

    from perception.cod import data
    from perception.cod.checkpoint import load_detector
    from perception.cod.config import CODConfig
    from perception.cod.train import CODTrainConfig, command_vocabulary, train, training_metadata
    from tamp import __version__
    from tqdm import tqdm

    apply_verbose(args)
    holdout = holdout_variations(args.env, args.holdout_variations)
    episodes = data.check_datasets(args.data, args.env)
    try:  # the config's own checks (e.g. --condition split is for --variant cod), as one usage line
        model_cfg = CODConfig(variant=args.variant, width=args.width, image_size=args.image_size,
                              **({"condition": args.condition} if args.condition else {}))
    except ValueError as e:
        raise UsageError(f"--variant {args.variant} --condition {args.condition}: {e}") from None
    start = None
    if args.init_from is not None:  # checked before any rendering
        start, _ = load_detector(args.init_from, args.env)
        ours = (model_cfg.variant, model_cfg.width, model_cfg.image_size)
        theirs = (start.config.variant, start.config.width, start.config.image_size)
        if ours != theirs:
            raise UsageError(f"--init-from {args.init_from}: variant, width, image size {theirs}, not {ours}")
        if args.condition not in (None, start.config.condition):
            raise UsageError(f"--init-from {args.init_from}: conditioned on its {start.config.condition}, "
                             f"not --condition {args.condition}")
        model_cfg = start.config
    model_cfg = replace(model_cfg, video_pool=args.video_pool or _pool_of(start, args))
    if start is not None and model_cfg.video_pool != start.config.video_pool and not args.reinit_video:
        print(f"note: --init-from {args.init_from}'s demonstration encoder was trained {start.config.video_pool}-pooled "
              f"and now runs {model_cfg.video_pool}-pooled; --reinit-video starts it afresh", file=sys.stderr)
    if args.reinit_video:
        if start is None:
            raise UsageError("--reinit-video needs --init-from")
        import torch

        torch.manual_seed(args.seed)
        start.config = model_cfg
        start.reset_video()
    with tqdm(total=episodes, desc="frames (rendered or cached)", unit="episode") as bar:
        frames = data.load(args.data, args.env, args.cache, model_cfg.image_size, args.agent_frames,
                           model_cfg.demo_frames, model_cfg.demo_size, progress=bar.update, workers=args.render_workers)
    unknown = sorted(set(holdout) - set(frames.variation))
    if unknown:
        raise UsageError(f"--holdout-variations: {unknown[0]} is not a variation of the data")
    if start is not None:
        picks, places = command_vocabulary(frames)
        unknown = sorted(picks - set(model_cfg.picks) | places - set(model_cfg.places))
        if unknown:
            raise UsageError(f"--init-from {args.init_from}: its command heads do not know {unknown[0]!r}")
    print(f"{len(frames)} agent frames of {len(set(frames.episode))} episodes, {len(frames.demos)} demonstrations, "
          f"{len(set(frames.variation))} variations")
    cfg = CODTrainConfig(epochs=args.epochs, lr=args.lr, holdout_variations=holdout, seed=args.seed,
                         command_epochs=args.command_epochs)
    metadata = training_metadata(args.env, args.data, args.agent_frames, frames, __version__, args.init_from)
    if args.reinit_video:
        metadata["reinit_video"] = True
    summary = train(frames, model_cfg, cfg, args.out, metadata, resume=not args.no_resume, start=start)
    if summary["command_losses"]:
        print(f"command passes: loss {summary['command_losses'][0]:.3f} -> {summary['command_losses'][-1]:.3f} "
              f"({summary['command_seconds'] / 60:.1f} min)")
    print(f"{epoch_summary(summary, bool(holdout))} ({summary['train_seconds'] / 60:.1f} min training); "
          f"model in {args.out}")
    return SUCCESS
