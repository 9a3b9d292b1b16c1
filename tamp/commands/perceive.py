"""`tamp perceive`: a blocks scene's BlocksWorld facts (and a PDDL problem for a goal) from one image."""
from __future__ import annotations

import random
from pathlib import Path

from tamp.arguments import (UsageError, add_plugin_arguments, add_subcommand, add_verbose, apply_verbose, plugin_context,
                            positive)
from tamp.exitcodes import SUCCESS


def add_parser(sub) -> None:
    p = add_subcommand(sub, "perceive", "a scene's facts from its camera image",
                       "Render a blocks scene (random from --seed, or a dataset episode's step), perceive its "
                       "BlocksWorld facts, print them and, with --goal, the PDDL problem; --image draws the boxes.")
    p.add_argument("--env", choices=["blocks"], default="blocks", help="the task (facts exist for blocks)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random scene and its cubes")
    p.add_argument("--cubes", default=None, help="comma-separated 3-6 colours (default: random from --seed)")
    p.add_argument("--dataset", type=Path, default=None, help="take the scene from this dataset instead")
    p.add_argument("--episode", type=int, default=0, help="(--dataset) episode index")
    p.add_argument("--step", type=int, default=0, help="(--dataset) step of the episode")
    add_plugin_arguments(p)
    p.add_argument("--goal", default=None, help="e.g. 'red on green, green on table': print the PDDL problem")
    p.add_argument("--image", type=Path, default=None, help="write the image with the boxes drawn (.png)")
    p.add_argument("--camera-size", type=positive(int), default=128, metavar="PX", help="square image size")
    add_verbose(p)
    p.set_defaults(run=run)


def run(args) -> int:
    from domains.blocksworld.state import parse_goal, problem_pddl, towers_from_facts
    from perception import make_perception
    from planner.errors import PlanningInputError

    apply_verbose(args)
    env = _scene(args)
    try:
        perception = make_perception(args.perception, plugin_context(args, args.perception_model))
        facts = perception(env)
        print("\n".join(sorted(facts)))
        if args.image:
            _draw(env, perception, args.image)
        if args.goal:
            try:
                goal = parse_goal(args.goal, env.cubes)
                towers = towers_from_facts(facts)
            except ValueError as e:
                raise PlanningInputError(str(e), "--goal")
            print(problem_pddl("perceived", towers, goal))
    finally:
        env.close()
    return SUCCESS


def _scene(args):
    from domains.blocksworld.tabletop import COLOURS, MAX_CUBES, MIN_CUBES, check_cubes
    from skills.sim import make_env

    if args.dataset is not None:
        from skills import dataset
        from skills.collect import make_env_from_args
        episode = dataset.read_episode(args.dataset, args.episode)
        if episode["env_args"]["env"] != "blocks":
            from skills.errors import DatasetError
            raise DatasetError(f"{args.dataset}: a {episode['env_args']['env']} dataset, not blocks")
        env = make_env_from_args(dict(episode["env_args"], camera_size=args.camera_size))
        env.reset()
        env.restore_state(episode["states"][min(args.step, len(episode["states"]) - 1)])
        return env
    rng = random.Random(args.seed)
    cubes = (args.cubes.split(",") if args.cubes else rng.sample(list(COLOURS), rng.randint(MIN_CUBES, MAX_CUBES)))
    try:
        check_cubes(cubes)
    except ValueError as e:
        raise UsageError(f"--cubes: {e}")
    env = make_env("blocks", cubes=cubes, seed=args.seed, camera_size=args.camera_size)
    env.reset()
    hold = [0.0] * 6 + [-1.0]
    for _ in range(15):  # let the cubes settle
        env.step(hold)
    return env


def _draw(env, perception, out: Path) -> None:
    import imageio.v2 as imageio

    from skills.replay import draw_boxes, resize

    image = env.camera_image("front", depth=False)["rgb"]
    if hasattr(perception, "last_boxes"):
        boxes, labels = perception.last_boxes, perception.last_classes
    else:
        boxes = env.ground_truth_boxes("front")[:len(env.cubes)]
        labels = ["no-target"] * len(env.cubes)
    scale = max(1, 384 // image.shape[0])
    big = resize(image, image.shape[0] * scale)
    out.parent.mkdir(parents=True, exist_ok=True)
    imageio.imwrite(out, draw_boxes(big, [[v * scale for v in b] for b in boxes], labels))
    print(f"wrote {out}")
