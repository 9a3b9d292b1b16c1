"""The scripted expert's success under DART action noise (`tamp collect --action-noise`), to choose
the noise level of a collection: the largest sigma the expert still carries out reliably.

    python benchmarks/skills/noise_probe.py --env pick-place --sigmas 0 0.2 0.35 --episodes 16
"""
from __future__ import annotations

import argparse
import time

import numpy as np


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", choices=["pick-place", "blocks"], default="pick-place")
    parser.add_argument("--sigmas", type=float, nargs="+", default=[0.0, 0.2, 0.35])
    parser.add_argument("--episodes", type=int, default=16, help="per sigma, spread over the variations")
    parser.add_argument("--seed", type=int, default=5000, help="episode i runs with seed SEED + i")
    args = parser.parse_args()

    from skills.commands import variations
    from skills.episodes import run_episode_retrying
    from skills.sim import make_env

    env = make_env(args.env, robot="ur5e", camera_size=128)
    keys = variations(args.env)
    print("| sigma | expert success | mean control steps | seconds |\n|---|---|---|---|")
    for sigma in args.sigmas:
        start, successes, lengths = time.time(), 0, []
        for i in range(args.episodes):
            episode, _, _ = run_episode_retrying(env, keys[i % len(keys)], args.seed + i, render=False,
                                                 action_noise=sigma)
            successes += bool(episode.outcome.success)
            lengths.append(len(episode.steps["actions"]))
        print(f"| {sigma:g} | {successes} / {args.episodes} | {np.mean(lengths):.0f} | {time.time() - start:.0f} |",
              flush=True)
    env.close()


if __name__ == "__main__":
    main()
