"""`tamp train-policy`: behaviour-clone a MOSAIC / OCCP policy from episode datasets."""
from __future__ import annotations

import argparse
from pathlib import Path

from tamp.arguments import (UsageError, add_subcommand, add_verbose, apply_verbose, epoch_summary,
                            holdout_variations, non_negative, output_folder, positive)
from tamp.exitcodes import SUCCESS


def add_parser(sub) -> None:
    from skills.policy.occp.config import (EMBEDDING_NORMS, PLACE_BOX_RULES, STRIDE, VARIANTS, PolicyConfig,
                                           PolicyTrainConfig)
    from skills.sim import ENVS

    d, t = PolicyConfig(), PolicyTrainConfig()
    p = add_subcommand(sub, "train-policy", "behaviour-clone a pick-and-place policy",
                       "Pair agent (UR5e) and demonstrator (Panda) episodes by command variation, render the frames "
                       "at the policy's rate from the stored states (cached in --cache), add the boxes the variant "
                       "sees (the --cod detector's, cached in --cache too, or the ground truth for -gt-bb), train "
                       "with the mixture's negative log-likelihood, and write OUT/config.json + "
                       "OUT/model.safetensors (best validation loss). Resumes a run in OUT.")
    p.add_argument("--variant", choices=list(VARIANTS), default="mosaic-cod", help="the policy (see skills.policy.occp)")
    p.add_argument("--env", choices=list(ENVS), required=True, help="the task the datasets hold")
    p.add_argument("--data", type=Path, nargs="+", required=True, metavar="DATASET",
                   help="agent and demonstrator datasets (tamp collect, --no-render is enough)")
    p.add_argument("--cod", type=Path, default=None, metavar="DIR",
                   help="the detector whose boxes the policy is fed (required unless -gt-bb or mosaic)")
    p.add_argument("--place-box", choices=PLACE_BOX_RULES, default=None,
                   help="the detector's place box the policy is fed, in training and then at test: that of each "
                        "frame, or the most confident one before the grasp, held from the grasp on (default: the "
                        "--init-from policy's rule, else each-step)")
    p.add_argument("--only-boxed-places", action="store_true",
                   help="leave out the placing samples whose detector place box is not on the place the expert "
                        "took (IoU <= 0.5 with its ground truth; on a free slot the expert's is one at random)")
    p.add_argument("--out", type=output_folder, required=True, help="checkpoint folder")
    p.add_argument("--action-repeat", type=positive(int), default=d.action_repeat,
                   help="control steps per policy step (20 Hz control / repeat = the policy's rate)")
    p.add_argument("--demo-in-control", action="store_true",
                   help="also feed the control modules the demonstration's own embedding (its last frame read "
                        "out after the attention layers; MOSAIC's concat_demo_act, set in the thesis author's run "
                        "scripts), not only what the attention carries into the agent's (a new network: not with "
                        "an --init-from or --backbone-from policy without it)")
    p.add_argument("--demo-size", type=stride_multiple, default=None, metavar="PIXELS",
                   help=f"side of the square demonstration frames, a multiple of {STRIDE}, for a new network "
                        f"(default: {d.demo_size}, the detectors'; a variant fed the detector's boxes must take its "
                        "detector's size; MOSAIC encodes its demonstration frames at the agent frames' size)")
    p.add_argument("--embedding-norm", choices=EMBEDDING_NORMS,
                   help="normalise the control embedding per sample (layer) or per feature over the batch "
                        "(batch; running statistics at test) (default: batch for mosaic, whose embedding is its "
                        "control module's only input and collapsed to one vector with a LayerNorm, else layer; "
                        "with --init-from or --backbone-from, that policy's)")
    p.add_argument("--epochs", type=positive(int), default=10, help="passes over the training samples")
    p.add_argument("--lr", type=positive(float), default=t.lr, help="AdamW peak learning rate")
    p.add_argument("--batch-demos", type=positive(int), default=t.demos_per_batch,
                   help=f"demonstrations per batch, {t.steps_per_demo} samples each")
    p.add_argument("--holdout-variations", default="", metavar="SPEC",
                   help="variations validated on and never trained on: comma-separated keys or 1-based indices "
                        "(pick-place: the thesis' 1-16; the thesis' generalisation test holds out 1,6,11,16) "
                        "(default: none)")
    p.add_argument("--seed", type=int, default=0, help="seed of the split, initialisation and batches")
    p.add_argument("--cache", type=Path, default=Path("runs/policy-frames"),
                   help="rendered frames, per dataset, and detector boxes, per detector and samples")
    p.add_argument("--render-workers", type=positive(int), default=1, metavar="N",
                   help="render the datasets not in --cache yet in N processes (one dataset each)")
    p.add_argument("--init-from", type=Path, default=None, metavar="DIR",
                   help="start from this policy's weights (same --variant and --action-repeat; trained on "
                        "either env), with a new schedule: to train on for more epochs, on more data, or "
                        "from the other env's policy")
    p.add_argument("--backbone-from", type=Path, default=None, metavar="DIR",
                   help="start the backbone (frame encoder, attention layers, read-out) from this policy of "
                        "any variant, with its architecture; the control modules start fresh and the whole "
                        "network trains, or with --modules only those modules on the frozen backbone: a "
                        "baseline from the same visual features (not with --init-from)")
    p.add_argument("--modules", default="", metavar="NAMES",
                   help="train only these control modules of the --init-from policy, or fresh ones on the "
                        "--backbone-from policy's backbone (comma-separated: reach, place for mosaic-cod, "
                        "control for the others), the backbone and other modules frozen: their control "
                        "embeddings are computed once, so an epoch takes seconds (default: the whole network)")
    p.add_argument("--inverse-weight", type=non_negative(float), default=t.inverse_weight, metavar="W",
                   help="weight of MOSAIC's inverse-dynamics loss (the action from the embeddings of two "
                        "consecutive steps; MOSAIC: 1); with either auxiliary weight, training batches are "
                        "windows of consecutive steps (default: 0, off)")
    p.add_argument("--contrastive-weight", type=non_negative(float), default=t.contrastive_weight, metavar="W",
                   help="weight of MOSAIC's temporal contrastive (InfoNCE) loss against a momentum backbone "
                        "(MOSAIC: 1; default: 0, off)")
    p.add_argument("--no-resume", action="store_true", help="start afresh even if OUT holds a training state")
    add_verbose(p)
    p.set_defaults(run=run)


