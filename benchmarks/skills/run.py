"""Skills benchmark: single-step skill evaluation of trained policies in the thesis' Tables 3.6 / 3.9
layout, with the thesis' figures beside them; writes a JSON per run into RESULTS (named by
`result_name`: policy, settings, rollouts, env) and rebuilds RESULTS/table.md from every JSON there.

    python benchmarks/skills/run.py --policy checkpoints/occp-pick-place --env pick-place \
        --episodes 10 --repeats 3 --workers 2

The rollouts are `tamp eval-skill`'s (`skills.skill_eval.evaluate_skill`: fresh scenes unseen in
training, each conditioned on a fresh Panda demonstration); the variations are split over
`--workers` processes, which roll out the same scenes and demonstrations as one process would
(their seeds follow the variation's key and the rollout's number within it), and the per-repeat
rates are merged weighted by each part's episodes.
`--table-only` rebuilds the table from the JSONs already there.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import platform
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from skills.policy import ARM_ACTIONS

RESULTS = Path(__file__).parent / "results"
COLUMNS = ("reaching", "picking", "success", "reaching_wrong", "picking_wrong", "success_wrong_object",
           "place_wrong_correct_object")
HEADS = ("Reaching", "Picking", "Success", "Reaching Wrong", "Picking Wrong", "Success Wrong Obj.",
         "Place Wrong Correct Obj.")
THESIS = {  # single-task, Tables 3.6 and 3.9 (percentages; None: not reported there)
    "pick-place": {"MOSAIC": (62.90, 62.08, 58.75, 36.67, 36.67, 37.71, None),
                   "MOSAIC-GT-BB": (100.0, 97.71, 76.46, 0.0, 0.0, 0.0, None),
                   "MOSAIC-CTOD": (98.12, 91.88, 77.11, 1.04, 1.04, 1.04, 11.25),
                   "MOSAIC-COD": (100.0, 93.75, 93.33, None, None, None, 0.0)},
    "blocks": {"MOSAIC": (60.56, 60.56, 53.33, 39.44, 39.44, 36.11, None),
               "MOSAIC-GT-BB": (100.0, 99.44, 90.00, 0.0, 0.0, 0.0, None),
               "MOSAIC-CTOD": (100.0, 100.0, 91.67, 0.0, 0.0, 0.0, None),
               "MOSAIC-COD": (100.0, 100.0, 95.00, None, None, None, None)},
}
THESIS_TASK = {"pick-place": "Pick-Place", "blocks": "Stack-Block"}


def evaluate_part(policy: str, env_name: str, variations: list[str], cubes: list[str], episodes: int,
                  repeats: int, seed: int, release_lift: float | None = None, place_box: str | None = None,
                  arm_action: str | None = None) -> dict:
    """`evaluate_skill` on some of the variations, in this process (one thread)."""
    import torch

    from skills.policy import make_policy
    from skills.sim import make_env
    from skills.skill_eval import evaluate_skill
    from tamp.arguments import plugin_context

    torch.set_num_threads(1)
    context = plugin_context(argparse.Namespace(seed=seed, env=env_name, arm_action=arm_action), Path(policy))
    if release_lift is not None:
        context["release_lift"] = release_lift
    context["place_box"] = place_box
    made = make_policy("scripted") if policy == "scripted" else make_policy("occp", context)
    env = make_env(env_name, robot="ur5e", **({"cubes": cubes} if env_name == "blocks" else {}))
    try:
        return evaluate_skill(made, env, variations, episodes, repeats, seed)
    finally:
        env.close()


def merge(parts: list[dict]) -> dict:
    """One result from runs over disjoint variation sets with the same repeats and episodes each."""
    from skills.skill_eval import summarise

    weights = np.array([p["episodes"] for p in parts], float)
    per_repeat = {k: list(np.average([p["per_repeat"][k] for p in parts], axis=0, weights=weights))
                  for k in COLUMNS}
    steps = sum(p["policy_steps"] or 0 for p in parts)
    result = summarise(per_repeat)
    result.update(episodes=int(weights.sum()), repeats=parts[0]["repeats"],
                  variations=[v for p in parts for v in p["variations"]],
                  sim_errors=sum(p["sim_errors"] for p in parts), seconds=max(p["seconds"] for p in parts),
                  policy_steps=steps or None,
                  ms_per_step=sum((p["ms_per_step"] or 0) * (p["policy_steps"] or 0) for p in parts) / steps
                  if steps else None)
    return result


def run(args) -> Path:
    import torch

    from tamp.arguments import variations_and_cubes

    variations, cubes = variations_and_cubes(args.env, args.variations, args.cubes)
    config = {}
    if args.policy != "scripted":
        from skills.policy.occp.checkpoint import load_policy
        _, config = load_policy(args.policy, args.env)
    if args.place_box and not config.get("cod"):
        raise SystemExit(f"error: --place-box: {args.policy} is fed no detector boxes")
    if args.policy == "scripted":
        from tamp.arguments import refuse_arm_action
        refuse_arm_action("scripted", args)
    chunks = [c for c in np.array_split(np.array(variations, dtype=object), args.workers) if len(c)]
    with ProcessPoolExecutor(len(chunks), mp_context=multiprocessing.get_context("spawn")) as pool:
        parts = list(pool.map(evaluate_part, [args.policy] * len(chunks), [args.env] * len(chunks),
                              [list(c) for c in chunks], [cubes] * len(chunks), [args.episodes] * len(chunks),
                              [args.repeats] * len(chunks), [args.seed] * len(chunks),
                              [args.release_lift] * len(chunks), [args.place_box] * len(chunks),
                              [args.arm_action] * len(chunks)))
    result = merge(parts)
    from skills.commands import variations_tag
    from skills.policy.learned import RELEASE_LIFT
    from skills.policy.occp.config import parse_variant

    variant = config.get("model", {}).get("variant", "scripted expert")
    lift = RELEASE_LIFT if args.release_lift is None else args.release_lift
    release_lift = lift if draws_release(variant) else None
    trained_rule = config.get("place_box", "each-step")
    place_box = args.place_box or trained_rule
    name = result_name(args, variations_tag(args.env, variations, cubes), release_lift, place_box, trained_rule)
    sees_place_box = bool(config.get("cod")) and parse_variant(variant)[0] == "mosaic-cod"  # mosaic-ctod has none
    result.update(release_lift=release_lift, place_box=place_box if sees_place_box else None,
                  arm_action=None if args.policy == "scripted" else args.arm_action)
    from planner.checkpoints import weights_sha256

    if config.get("cod"):  # which detector fed the boxes, so that a later one is seen in the table
        result["detector"] = {"path": config["cod"], "weights_sha256": weights_sha256(Path(config["cod"]))}
    result.update(policy=str(args.policy), variant=variant,
                  weights_sha256=None if args.policy == "scripted" else weights_sha256(Path(args.policy)),
                  env=args.env, cubes=cubes if args.env == "blocks" else None, seed=args.seed,
                  command=f"python benchmarks/skills/run.py {' '.join(sys.argv[1:])}",
                  machine=f"{platform.machine()}, {os.cpu_count()} cores, torch {torch.__version__}, CPU only, "
                          f"{len(chunks)} worker process(es) of 1 thread",
                  training=config.get("training"))
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / f"{name}.json"
    path.write_text(json.dumps(result, indent=1) + "\n")
    return path


def result_name(args, variations_tag: str, release_lift: float | None, place_box: str, trained_rule: str) -> str:
    """The results file's stem: the policy folder's name, then what sets this run apart from
    another of the same policy (the variations unless all, a lift hold other than RELEASE_LIFT
    where the policy draws its release (None where it does not), a place-box rule other than the
    one it was trained with, an arm action other than the mixture's mode, the rollouts as
    EPISODESxREPEATS, a seed other than 0), then the env; so that runs of one policy with other
    settings do not overwrite each other."""
    from skills.policy.learned import RELEASE_LIFT

    parts = ["scripted" if args.policy == "scripted" else Path(args.policy).name, variations_tag]
    if release_lift not in (None, RELEASE_LIFT):
        parts.append(f"lift{release_lift:g}")
    if place_box != trained_rule:
        parts.append(f"{place_box}-place-box")
    if args.arm_action != ARM_ACTIONS[0]:
        parts.append(f"{args.arm_action}-arm")
    parts.append(f"{args.episodes}x{args.repeats}")
    if args.seed:
        parts.append(f"seed{args.seed}")
    return "-".join(filter(None, parts + [args.env]))


def boxes_label(result: dict) -> str:
    """", boxes of PATH @ SHA" where the detector a row was fed has been replaced at its path since:
    written by the run (the `detector` it recorded), or by hand into older rows (`boxes`)."""
    from planner.checkpoints import weights_sha256

    if result.get("boxes"):
        return f", {result['boxes']}"
    detector = result.get("detector")
    if not detector:
        return ""
    now = weights_sha256(Path(detector["path"]))
    if now is None:
        return f", boxes of {detector['path']} (not found now)"
    return "" if now == detector["weights_sha256"] else \
        f", boxes of {Path(detector['path']).name} @ {(detector['weights_sha256'] or '?')[:8]}"


def draws_release(variant: str) -> bool:
    """Whether a policy of `variant` draws its release (every learned variant since commit 80f29c7,
    mosaic-cod alone before): the lift hold applies."""
    from skills.policy.occp.config import parse_variant

    try:
        return bool(parse_variant(variant))
    except ValueError:  # the scripted expert
        return False


def gripper_label(result: dict) -> str:
    """How a row's gripper was decided: the lift hold it ran with; none written (a run before the
    hold existed) is 0 cm for mosaic-cod, a threshold for the other variants, which then closed
    where more than half the mixture's mass was on closing."""
    from skills.policy.occp.config import parse_variant

    if result.get("release_lift") is not None:
        return f", lift {100 * result['release_lift']:g} cm"
    if not draws_release(result["variant"]):
        return ""
    return ", lift 0 cm" if parse_variant(result["variant"])[0] == "mosaic-cod" else ", gripper at mass > 0.5"


