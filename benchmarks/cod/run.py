"""COD benchmark: the thesis' Tables 2.1 / 2.3 layout for shipped detectors, scene-to-facts accuracy,
and speed on this CPU; writes RESULTS/NAME.md, NAME.json and NAME-detection.json, NAME the model
folder's name (and, with --variations, the variations chosen).

    python benchmarks/cod/run.py --model checkpoints/cod-blocks --env blocks --episodes 60 --scenes 200
    python benchmarks/cod/run.py --model checkpoints/cod-pick-place --env pick-place --scenes 0 --variations 1,6,11,16

Detection metrics come from `tamp eval-cod`'s code on fresh rollouts (seeds unseen in training,
each conditioned on a fresh Panda demonstration). Scene-to-facts: random 3-6-cube scenes of all 6
colours, the facts read off the detector's boxes + depth must equal the simulator's exactly.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import platform
import random
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
THESIS = {  # Tables 2.1 (CTOD) and 2.3 (COD), single-task: precision, recall, IoU target, IoU place
    "blocks": {"name": "Stack-Block", "ctod": (0.995, 1.00, 0.848, None), "cod": (0.979, 1.00, 0.787, 0.827)},
    "pick-place": {"name": "Pick-Place", "ctod": (0.770, 1.00, 0.628, None), "cod": (0.667, 1.00, 0.374, 0.826)},
}


def scene_accuracy(model_dir: Path, scenes: int, seed: int) -> dict:
    """Exact-state rate of the `cod` perception on random settled blocks scenes: a random 3-6 subset
    of the 6 colours each, one env and one demonstration per subset (made once, reused)."""
    import torch

    from domains.blocksworld.tabletop import COLOURS, MAX_CUBES, MIN_CUBES
    from perception import make_perception
    from perception.ground_truth import ground_truth_facts
    from skills.demonstrations import demonstrate
    from skills.sim import make_env

    torch.set_num_threads(1)
    rng = random.Random(seed)
    perception = make_perception("cod", {"model": model_dir, "demonstration": lambda v, c, f, s: demonstrate(
        v, c, seed=seed + len(c), frames=f, size=s)})
    envs: dict[tuple, object] = {}
    exact, seconds, failures, sim_errors = 0, 0.0, [], 0
    for i in range(scenes):
        cubes = tuple(sorted(rng.sample(list(COLOURS), rng.randint(MIN_CUBES, MAX_CUBES))))
        if cubes not in envs:  # one env at a time: each holds a renderer (hundreds of MB)
            for old in envs.values():
                old.close()
            envs.clear()
            envs[cubes] = make_env("blocks", cubes=list(cubes), seed=seed * 7919 + i)
        env = envs[cubes]
        sim_errors += env.reset_settled()
        perception.embedding(cubes)  # the demonstration is made once per cube set, not timed
        start = time.perf_counter()
        facts = perception(env)
        seconds += time.perf_counter() - start
        truth = ground_truth_facts(env)
        exact += facts == truth
        if facts != truth and len(failures) < 5:
            failures.append({"scene": env.scene, "missing": sorted(truth - facts), "extra": sorted(facts - truth)})
    for env in envs.values():
        env.close()
    return {"scenes": scenes, "exact": exact, "rate": exact / scenes, "ms_per_scene": 1000 * seconds / scenes,
            "failures": failures, "sim_errors": sim_errors, "cube_sets": len(perception._embeddings)}


def first_frame_line(detection: dict) -> str:
    """The episodes' first frames (the arm at home, a rollout's first policy step) and the command
    heads' reading of the demonstrations, in one line."""
    parts = [f"{k} P@0.5 {s['precision@0.5']:.3f} (IoU {s['iou_avg']:.3f})"
             for k, s in detection["first_frame"].items()]
    line = f"First frame of each episode (arm at home, {detection['episodes']} frames): " + ", ".join(parts) + "."
    if "command_read_right" in detection:
        read = detection["command_read_right"]
        line += (f" Command heads on the demonstrations: pick read right in {read['pick']}, place in "
                 f"{read['place']} of {detection['episodes']}.")
    return line


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", type=Path, default=REPO / "checkpoints" / "cod-blocks")
    ap.add_argument("--env", default="blocks", choices=list(THESIS))
    ap.add_argument("--episodes", type=int, default=60)
    ap.add_argument("--scenes", type=int, default=200, help="(blocks) scene-to-facts scenes; 0 to skip")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--variations", default="all",
                    help="(pick-place) the commands drawn: 'all' or 1-based indices / keys, e.g. held-out ones")
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = ap.parse_args()
    import torch

    from perception.cod.checkpoint import load_detector
    from perception.cod.evaluate import evaluate
    from skills.commands import variations_tag
    from tamp.arguments import UsageError, chosen_variations

    try:
        variations = chosen_variations(args.env, args.variations)
    except UsageError as e:
        ap.error(str(e))
    model, config = load_detector(args.model, args.env)
    params = sum(p.numel() for p in model.parameters())
    scenes = None
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:  # the other core
        pending = pool.submit(scene_accuracy, args.model, args.scenes, args.seed) \
            if args.env == "blocks" and args.scenes else None
        torch.set_num_threads(1)
        detection = evaluate(model, args.env, args.episodes, args.seed, variations=variations)
        name = "-".join(filter(None, (args.model.name, variations_tag(args.env, variations))))
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / f"{name}-detection.json").write_text(json.dumps(detection, indent=1) + "\n")
        scenes = pending.result() if pending else None
    training = config.get("training", {})
    result = {"model": str(args.model), "env": args.env, "variant": config["model"]["variant"],
              "parameters": params, "detection": detection, "scene_to_facts": scenes, "training": training}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / f"{name}.json").write_text(json.dumps(result, indent=1) + "\n")
    thesis = THESIS[args.env]
    ours = (detection["target"]["precision@0.5"], detection["target"]["recall@0.5"], detection["target"]["iou_avg"],
            detection.get("target-place", {}).get("iou_avg"))
    fmt = lambda v: "-" if v is None else f"{v:.3f}"
    lines = [f"# COD benchmark: {args.model.name} on {args.env}", "",
             f"Command: `python benchmarks/cod/run.py {' '.join(sys.argv[1:])}`  ",
             f"Machine: {platform.machine()}, {os.cpu_count()} cores, torch {torch.__version__} "
             f"({torch.get_num_threads()} threads), CPU only.  ",
             f"Model: `{args.model}`, {config['model']['variant']}, {params / 1e6:.2f}M parameters, "
             f"{config['model']['image_size']} px agent image, {config['model']['demo_frames']} x "
             f"{config['model']['demo_size']} px demonstration frames.  ",
             f"Evaluation: {detection['episodes']} fresh episodes (seed {args.seed}"
             + (f"; variations {args.variations}" if variations else "") + f"), {detection['frames']} frames; "
             "top-scoring box per class counts (thesis protocol)."
             + (f"  \nTrained without the variations {', '.join(training['holdout_variations'])}."
                if training.get("holdout_variations") else ""), "",
             "| | Precision@0.5 | Recall@0.5 | IoU avg (target) | IoU avg (target-place) |",
             "|---|---|---|---|---|",
             f"| this model | {' | '.join(fmt(v) for v in ours)} |",
             f"| thesis, {thesis['name']} ({'Table 2.1' if config['model']['variant'] == 'ctod' else 'Table 2.3'}, "
             "every variation seen in training) | "
             f"{' | '.join(fmt(v) for v in thesis[config['model']['variant']])} |", "",
             "False positives by phase (target / target-place): "
             + ", ".join(f"{k}: reaching {detection[k]['false_positives_reaching']}, placing "
                         f"{detection[k]['false_positives_placing']}" for k in ("target", "target-place") if k in detection),
             "", first_frame_line(detection),
             "", "| speed on this CPU | value |", "|---|---|",
             f"| detector inference, ms per frame | {detection['ms_per_frame']:.1f} |",
             f"| demonstration embedding, ms (once per command) | {detection['ms_per_demo_embedding']:.1f} |"]
    if training:
        lines += [f"| training frames per second | {training.get('frames_per_second', 0):.1f} |",
                  f"| epochs (of the model written) / training frames | {training.get('epochs_trained')} / "
                  f"{training.get('train_frames')} |"]
    if scenes:
        lines += ["", f"Scene to facts (`--perception cod`): exact state on {scenes['exact']} / {scenes['scenes']} "
                  f"random 3-6-cube scenes ({100 * scenes['rate']:.1f}%), {scenes['ms_per_scene']:.0f} ms per scene."]
    (args.out / f"{name}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
