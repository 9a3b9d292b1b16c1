"""`tamp collect`: scripted-expert episodes into an HDF5 dataset, in parallel, resumable.

Episode i runs variation `variations[i % len(variations)]` (so N episodes
spread evenly) with seed `seed * 1_000_003 + i`: the same episode whatever
the number of workers or restarts.
"""
from __future__ import annotations

import multiprocessing as mp
from pathlib import Path

from tqdm import tqdm

from skills import dataset

_WORKER = {}


def episode_seed(seed: int, index: int) -> int:
    return seed * 1_000_003 + index


def env_args(env: str, robot: str, camera_size: int, depth: bool, eye_in_hand: bool, cubes, render: bool,
             action_noise: float = 0.0) -> dict:
    args = {"env": env, "robot": robot, "camera_size": camera_size, "depth": depth,
            "eye_in_hand": eye_in_hand, "render": render, "control_freq": 20}
    if action_noise:
        args["action_noise"] = float(action_noise)  # see skills.action_noise; absent when 0
    if env == "blocks":
        args["cubes"] = list(cubes)
    return args


def make_env_from_args(args: dict):
    from skills.sim import make_env

    extra = {"cubes": args["cubes"]} if args["env"] == "blocks" else {}
    return make_env(args["env"], robot=args["robot"], camera_size=args["camera_size"],
                    eye_in_hand=args["eye_in_hand"], **extra)


def _init_worker(args: dict) -> None:
    _WORKER["env"] = make_env_from_args(args)
    _WORKER["args"] = args


def _collect_one(job: tuple) -> tuple[int, bool, int]:
    from skills.episodes import run_episode_retrying

    out, index, variation, seed = job
    args = _WORKER["args"]
    episode, used, sim_errors = run_episode_retrying(_WORKER["env"], variation, seed,
                                                     render=args["render"], depth=args["depth"],
                                                     action_noise=args.get("action_noise", 0.0))
    dataset.write_part(Path(out), index, episode, used, sim_errors)
    return index, bool(episode.outcome.success), len(episode.steps["actions"])


def collect(out: Path, args: dict, variations: list[str], episodes: int, workers: int, seed: int,
            progress: bool = True) -> dict:
    """Collect the missing episodes of `out` and assemble it; returns counts for the caller to print."""
    settings = {"env_args": args, "variations": variations, "episodes": episodes, "seed": seed}
    if out.exists():
        dataset.check_finished(out, settings)
        return {"written": 0, "skipped": episodes, "path": str(out), "already": True}
    dataset.claim_parts(out, settings)
    done = dataset.finished_parts(out)
    jobs = [(str(out), i, variations[i % len(variations)], episode_seed(seed, i))
            for i in range(episodes) if i not in done]
    successes = 0
    bar = tqdm(total=episodes, initial=episodes - len(jobs), unit="episode", desc="collect", disable=not progress)
    if workers == 1:
        _init_worker(args)
        results = map(_collect_one, jobs)
    else:
        pool = mp.get_context("spawn").Pool(workers, initializer=_init_worker, initargs=(args,))
        results = pool.imap_unordered(_collect_one, jobs)
    try:
        for _, success, _ in results:
            successes += success
            bar.update(1)
    finally:
        bar.close()
        if workers > 1:
            pool.terminate()
    dataset.assemble(out, episodes, args, settings)
    return {"written": len(jobs), "skipped": len(done), "successes": successes, "path": str(out)}
