"""Which object a trained OCCP policy's detector names at the start of a skill, and where the
policy reaches: per rollout (eval-skill's scenes and demonstrations of `--seed`, repeat 0), the
object the target box fed at the first policy step (the arm at home, before it can give the
object away) lies on (the largest IoU with the simulator's boxes, at least 0.5; "none" below, or
for no box), whether that is the commanded one, the outcome, and at the last reaching step the
object the end effector is nearest to in x, y and its height above that object's centre. With
--first-frame only the first policy step, no rollout (about 4 s a scene, for the demonstration);
with --cod DIR another detector than the policy's (one trained for its image and demonstration
sizes), to score a detector on these frames before training a policy on it; with --arm-action
mean the policy's arm action is its mixture's mean (eval-skill's option).

    python benchmarks/skills/reach_probe.py --policy runs/pp-unseen-occp-recipe --variations 1,6,11,16 --episodes 4
    python benchmarks/skills/reach_probe.py --policy checkpoints/occp-pick-place --first-frame --episodes 4
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from tamp.arguments import add_arm_action


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--policy", type=Path, default=Path("checkpoints/occp-pick-place"))
    parser.add_argument("--cod", type=Path, help="the detector to feed (default: the one the policy names)")
    parser.add_argument("--env", choices=["pick-place", "blocks"], default="pick-place")
    parser.add_argument("--variations", default="all", help="'all' or comma-separated 1-based indices or keys")
    parser.add_argument("--cubes", default="red,green,blue,yellow", help="(blocks) the scene's cubes")
    parser.add_argument("--episodes", type=int, default=2, help="per variation")
    parser.add_argument("--seed", type=int, default=0, help="as eval-skill's --seed")
    parser.add_argument("--first-frame", action="store_true", help="only the first policy step's box, no rollout")
    add_arm_action(parser)
    args = parser.parse_args()

    from gripper_probe import outcome  # the sibling probe's outcome names (this folder is on sys.path)
    from skills.episodes import observe, run_episode_retrying, start_episode
    from skills.policy.learned import LearnedPolicy
    from skills.sim import make_env
    from skills.skill_eval import episode_seed
    from tamp.arguments import plugin_context, variations_and_cubes

    variations, cubes = variations_and_cubes(args.env, args.variations, args.cubes)
    policy = LearnedPolicy(args.policy, plugin_context(args, args.policy)["demonstration"], detector=args.cod,
                           env=args.env, arm_action=args.arm_action)  # a policy of the other env fails here
    env = make_env(args.env, robot="ur5e", **({"cubes": cubes} if args.env == "blocks" else {}))
    probe = Probe(env, policy)
    print("| variation | episode | the first step's target box is on | outcome | nearest object at the last "
          "reaching step, x-y distance (m) | end effector above it (m) |")
    print("|---|---|---|---|---|---|")
    hits = 0
    for variation in variations:
        for e in range(args.episodes):
            seed = episode_seed(args.seed, 0, variation, e)
            if args.first_frame:  # the policy's first step, as a rollout's (the k-th demonstration of the variation)
                policy.reset(env, start_episode(env, variation, seed))
                policy.act(observe(env, policy.cameras))
                cells = ["-", "-", "-"]
            else:
                episode, _, _ = run_episode_retrying(env, variation, seed, render=False, policy=policy)
                cells = [outcome(episode.outcome), *probe.reach_cells()]
            hits += probe.named == policy.command.pick
            print(f"| {variation} | {e} | {probe.named} | " + " | ".join(cells) + " |", flush=True)
    print(f"\nthe first step's target box on the commanded object: {hits} of {len(variations) * args.episodes}")
    env.close()


class Probe:
    """Wraps the policy's `reset` and `act`: `named`, the object the target box fed at the first
    policy step lies on (read before that step's action moves anything), and `near`, the end
    effector's nearest object while the reaching module acts. A rollout rerun after a simulator
    abort starts afresh."""

    def __init__(self, env, policy):
        self.named, self.near = None, None
        reset, act = policy.reset, policy.act

        def resetting(env_, command) -> None:
            self.named, self.near = None, None
            reset(env_, command)

        def recording(observation):
            out = act(observation)
            if self.named is None:
                self.named = named_object(env, policy.last_boxes[0])
            if not policy.enable.placing:
                eef = env.eef_pos()
                poses = {n: env.object_pose(n)[0] for n in env.movable if n != policy.command.place}
                name = min(poses, key=lambda n: np.linalg.norm(eef[:2] - poses[n][:2]))
                self.near = (name, float(np.linalg.norm(eef[:2] - poses[name][:2])), float(eef[2] - poses[name][2]))
            return out

        policy.reset, policy.act = resetting, recording

    def reach_cells(self) -> list[str]:
        if self.near is None:
            return ["-", "-"]
        name, distance, height = self.near
        return [f"{name}, {distance:.3f}", f"{height:+.3f}"]


def named_object(env, box: np.ndarray, min_iou: float = 0.5) -> str:
    """The movable object whose simulator box (normalised, front camera) overlaps `box` most, if by
    at least `min_iou`; "none" otherwise or for a missing box (NaN)."""
    from skills.sim.camera import box_iou

    if np.isnan(box).any():
        return "none"
    truths = env.ground_truth_boxes("front") / env.camera_size  # the movable objects' rows first
    iou, name = max((box_iou(box, t) if not np.isnan(t).any() else 0.0, n) for n, t in zip(env.movable, truths))
    return name if iou >= min_iou else "none"


if __name__ == "__main__":
    main()
