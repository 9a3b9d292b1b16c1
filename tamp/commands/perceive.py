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
    goal = p.add_mutually_exclusive_group()
    goal.add_argument("--goal", default=None, help="e.g. 'red on green, green on table': print the PDDL problem")
    goal.add_argument("--goal-step", type=int, default=None, metavar="STEP",
                      help="(--dataset) read the goal off the episode's image at this step (-1: its last) "
                           "with the same perception, and print the PDDL problem")
    goal.add_argument("--goal-seed", type=int, default=None, metavar="SEED",
                      help="read the goal off the image of a random arrangement of the same cubes from this "
                           "seed, and print the PDDL problem")
    p.add_argument("--image", type=Path, default=None, help="write the image with the boxes drawn (.png)")
    p.add_argument("--camera-size", type=positive(int), default=128, metavar="PX", help="square image size")
    add_verbose(p)
    p.set_defaults(run=run)


def run(args) -> int:
    from domains.blocksworld.state import parse_goal, problem_pddl, towers_from_facts
    from perception import make_perception
    from planner.errors import PlanningInputError

    if args.goal_step is not None and args.dataset is None:
        raise UsageError("--goal-step: needs --dataset (a step of its episode)")
    apply_verbose(args)
    env = _scene(args, args.step)
    try:
        perception = make_perception(args.perception, plugin_context(args, args.perception_model))
        facts = perception(env)
        print("\n".join(sorted(facts)))
        if args.image:
            _draw(env, perception, args.image)
        if args.goal or args.goal_step is not None or args.goal_seed is not None:
            where = "--goal" if args.goal else "the goal image"
            try:
                goal = parse_goal(args.goal, env.cubes) if args.goal else _goal_off_image(args, env, perception)
                towers = towers_from_facts(facts)
            except ValueError as e:
                raise PlanningInputError(str(e), where)
            print(problem_pddl("perceived", towers, goal))
    finally:
        env.close()
    return SUCCESS


def _goal_off_image(args, env, perception) -> list[str]:
    """The `on` / `on-table` facts `perception` reads off the goal image: the dataset episode's
    image at --goal-step, or a random scene of `env`'s cubes from --goal-seed. ValueError where the
    perceived goal scene is no hand-empty tower state."""
    from domains.blocksworld.state import position_facts, towers_from_facts

    if args.goal_step is not None:
        goal_env = _scene(args, args.goal_step)
    else:
        goal_env = _random_scene(list(env.cubes), args.goal_seed, args.camera_size)
    try:
        goal = position_facts(towers_from_facts(perception(goal_env)))
    finally:
        goal_env.close()
    print(f"goal read off the goal image: {', '.join(goal)}")
    return goal


def _scene(args, step: int):
    """The scene to perceive: the dataset episode's state at `step`, or a random scene."""
    from domains.blocksworld.tabletop import COLOURS, MAX_CUBES, MIN_CUBES, check_cubes

    if args.dataset is not None:
        from skills import dataset
        from skills.collect import make_env_from_args
        episode = dataset.read_episode(args.dataset, args.episode)
        if episode["env_args"]["env"] != "blocks":
            from skills.errors import DatasetError
            raise DatasetError(f"{args.dataset}: a {episode['env_args']['env']} dataset, not blocks")
        env = make_env_from_args(dict(episode["env_args"], camera_size=args.camera_size))
        env.reset()
        states = episode["states"]
        env.restore_state(states[max(-len(states), min(step, len(states) - 1))])
        return env
    rng = random.Random(args.seed)
    cubes = (args.cubes.split(",") if args.cubes else rng.sample(list(COLOURS), rng.randint(MIN_CUBES, MAX_CUBES)))
    try:
        check_cubes(cubes)
    except ValueError as e:
        raise UsageError(f"--cubes: {e}")
    return _random_scene(cubes, args.seed, args.camera_size)


def _random_scene(cubes: list[str], seed: int, camera_size: int):
    """A blocks scene of `cubes` arranged at random from `seed`, settled."""
    from skills.sim import make_env

    env = make_env("blocks", cubes=cubes, seed=seed, camera_size=camera_size)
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