def variations_label(result: dict) -> str:
    """", variations 1, 6 (trained without them)" where a row ran on some variations only, the
    part in brackets where the policy was trained without some variations: without all, none or
    some of those the row ran on."""
    from skills.commands import variations

    every = variations(result["env"], result.get("cubes") or ("red", "green", "blue", "yellow"))
    if result["variations"] == every:
        return ""
    label = ", variations " + ", ".join(str(every.index(v) + 1) for v in result["variations"])
    trained_without = set((result.get("training") or {}).get("holdout_variations") or ())
    if not trained_without:
        return label
    held_out = set(result["variations"]) & trained_without
    if held_out == set(result["variations"]):
        return label + " (trained without them)"
    return label + (" (some held out in training)" if held_out else " (seen in training)")


def cell(value, std=None) -> str:
    if value is None:
        return "-"
    return f"{value:.1f}" + ("" if std is None else f" ± {std:.1f}")


def table(results_dir: Path) -> list[str]:
    """The markdown of every result in `results_dir`, per env, the thesis' rows beside."""
    runs = [json.loads(p.read_text()) for p in sorted(results_dir.glob("*.json"))]
    lines = ["# Skills benchmark: single-step skill evaluation", "",
             "Rates in percent, mean ± std over the repeats (the thesis' protocol: 10 episodes x 3 repeats per "
             "variation). Every rollout is a fresh scene (seeds unseen in training) and a fresh Panda "
             "demonstration. Our rows come from `benchmarks/skills/run.py`; each row's command is listed below "
             "its table. \"lift\": how far a policy's end effector rises after the grasp before it may draw the "
             "release (`--release-lift`; 0 cm in the runs made before the hold existed; before commit 80f29c7 "
             "only mosaic-cod drew its gripper events, the other variants closed where more than half the "
             "mixture's mass was on closing: \"gripper at mass > 0.5\"). \"boxes of "
             "...\": the detector a row's policy was fed, where another has replaced it at that path since (the "
             "run records the detector's weights; rows older than that record carry a label written by hand). "
             "\"held place box\": the policy was fed the "
             "detector's most confident place box of the frames before the grasp, kept from the grasp on "
             "(`--place-box`, by default the rule the checkpoint was trained with). \"mean arm action\": the "
             "arm's action was the mixture's mean, not its mode (`--arm-action`).", ""]
    for env in THESIS:
        mine = [r for r in runs if r["env"] == env]
        if not mine:
            continue
        lines += [f"## {THESIS_TASK[env]} ({env})", "",
                  "| policy | variant | variations x episodes x repeats | " + " | ".join(HEADS) + " |",
                  "|---|---|---|" + "---|" * len(HEADS)]
        for r in mine:
            variant = r["variant"] + gripper_label(r) + boxes_label(r) \
                + (f", {r['place_box']} place box" if r.get("place_box") in ("held", "truth") else "") \
                + (f", {r['arm_action']} arm action" if r.get("arm_action") not in (None, ARM_ACTIONS[0]) else "") \
                + variations_label(r)
            shape = f"{len(r['variations'])} x {r['episodes'] // (len(r['variations']) * r['repeats'])} x {r['repeats']}"
            lines.append(f"| `{r['policy']}` | {variant} | {shape} | "
                         + " | ".join(cell(100 * r[k], 100 * r[k + '_std']) for k in COLUMNS) + " |")
        for method, row in THESIS[env].items():
            lines.append(f"| thesis | {method} | all x 10 x 3 | " + " | ".join(cell(v) for v in row) + " |")
        lines += ["", "Commands, speed and machine:", ""]
        for r in mine:
            ms = r.get("ms_per_step")
            lines.append(f"- `{r['command']}`: {r['seconds'] / 60:.1f} min on {r['machine']}"
                         + (f"; detector + policy {ms:.1f} ms per policy step" if ms else "")
                         + (f"; {r['sim_errors']} simulator abort(s) redrawn" if r["sim_errors"] else "")
                         + (f" ({r['note']})" if r.get("note") else ""))
        lines.append("")
    return lines


