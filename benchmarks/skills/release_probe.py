"""Where a trained pick-place policy releases: per rollout (one per variation and episode, the
eval-skill scenes of `--seed`), the outcome, the policy steps, the placing module's mixture mass
on "closed" (the smallest before the release, and at the policy step whose draw released), the
largest error of the detector's place box it was fed (a coordinate, as a fraction of the image;
NaN where a step had none), and the end effector at the release (or at the last step, without
one) relative to the commanded bin's centre, with the bin it was over and the policy's y action
there.

    python benchmarks/skills/release_probe.py --policy checkpoints/occp-pick-place --episodes 1
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--policy", type=Path, default=Path("checkpoints/occp-pick-place"))
    parser.add_argument("--variations", default="all", help="'all' or comma-separated 1-based indices or keys")
    parser.add_argument("--episodes", type=int, default=1, help="per variation")
    parser.add_argument("--seed", type=int, default=0, help="as eval-skill's --seed")
    args = parser.parse_args()

    from skills.episodes import run_episode_retrying
    from skills.policy import make_policy
    from skills.policy.occp.checkpoint import load_policy
    from skills.sim import make_env
    from skills.sim.pick_place import BIN_NAMES, BIN_Y
    from skills.skill_eval import episode_seed
    from tamp.arguments import plugin_context, variations_and_cubes

    load_policy(args.policy, "pick-place")  # a policy of the other env fails here
    policy = make_policy("occp", plugin_context(args, args.policy))
    masses, box_errors, closes, reset = [], [], policy._closes, policy.reset

    def resetting(env, command) -> None:  # also when a simulator abort reruns the rollout
        masses.clear()
        box_errors.clear()
        reset(env, command)

    def recording(mass_above: float) -> bool:
        if policy.enable.placing and not policy.released:
            masses.append(mass_above)
            truth = env.ground_truth_boxes("front")[env.object_names().index(policy.command.place)]
            box_errors.append(float(np.abs(policy.last_boxes[1] - truth / env.camera_size).max()))
        return closes(mass_above)

    policy._closes, policy.reset = recording, resetting
    env = make_env("pick-place", robot="ur5e")
    print("| variation | episode | outcome | policy steps | placing mass on closed: smallest before the release, "
          "at it | largest place box error | release - bin centre x, y (m) | over | y action there |")
    print("|---|---|---|---|---|---|---|---|---|")
    for variation in variations_and_cubes("pick-place", args.variations, "")[0]:
        for e in range(args.episodes):
            episode, _, _ = run_episode_retrying(env, variation, episode_seed(args.seed, 0, variation, e),
                                                 render=False, policy=policy)
            eef, grip = np.asarray(episode.steps["obs/robot0_eef_pos"]), np.asarray(episode.steps["actions"])[:, -1]
            placing = np.asarray(episode.steps["phases"]) > 0
            opened = np.flatnonzero(placing & (grip < 0))
            last = opened[0] if len(opened) else -1
            at = eef[last]
            centre = np.asarray(env.fixed_places[episode.command.place].center)
            over = BIN_NAMES[int(np.argmin(np.abs(np.asarray(BIN_Y) - at[1])))]
            o = episode.outcome
            outcome = ("success" if o.success else "place wrong" if o.place_wrong else "picked" if o.picked
                       else "reached" if o.reached else "-")
            before, at_release = (masses[:-1], masses[-1]) if policy.released else (masses, float("nan"))
            print(f"| {variation} | {e} | {outcome} | {-(-policy.steps // policy.c.action_repeat)} | "
                  f"{min(before, default=float('nan')):.2f}, {at_release:.2f} | "
                  f"{np.nanmax(box_errors) if np.isfinite(box_errors).any() else float('nan'):.3f} | "
                  f"{at[0] - centre[0]:+.3f}, {at[1] - centre[1]:+.3f} | {over} | "
                  f"{np.asarray(episode.steps['actions'])[last, 1]:+.2f} |", flush=True)
    env.close()


if __name__ == "__main__":
    main()