def stride_multiple(text: str) -> int:
    """An argparse type: a positive multiple of the frame encoder's stride."""
    from skills.policy.occp.config import STRIDE

    value = positive(int)(text)
    if value % STRIDE:
        raise argparse.ArgumentTypeError(f"{value} is not a multiple of {STRIDE}")
    return value


def run(args) -> int:
    import numpy as np
    from tqdm import tqdm

    from perception.cod.data import check_datasets
    from skills.policy.occp import data
    from skills.policy.occp.checkpoint import load_policy
    from skills.policy.occp.config import PolicyConfig, PolicyTrainConfig
    from skills.policy.occp.train import train
    from tamp import __version__

    model_cfg = PolicyConfig(variant=args.variant, action_repeat=args.action_repeat,
                             demo_in_control=args.demo_in_control,
                             embedding_norm=args.embedding_norm, demo_size=args.demo_size or PolicyConfig.demo_size)
    holdout = holdout_variations(args.env, args.holdout_variations)
    if args.modules and (args.inverse_weight or args.contrastive_weight):
        raise UsageError("--inverse-weight / --contrastive-weight train the backbone: not with --modules")
    start = backbone = None
    if args.backbone_from is not None:  # checked before any rendering
        from dataclasses import replace

        if args.init_from is not None:
            raise UsageError("--backbone-from starts fresh control modules: not with --init-from")
        backbone, backbone_config = load_policy(args.backbone_from)
        model_cfg = replace(backbone.config, variant=args.variant, action_repeat=args.action_repeat)
    if args.init_from is not None:  # checked before any rendering
        from skills.policy.occp.checkpoint import boxes_differ_only, fed_other_boxes
        start, start_config = load_policy(args.init_from)
        theirs = (start.config.variant, start.config.action_repeat)
        if args.modules and boxes_differ_only(start.config, model_cfg):
            start = fed_other_boxes(start, model_cfg.variant)
        elif theirs != (model_cfg.variant, model_cfg.action_repeat):
            raise UsageError(f"--init-from {args.init_from}: variant and action repeat {theirs}, not "
                             f"{(model_cfg.variant, model_cfg.action_repeat)} (with --modules, a variant "
                             "fed the other boxes, -gt-bb or the detector's, is a start too)")
        model_cfg = start.config
    source = args.init_from if start is not None else args.backbone_from  # the network model_cfg came from
    if args.demo_in_control and not model_cfg.demo_in_control:
        raise UsageError(f"--demo-in-control: {source} is a network without the demonstration's embedding")
    if args.embedding_norm not in (None, model_cfg.embedding_norm):
        raise UsageError(f"--embedding-norm {args.embedding_norm}: {source} has a {model_cfg.embedding_norm} norm")
    if args.demo_size not in (None, model_cfg.demo_size):
        raise UsageError(f"--demo-size {args.demo_size}: {source} takes demonstration frames of {model_cfg.demo_size}")
    modules = list(dict.fromkeys(m for m in args.modules.split(",") if m))
    if modules and start is None and backbone is None:
        raise UsageError("--modules trains some modules on a trained backbone: give --init-from or --backbone-from DIR")
    if set(modules) - set(model_cfg.modules):
        raise UsageError(f"--modules: {sorted(set(modules) - set(model_cfg.modules))[0]} is not a control module "
                         f"of {model_cfg.variant} ({', '.join(model_cfg.modules)})")
    if modules and backbone is not None and set(modules) != set(model_cfg.modules):
        raise UsageError(f"--modules with --backbone-from: the control modules start fresh, so train all of "
                         f"{model_cfg.variant}'s ({','.join(model_cfg.modules)})")
    needs_detector = model_cfg.detector_fed
    if needs_detector and args.cod is None:
        raise UsageError(f"--variant {args.variant} is fed the detector's boxes: give --cod DIR")
    if not needs_detector and args.cod is not None:
        raise UsageError(f"--variant {args.variant} sees no detector boxes: --cod is for the others")
    if not needs_detector and (args.place_box or args.only_boxed_places):
        option = "--place-box" if args.place_box else "--only-boxed-places"
        raise UsageError(f"--variant {args.variant} sees no detector boxes: {option} is for the others")
    place_box = args.place_box or (start_config.get("place_box") if start is not None else None) or "each-step"
    detector = None
    if needs_detector:  # checked before any rendering
        from perception.cod.checkpoint import load_detector
        detector, _ = load_detector(args.cod, args.env)
        theirs = (detector.config.image_size, detector.config.demo_frames, detector.config.demo_size)
        ours = (model_cfg.image_size, model_cfg.demo_frames, model_cfg.demo_size)
        if args.demo_size not in (None, detector.config.demo_size):
            raise UsageError(f"--demo-size {args.demo_size}: the detector {args.cod} takes demonstration frames of "
                             f"{detector.config.demo_size}, and a variant fed its boxes takes its sizes")
        if theirs != ours:
            raise UsageError(f"--cod {args.cod}: image size, demonstration frames and size {theirs}, "
                             f"the policy's {ours}")
    if not args.no_resume:
        check_same_network(args.out, model_cfg)
    apply_verbose(args)
    episodes = check_datasets(args.data, args.env)
    with tqdm(total=episodes, desc="frames (rendered or cached)", unit="episode") as bar:
        steps = data.load(args.data, args.env, args.cache, model_cfg.image_size, model_cfg.action_repeat,
                          model_cfg.demo_frames, model_cfg.demo_size, progress=bar.update, workers=args.render_workers)
    unknown = sorted(set(holdout) - set(steps.variation))
    if unknown:
        raise UsageError(f"--holdout-variations: {unknown[0]} is not a variation of the data")
    boxes = steps.boxes
    if detector is not None:
        with tqdm(total=len(steps), desc="detector boxes", unit="frame") as bar:
            from skills.policy.occp.boxes import detector_boxes
            boxes = detector_boxes(steps, detector, progress=bar.update, place_box=place_box, cache=args.cache)
    rendered = len(steps)
    if model_cfg.base == "mosaic-cod":
        steps, boxes = data.grasp_for_both_modules(steps, boxes)
    grasp_copies, dropped = len(steps) - rendered, 0
    if args.only_boxed_places:
        from skills.policy.occp.boxes import off_place
        keep = np.flatnonzero(~off_place(steps, boxes))
        dropped = len(steps) - len(keep)
        steps, boxes = steps.take(keep, steps.placing[keep]), boxes[keep]
        print(f"{dropped} placing samples left out: their place box is not on the expert's place")
    print(f"{rendered} samples of {len(set(steps.episode))} episodes ({grasp_copies} grasp-phase samples "
          f"also for the reaching module), {len(steps.demos)} demonstrations, {len(set(steps.variation))} variations")
    cfg = PolicyTrainConfig(epochs=args.epochs, lr=args.lr, demos_per_batch=args.batch_demos,
                            holdout_variations=holdout, seed=args.seed, modules=modules,
                            inverse_weight=args.inverse_weight, contrastive_weight=args.contrastive_weight)
    metadata = {"env": args.env, "code_version": __version__, "cod": str(args.cod) if detector is not None else None,
                **({"place_box": place_box} if detector is not None else {}),
                "data": {"datasets": [str(p) for p in args.data], "samples": rendered,
                         **({"placing_samples_off_place_left_out": dropped} if args.only_boxed_places else {}),
                         "grasp_samples_for_both_modules": grasp_copies,
                         "agent_episodes": int(len(set(steps.episode))), "demonstrations": int(len(steps.demos)),
                         "variations": int(len(set(steps.variation)))},
                **({"init_from": str(args.init_from), "init_from_env": start_config.get("env")}
                   if start is not None else {}),
                **({"backbone_from": str(args.backbone_from), "backbone_from_env": backbone_config.get("env"),
                    "backbone_from_variant": backbone.config.variant} if backbone is not None else {})}
    summary = train(steps, boxes, model_cfg, cfg, args.out, metadata, resume=not args.no_resume, start=start,
                    backbone=backbone)
    print(f"{epoch_summary(summary, bool(holdout))} ({summary['train_seconds'] / 60:.1f} min training); "
          f"model in {args.out}")
    return SUCCESS


def check_same_network(out: Path, model_cfg) -> None:
    """UsageError where OUT already holds a policy of another network than `model_cfg` (its
    training state would not fit, or fit the wrong network): checked before any rendering. An
    unreadable OUT/config.json is left to the training state's own checks."""
    import json

    from skills.policy.occp.config import saved_model_config

    try:
        theirs = saved_model_config(json.loads((out / "config.json").read_text())["model"])
    except (OSError, ValueError, KeyError, TypeError):
        return
    for key, ours in model_cfg.to_dict().items():
        if theirs.get(key) != ours:
            raise UsageError(f"--out {out}: holds a network with {key} {theirs.get(key)!r}, not {ours!r}: the same "
                             "options resume it, --no-resume starts afresh")