def main() -> None:
    from skills.policy.occp.config import TEST_PLACE_BOX_RULES
    from tamp.arguments import add_arm_action

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--policy", help="checkpoint folder or 'scripted'")
    ap.add_argument("--env", choices=list(THESIS))
    ap.add_argument("--variations", default="all")
    ap.add_argument("--cubes", default="red,green,blue,yellow")
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=RESULTS)
    ap.add_argument("--table-only", action="store_true")
    ap.add_argument("--release-lift", type=float, default=None,
                    help="metres a learned policy's end effector rises after the grasp before it may release "
                         "(default: skills.policy.learned.RELEASE_LIFT; 0: no hold)")
    ap.add_argument("--place-box", choices=TEST_PLACE_BOX_RULES, default=None,
                    help="which place box a detector-fed policy is fed (skills.policy.occp.boxes; default: the rule "
                         "it was trained with; truth: the simulator's, a diagnosis)")
    add_arm_action(ap)
    args = ap.parse_args()
    if not args.table_only:
        if not (args.policy and args.env):
            ap.error("--policy and --env are needed unless --table-only")
        from tamp.arguments import UsageError

        try:
            print(f"wrote {run(args)}")
        except UsageError as e:
            ap.error(str(e))
    text = "\n".join(table(args.out)) + "\n"
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "table.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
