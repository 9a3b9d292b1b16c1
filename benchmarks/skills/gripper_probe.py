"""Where a trained OCCP policy grasps and releases: per rollout (one per variation and episode,
the eval-skill scenes of `--seed`), the outcome; the policy steps; the reaching module's mass on
"closed" at the step whose draw closed, and the end effector there relative to the object; the
placing module's mass on "closed" (the smallest before the release, and at the step whose draw
released); the largest error of the detector's place box it was fed (a coordinate, as a fraction
of the image; NaN where a step had none); the end effector at the release relative to the place
(a bin's or slot's centre, or the cube's), with the fixed place it was nearest and the policy's y
action there. A dash where the event did not happen.

    python benchmarks/skills/gripper_probe.py --policy checkpoints/occp-pick-place --env pick-place
    python benchmarks/skills/gripper_probe.py --policy checkpoints/occp-blocks --env blocks --variations 1,2,3,4,5,6,7,8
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
    parser.add_argument("--episodes", type=int, default=1, help="per variation")
    parser.add_argument("--seed", type=int, default=0, help="as eval-skill's --seed")
    args = parser.parse_args()

    from skills.episodes import run_episode_retrying
    from skills.policy import make_policy
    from skills.sim import make_env
    from skills.skill_eval import episode_seed
    from tamp.arguments import plugin_context, variations_and_cubes

    variations, cubes = variations_and_cubes(args.env, args.variations, args.cubes)
    policy = make_policy("occp", plugin_context(args, args.policy))  # a policy of the other env fails here
    env = make_env(args.env, robot="ur5e", **({"cubes": cubes} if args.env == "blocks" else {}))
    log = Events(env, policy)
    print("| variation | episode | outcome | policy steps | close: mass, eef - object x, y, z (m) | placing mass on "
          "closed: smallest before the release, at it | largest place box error | release - place x, y, z (m) | "
          "nearest place | y action there |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for variation in variations:
        for e in range(args.episodes):
            episode, _, _ = run_episode_retrying(env, variation, episode_seed(args.seed, 0, variation, e),
                                                 render=False, policy=policy)
            print(f"| {variation} | {e} | {outcome(episode.outcome)} | {-(-policy.steps // policy.c.action_repeat)} | "
                  + " | ".join(log.cells(episode.steps["actions"])) + " |", flush=True)
    env.close()


class Events:
    """Wraps the policy's gripper decision (`_closes`) and `reset` to record the grasp and the
    release of each rollout (a rollout rerun after a simulator abort starts afresh)."""

    def __init__(self, env, policy):
        self.env, self.policy = env, policy
        closes, reset = policy._closes, policy.reset

        def resetting(env, command) -> None:
            self.close, self.release, self.masses, self.box_errors = None, None, [], []
            reset(env, command)

        def recording(mass_above: float) -> bool:
            placing, released = policy.enable.placing, policy.released
            decision = closes(mass_above)
            eef = env.proprioception()["robot0_eef_pos"]
            if not placing and decision:
                self.close = (mass_above, eef - env.object_pose(policy.command.pick)[0])
            if placing and not released:
                self.masses.append(mass_above)
                place = policy.command.place
                truth = policy._true_boxes(env.camera_size)[1]
                self.box_errors.append(float(np.abs(policy.last_boxes[1] - truth).max()))
                if not decision:
                    centre = (env.fixed_places[place].center if place in env.fixed_places
                              else env.object_pose(place)[0])
                    self.release = (mass_above, eef - np.asarray(centre), eef, policy.steps)  # its control step
            return decision

        policy._closes, policy.reset = recording, resetting

    def cells(self, actions) -> list[str]:
        """The table's cells of the rollout whose recorded actions are `actions`."""
        xyz = lambda v: ", ".join(f"{x:+.3f}" for x in v)
        close = "-" if self.close is None else f"{self.close[0]:.2f}; {xyz(self.close[1])}"
        before = self.masses[:-1] if self.release else self.masses
        masses = f"{min(before):.2f}" if before else "-"
        masses += f", {self.release[0]:.2f}" if self.release else ", -"
        errors = [x for x in self.box_errors if np.isfinite(x)]
        if self.release is None:
            return [close, masses, f"{max(errors):.3f}" if errors else "-", "-", "-", "-"]
        eef = self.release[2]
        places = self.env.fixed_places
        nearest = min(places, key=lambda n: np.linalg.norm(np.asarray(places[n].center[:2]) - eef[:2]))
        y_action = actions[self.release[3]][1]
        return [close, masses, f"{max(errors):.3f}" if errors else "-", xyz(self.release[1]), nearest, f"{y_action:+.2f}"]


def outcome(o) -> str:
    return ("success" if o.success else "place wrong" if o.place_wrong else "picked wrong" if o.picked_wrong
            else "picked" if o.picked else "reached wrong" if o.reached_wrong else "reached" if o.reached else "-")


if __name__ == "__main__":
    main()
