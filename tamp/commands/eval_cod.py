"""`tamp eval-cod`: the detector's Precision@0.5, Recall@0.5 and IoU on fresh rollouts."""
from __future__ import annotations

import json
from pathlib import Path

from tamp.arguments import UsageError, add_subcommand, add_verbose, apply_verbose, chosen_variations, positive
from tamp.exitcodes import SUCCESS


def add_parser(sub) -> None:
    from skills.sim import ENVS

    p = add_subcommand(sub, "eval-cod", "evaluate a conditioned object detector",
                       "Run fresh scripted-expert episodes (seeds unseen in training), condition the detector on a "
                       "fresh demonstration of each command, and score the top-scoring box per class against the "
                       "ground truth (the thesis' Precision@0.5, Recall@0.5, IoU avg; false positives by phase).")
    p.add_argument("--model", type=Path, required=True, help="COD checkpoint folder")
    p.add_argument("--env", choices=list(ENVS), required=True, help="the task")
    p.add_argument("--episodes", type=positive(int), default=20, help="rollouts")
    p.add_argument("--seed", type=int, default=1, help="seed of scenes, commands and demonstrations")
    p.add_argument("--variations", default="all", metavar="SPEC",
                   help="(pick-place) the commands drawn: 'all' or comma-separated 1-based indices or keys, "
                        "e.g. the ones a --holdout-variations detector never saw")
    p.add_argument("--frames", type=positive(int), default=8, help="frames scored per episode")
    p.add_argument("--image", type=Path, default=None, metavar="OUT.png",
                   help="draw the first episode: its demonstration, then its frames with the top boxes")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_verbose(p)
    p.set_defaults(run=run)


def run(args) -> int:
    from tqdm import tqdm

    from perception.cod.checkpoint import load_detector
    from perception.cod.evaluate import evaluate

    if args.image is not None and args.image.suffix.lower() != ".png":
        raise UsageError(f"--image {args.image}: must end in .png")
    variations = chosen_variations(args.env, args.variations)
    model, _ = load_detector(args.model, args.env)
    apply_verbose(args)
    samples = [] if args.image else None
    with tqdm(total=args.episodes, desc="eval-cod", unit="episode", disable=args.json) as bar:
        result = evaluate(model, args.env, args.episodes, args.seed, args.frames, progress=bar.update, samples=samples,
                          variations=variations)
    if args.image:
        import imageio.v2 as imageio

        from perception.cod.evaluate import sample_sheet
        args.image.parent.mkdir(parents=True, exist_ok=True)
        imageio.imwrite(args.image, sample_sheet(samples[0]))
        if not args.json:
            print(f"wrote {args.image} ({samples[0]['variation']})")
    if args.json:
        print(json.dumps(result))
        return SUCCESS
    print(f"{result['episodes']} episodes, {result['frames']} frames; {result['ms_per_frame']:.1f} ms per frame, "
          f"{result['ms_per_demo_embedding']:.1f} ms per demonstration")
    print("| class | Precision@0.5 | Recall@0.5 | IoU avg | FP reaching | FP placing |")
    print("|---|---|---|---|---|---|")
    rows = [(name, result[name]) for name in ("target", "target-place") if name in result]
    rows += [(f"{name}, first frame (arm at home)", r) for name, r in result["first_frame"].items()]
    for name, r in rows:
        print(f"| {name} | {r['precision@0.5']:.3f} | {r['recall@0.5']:.3f} | {r['iou_avg']:.3f} | "
              f"{r['false_positives_reaching']} | {r['false_positives_placing']} |")
    if "command_read_right" in result:
        read = result["command_read_right"]
        print(f"command heads: pick read right in {read['pick']}, place in {read['place']} of {result['episodes']} "
              "demonstrations")
    return SUCCESS
