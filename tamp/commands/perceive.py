"""`tamp perceive`: a blocks scene's BlocksWorld facts from its camera image, and a PDDL problem
for a goal given as text or read off a goal image by the same perception."""
from __future__ import annotations

import random
import sys
from pathlib import Path

from tamp.arguments import (UsageError, add_plugin_arguments, add_subcommand, add_verbose, apply_verbose, plugin_context,
                            positive)
from tamp.exitcodes import SUCCESS


def add_parser(sub) -> None:
    p = add_subcommand(sub, "perceive", "a scene's facts from its camera image",
                       "Render a blocks scene (random from --seed, or a dataset episode's step), perceive its "
                       "BlocksWorld facts and print them; with a goal (--goal text, or a goal image: --goal-step, "
                       "--goal-seed) print the PDDL problem too; --image draws the boxes.")
    p.add_argument("--env", choices=["blocks"], default="blocks", help="the task (facts exist for blocks)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random scene and its cubes")
    p.add_argument("--cubes", default=None, help="comma-separated 3-6 colours (default: random from --seed)")
    p.add_argument("--dataset", type=Path, default=None, help="take the scene from this dataset instead")
    p.add_argument("--episode", type=int, default=0, help="(--dataset) episode index")
    p.add_argument("--step", type=int, default=0, help="(--dataset) recorded step of the episode (negative: from "
                                                       "its end)")
    add_plugin_arguments(p)
    goal = p.add_mutually_exclusive_group()
    goal.add_argument("--goal", default=None, help="e.g. 'red on green, green on table': print the PDDL problem")
    goal.add_argument("--goal-step", type=int, default=None, metavar="STEP",
                      help="(--dataset) read the goal off the episode's image at this recorded step (-1: its last, "
                           "the expert's last action before the cube settles) with the same perception")
    goal.add_argument("--goal-seed", type=int, default=None, metavar="SEED",
                      help="read the goal off the image of a random arrangement of the same cubes from this seed, "
                           "with the same perception")
    p.add_argument("--image", type=Path, default=None, help="write the image with the boxes drawn (.png)")
    p.add_argument("--camera-size", type=positive(int), default=128, metavar="PX", help="square image size")
    add_verbose(p)
    p.set_defaults(run=run)


def run(args) -> int:
    from domains.blocksworld.state import parse_goal, problem_pddl
    from perception import make_perception
    from planner.errors import PlanningInputError

    if args.goal_step is not None and args.dataset is None:
        raise UsageError("--goal-step: needs --dataset (a step of its episode)")
    apply_verbose(args)
    env, states = _scene(args)
    try:
        perception = make_perception(args.perception, plugin_context(args, args.perception_model))
        facts = perception(env)
        print("\n".join(sorted(facts)))
        if args.image:
            _draw(env, perception, args.image)
        if args.goal is None and args.goal_step is None and args.goal_seed is None:
            return SUCCESS
        towers = _towers(facts, "--step" if args.dataset else "--seed", env.cubes)
        if args.goal is not None:
            try:
                goal = parse_goal(args.goal, env.cubes)  # _towers: the start places every one
            except ValueError as e:
                raise PlanningInputError(str(e), "--goal")
        else:
            goal = _goal_off_image(args, env, states, perception, towers)
        print(problem_pddl("perceived", towers, goal))
    finally:
        env.close()
    return SUCCESS


def _towers(facts, where: str, cubes):
    """The towers of perceived `facts`; PlanningInputError naming `where` unless they are a
    hand-empty state of every one of `cubes`."""
    from domains.blocksworld.state import towers_from_facts
    from planner.errors import PlanningInputError

    try:
        towers = towers_from_facts(facts)
    except ValueError as e:
        raise PlanningInputError(f"the perceived scene: {e}", where)
    missing = set(cubes) - {b for t in towers for b in t}
    if missing:
        raise PlanningInputError(f"the perceived scene places no {', '.join(sorted(missing))}", where)
    return towers


def _goal_off_image(args, env, states, perception, towers) -> list[str]:
    """The `on` / `on-table` facts `perception` reads off the goal image: `env` restored to the
    episode's state at --goal-step, or a random scene of its cubes (default robot) from --goal-seed."""
    from domains.blocksworld.state import position_facts

    if args.goal_step is not None:
        env.restore_state(states[args.goal_step])  # in range: _scene checked it
        goal_towers = _towers(perception(env), f"--goal-step {args.goal_step}", env.cubes)
    else:
        goal_env = _random_scene(list(env.cubes), args.goal_seed, args.camera_size)
        try:
            goal_towers = _towers(perception(goal_env), f"--goal-seed {args.goal_seed}", env.cubes)
        finally:
            goal_env.close()
    goal = position_facts(goal_towers)
    print(f"goal read off the goal image: {', '.join(goal)}")
    return goal


def _at(states, step: int, option: str):
    if not -len(states) <= step < len(states):
        raise UsageError(f"{option} {step}: the episode has {len(states)} recorded steps")
    return states[step]


def _scene(args):
    """(env, the episode's states) for a dataset episode restored to --step, or (env, None) for
    a random scene."""
    from domains.blocksworld.tabletop import COLOURS, MAX_CUBES, MIN_CUBES, check_cubes

    if args.dataset is not None:
        from skills import dataset
        from skills.collect import make_env_from_args
        episode = dataset.read_episode(args.dataset, args.episode)
        if episode["env_args"]["env"] != "blocks":
            from skills.errors import DatasetError
            raise DatasetError(f"{args.dataset}: a {episode['env_args']['env']} dataset, not blocks")
        states = episode["states"]
        state = _at(states, args.step, "--step")
        if args.goal_step is not None:  # refused before any rendering
            _at(states, args.goal_step, "--goal-step")
        env = make_env_from_args(dict(episode["env_args"], camera_size=args.camera_size))
        try:
            env.reset()
            env.restore_state(state)
        except BaseException:
            env.close()
            raise
        return env, states
    rng = random.Random(args.seed)
    cubes = (args.cubes.split(",") if args.cubes else rng.sample(list(COLOURS), rng.randint(MIN_CUBES, MAX_CUBES)))
    try:
        check_cubes(cubes)
    except ValueError as e:
        raise UsageError(f"--cubes: {e}")
    return _random_scene(cubes, args.seed, args.camera_size), None


def _random_scene(cubes: list[str], seed: int, camera_size: int):
    """A blocks scene of `cubes` arranged at random from `seed`, settled (redrawn where the
    simulator aborts, with a note on stderr)."""
    from skills.sim import make_env

    env = make_env("blocks", cubes=cubes, seed=seed, camera_size=camera_size)
    try:
        aborts = env.reset_settled()
    except BaseException:
        env.close()
        raise
    if aborts:
        print(f"note: seed {seed}: MuJoCo aborted settling {aborts} arrangement(s) (box-box contact overflow); "
              "the next one the seed draws is used", file=sys.stderr)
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
