"""`tamp eval-skill`: single-step skill evaluation with the thesis' metrics."""
from __future__ import annotations

import json
from pathlib import Path

from tamp.arguments import (UsageError, add_arm_action, add_subcommand, add_verbose, apply_verbose, output_folder,
                            plugin_context, positive, refuse_arm_action, variations_and_cubes)
from tamp.exitcodes import SUCCESS


def add_parser(sub) -> None:
    from skills.sim import ENVS

    p = add_subcommand(sub, "eval-skill", "evaluate a pick-and-place policy, one skill at a time",
                       "Roll the policy out on fresh scenes (seeds unseen in training) of each variation, each "
                       "rollout conditioned on a fresh Panda demonstration of its command, and report the thesis' "
                       "metrics (Reaching, Picking, Success, Reaching / Picking Wrong, Success with Wrong Object, "
                       "Place Wrong with Correct Object) as mean ± std over the repeats.")
    p.add_argument("--policy", required=True, metavar="DIR|scripted",
                   help="a policy checkpoint folder (tamp train-policy), or 'scripted' for the expert's upper bound")
    p.add_argument("--env", choices=list(ENVS), required=True, help="the task")
    p.add_argument("--variations", default="all", help="'all' or comma-separated 1-based indices or keys")
    p.add_argument("--cubes", default="red,green,blue,yellow", help="(blocks) 3-6 cube colours")
    p.add_argument("--episodes", type=positive(int), default=10, help="rollouts per variation and repeat")
    p.add_argument("--repeats", type=positive(int), default=3, help="repeats (the std is over these)")
    p.add_argument("--seed", type=int, default=0, help="seed of scenes and demonstrations")
    p.add_argument("--video", type=output_folder, default=None, metavar="DIR",
                   help="(learned policies) one .mp4 per rollout in DIR: the frames the policy saw, with the boxes it "
                        "was fed and the active module drawn")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_arm_action(p)
    add_verbose(p)
    p.set_defaults(run=run)


def run(args) -> int:
    from tqdm import tqdm

    from skills.policy import make_policy
    from skills.sim import make_env
    from skills.skill_eval import evaluate_skill, markdown

    variations, cubes = variations_and_cubes(args.env, args.variations, args.cubes)
    if args.policy == "scripted":
        if args.video:
            raise UsageError("--video: the scripted policy renders no frames; give a learned --policy")
        refuse_arm_action("scripted", args)
        policy = make_policy("scripted")
    else:  # a missing checkpoint or one of the other env fails here, before any simulation
        policy = make_policy("occp", plugin_context(args, Path(args.policy)))
    apply_verbose(args)
    extra = {"cubes": cubes} if args.env == "blocks" else {}
    env = make_env(args.env, robot="ur5e", **extra)
    try:
        total = len(variations) * args.episodes * args.repeats
        with tqdm(total=total, desc="eval-skill", unit="episode", disable=args.json) as bar:
            result = evaluate_skill(policy, env, variations, args.episodes, args.repeats, args.seed, bar.update,
                                    _video_writer(policy, args.video) if args.video else None)
    finally:
        env.close()
    if args.json:
        print(json.dumps(result))
        return SUCCESS
    print("\n".join(markdown(result, args.policy)))
    ms = result["ms_per_step"]
    print(f"{result['episodes']} episodes of {len(variations)} variation(s)"
          + (f"; {ms:.1f} ms per policy step (detector + policy)" if ms is not None else ""))
    return SUCCESS


def _video_writer(policy, folder: Path):
    """An `after_episode` hook writing FOLDER/ENV-PICK-PLACE-rR-eEE-OUTCOME.mp4 (the variation's key)
    from the policy's frames (one per policy step, played at the policy's rate; the policy empties
    them at each skill's start)."""
    from skills.replay import write_video

    fps = max(1, 20 // policy.c.action_repeat)  # the controller's 20 Hz over the action repeat
    policy.frames = []

    def after_episode(variation, repeat, episode, outcome):
        name = f"{variation.replace('/', '-')}-r{repeat}-e{episode:02d}-{'success' if outcome.success else 'fail'}.mp4"
        if policy.frames:
            write_video(policy.frames, folder / name, fps)

    return after_episode
