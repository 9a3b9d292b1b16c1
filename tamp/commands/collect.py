"""`tamp collect`: scripted-expert episodes into an HDF5 dataset; `collect info` and `collect replay`."""
from __future__ import annotations

import json
from pathlib import Path

from tamp.arguments import (UsageError, add_subcommand, add_verbose, apply_verbose, non_negative, positive,
                            variations_and_cubes)
from tamp.exitcodes import SUCCESS


def add_parser(sub) -> None:
    from skills.sim import ENVS, ROBOTS

    p = add_subcommand(sub, "collect", "scripted-expert episodes into an HDF5 dataset; 'collect info|replay'",
                       "Run the scripted expert for --episodes episodes spread evenly over the chosen variations "
                       "and write them to OUT (robomimic layout). A killed run keeps its finished episodes in "
                       "OUT.parts/ and the same command resumes it. 'tamp collect info DATASET' summarises a "
                       "dataset; 'tamp collect replay DATASET --episode I --video V.mp4' re-renders an episode "
                       "with its ground-truth boxes.")
    p.add_argument("--env", choices=list(ENVS), default="blocks", help="the task")
    p.add_argument("--robot", choices=list(ROBOTS), default="ur5e",
                   help="ur5e (the agent, Robotiq 2F-85) or panda (the demonstrator)")
    p.add_argument("--variations", default="all", help="'all' or comma-separated 1-based indices or keys")
    p.add_argument("--cubes", default="red,green,blue,yellow", help="(blocks) 3-6 cube colours")
    p.add_argument("--episodes", type=positive(int), default=16, help="episodes in the dataset")
    p.add_argument("--workers", type=positive(int), default=1, help="simulation processes")
    p.add_argument("--seed", type=int, default=0, help="episode i runs with seed SEED * 1000003 + i")
    p.add_argument("--camera-size", type=positive(int), default=128, metavar="PX", help="square image size")
    p.add_argument("--no-depth", action="store_true", help="store RGB only")
    p.add_argument("--eye-in-hand", action="store_true", help="also render the wrist camera")
    p.add_argument("--no-render", action="store_true", help="no images (states, actions and labels only)")
    p.add_argument("--action-noise", type=non_negative(float), default=0.0, metavar="SIGMA",
                   help="perturb the executed arm actions by Gaussian noise of this standard deviation, "
                        "held 4 steps, while the labels stay the expert's (DART); 0: none")
    p.add_argument("--out", type=Path, help="the dataset file to write (required)")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    add_verbose(p)
    p.set_defaults(run=run)
    nested = p.add_subparsers(dest="action", metavar="{info,replay}")
    i = add_subcommand(nested, "info", "summarise a dataset")
    i.add_argument("dataset", type=Path, help="the dataset file")
    i.add_argument("--json", action="store_true", help="print one JSON object")
    i.set_defaults(run=run_info)
    r = add_subcommand(nested, "replay", "re-render an episode from its states, ground-truth boxes drawn")
    r.add_argument("dataset", type=Path, help="the dataset file")
    r.add_argument("--episode", type=int, default=0, help="episode index")
    r.add_argument("--video", type=Path, required=True, help="output .mp4 or .gif")
    r.add_argument("--camera-size", dest="replay_size", type=positive(int), default=None, metavar="PX",
                   help="square image size (default: the dataset's)")
    r.add_argument("--stride", type=positive(int), default=1, help="keep every STRIDE-th frame")
    add_verbose(r)
    r.set_defaults(run=run_replay)


def run(args) -> int:
    from skills.collect import collect, env_args

    if args.out is None:
        raise UsageError("collect needs --out DATASET.hdf5")
    variations, cubes = variations_and_cubes(args.env, args.variations, args.cubes)
    apply_verbose(args)
    setup = env_args(args.env, args.robot, args.camera_size, not args.no_depth, args.eye_in_hand, cubes,
                     not args.no_render, args.action_noise)
    result = collect(args.out, setup, variations, args.episodes, args.workers, args.seed)
    if args.json:
        print(json.dumps(result))
    elif result.get("already"):
        print(f"{args.out} already complete; nothing to do")
    else:
        print(f"wrote {args.out}: {result['written']} episodes collected now ({result['successes']} successful), "
              f"{result['skipped']} kept from an earlier run")
    return SUCCESS


def run_info(args) -> int:
    from skills import dataset

    info = dataset.summary(args.dataset)
    print(json.dumps(info, indent=1) if args.json else "\n".join(f"{k}: {v}" for k, v in info.items()))
    return SUCCESS


def run_replay(args) -> int:
    if args.video.suffix.lower() not in (".mp4", ".gif"):
        raise UsageError(f"--video {args.video}: must end in .mp4 or .gif")
    apply_verbose(args)
    from skills.replay import replay_frames, write_video

    frames = replay_frames(args.dataset, args.episode, size=args.replay_size, stride=args.stride)
    fps = max(1, round(20 / args.stride))
    print(f"wrote {write_video(frames, args.video, fps)} ({len(frames)} frames)")
    return SUCCESS
