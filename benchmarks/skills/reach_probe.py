"""Where a trained OCCP policy reaches, and whether its detector pointed there: per rollout (the
eval-skill scenes of `--seed`, repeat 0), whether the target box fed on the first frame (the arm
at home, before it can give the object away) is on the commanded object (IoU >= 0.5 with the
simulator's box), the outcome, and at the last reaching step the object the end effector is
nearest to in x, y and its height above that object's centre. With --first-frame only the first
column (no rollout: about 4 s a scene, for the demonstration).

    python benchmarks/skills/reach_probe.py --policy runs/pp-unseen-occp-recipe --variations 1,6,11,16 --episodes 4
    python benchmarks/skills/reach_probe.py --policy checkpoints/occp-pick-place --first-frame --episodes 4
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--policy", type=Path, default=Path("checkpoints/occp-pick-place"))
    parser.add_argument("--env", choices=["pick-place", "blocks"], default="pick-place")
    parser.add_argument("--variations", default="all", help="'all' or comma-separated 1-based indices or keys")
    parser.add_argument("--cubes", default="red,green,blue,yellow", help="(blocks) the scene's cubes")
    parser.add_argument("--episodes", type=int, default=2, help="per variation")
    parser.add_argument("--seed", type=int, default=0, help="as eval-skill's --seed")
    parser.add_argument("--first-frame", action="store_true", help="only the first frame's target box, no rollout")
    args = parser.parse_args()

    from gripper_probe import outcome  # this script's folder is on sys.path
    from skills.episodes import execute_command, observe, start_episode
    from skills.policy import make_policy
    from skills.sim import make_env
    from skills.sim.camera import box_iou
    from skills.skill_eval import episode_seed
    from tamp.arguments import plugin_context, variations_and_cubes

    variations, cubes = variations_and_cubes(args.env, args.variations, args.cubes)
    policy = make_policy("occp", plugin_context(args, args.policy))  # a policy of the other env fails here
    env = make_env(args.env, robot="ur5e", **({"cubes": cubes} if args.env == "blocks" else {}))
    print("| variation | episode | first frame's target box on the object | outcome | nearest object at the "
          "last reaching step, x-y distance (m) | end effector above it (m) |")
    print("|---|---|---|---|---|---|")
    hits, last = [], LastReach(env, policy)
    for variation in variations:
        for e in range(args.episodes):
            command = start_episode(env, variation, episode_seed(args.seed, 0, variation, e))
            cells = ["-", "-", "-"]
            if args.first_frame:
                policy.reset(env, command)
                policy._new_action(observe(env, policy.cameras))
            else:  # eval-skill's rollout; `last` keeps its first frame's boxes
                last.first_boxes, last.near = None, None
                cells = [outcome(execute_command(env, command, policy)), *last.cells()]
            fed = policy.last_boxes if args.first_frame else last.first_boxes
            hits.append(box_iou(fed[0], policy._true_boxes(env.camera_size)[0]) >= 0.5)
            print(f"| {variation} | {e} | {'yes' if hits[-1] else 'no'} | " + " | ".join(cells) + " |", flush=True)
    print(f"\nfirst frame's target box on the object: {sum(hits)} of {len(hits)}")
    env.close()


class LastReach:
    """Wraps the policy's `act` to keep the boxes fed at its first step and the end effector's nearest
    object while the reaching module acts."""

    def __init__(self, env, policy):
        self.env, self.near, self.first_boxes = env, None, None
        act = policy.act

        def recording(observation):
            if not policy.enable.placing:
                eef = env.eef_pos()
                poses = {n: env.object_pose(n)[0] for n in env.movable if n != policy.command.place}
                name = min(poses, key=lambda n: np.linalg.norm(eef[:2] - poses[n][:2]))
                self.near = (name, float(np.linalg.norm(eef[:2] - poses[name][:2])), float(eef[2] - poses[name][2]))
            out = act(observation)
            if self.first_boxes is None:
                self.first_boxes = policy.last_boxes.copy()
            return out

        policy.act = recording

    def cells(self) -> list[str]:
        if self.near is None:
            return ["-", "-"]
        name, distance, height = self.near
        return [f"{name}, {distance:.3f}", f"{height:+.3f}"]


if __name__ == "__main__":
    main()
