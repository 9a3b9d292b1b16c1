"""`tamp plan-and-execute`: a BlocksWorld problem as a simulated scene; perceive, plan, act, check, re-plan."""
from __future__ import annotations

from pathlib import Path

from tamp.arguments import (UsageError, add_arm_action, add_heuristic_arguments, add_plugin_arguments,
                            add_search_arguments, add_subcommand, add_verbose, apply_verbose, heuristic_options,
                            plugin_context, positive, refuse_arm_action, search_weight)
from tamp.exitcodes import EXECUTION_FAILED, EXIT_OF_STATUS, SUCCESS


def add_parser(sub) -> None:
    from domains import DEFAULT_SCENE_PROBLEM
    from skills.policy import POLICIES
    from skills.sim import ROBOTS

    p = add_subcommand(sub, "plan-and-execute", "perceive, plan, execute skills, check, re-plan",
                       "Build a BlocksWorld problem's initial state as a simulated tabletop scene, then perceive, "
                       "plan, execute each pick-and-place skill, check its effects and re-plan from the "
                       "perceived state until the goal holds.")
    p.add_argument("--problem", type=Path, default=DEFAULT_SCENE_PROBLEM,
                   help="PDDL problem of the scene, cubes named by colour (the bundled default scene)")
    add_search_arguments(p)
    add_heuristic_arguments(p)
    p.add_argument("--time-limit", type=positive(float), default=60.0, metavar="S", help="seconds per plan")
    p.add_argument("--robot", choices=list(ROBOTS), default="ur5e", help="the arm that executes the skills")
    add_plugin_arguments(p)
    p.add_argument("--skills", choices=list(POLICIES), default="scripted", help="the policy that runs each skill")
    p.add_argument("--skills-model", type=Path, default=None, metavar="DIR",
                   help="checkpoint of a learned policy (default: checkpoints/occp-blocks)")
    add_arm_action(p)
    p.add_argument("--seed", type=int, default=0, help="seed of the simulation")
    p.add_argument("--plan-only", action="store_true", help="print the plan and its skills, do not simulate")
    p.set_defaults(env="blocks")  # the env its plug-ins run in (plugin_context)
    p.add_argument("--video", type=Path, default=None,
                   help="write the execution as .mp4 or .gif with ground-truth boxes (renders every step)")
    p.add_argument("--camera-size", type=positive(int), default=128, metavar="PX", help="square image size")
    add_verbose(p)
    p.set_defaults(run=run)


def run(args) -> int:
    from domains import BLOCKSWORLD_DOMAIN
    from planner import load_task
    from tamp.pipeline import describe_plan, scene_from_task

    if args.skills == "scripted":
        refuse_arm_action("scripted", args)
    planner = _planner(args)  # usage errors before any work
    task = load_task(BLOCKSWORLD_DOMAIN, args.problem)
    scene_from_task(task, str(args.problem))  # a problem that is no tabletop scene fails here, before any simulation
    print(f"Scene {task.describe()}")
    if args.plan_only:
        result = planner(task)
        print("\n".join(describe_plan(result)))
        return EXIT_OF_STATUS[result.status]
    return _execute(args, task, planner)


def _planner(args):
    from tamp.pipeline import make_planner

    return make_planner(args.heuristic, args.search, search_weight(args), args.time_limit, **heuristic_options(args))


def _execute(args, task, planner) -> int:
    from perception import make_perception
    from skills.policy import make_policy
    from tamp.pipeline import describe_plan, plan_and_execute

    if args.video and args.video.suffix.lower() not in (".mp4", ".gif"):
        raise UsageError(f"--video {args.video}: must end in .mp4 or .gif")
    apply_verbose(args)
    print(f"Executing in simulation: robot {args.robot}, perception {args.perception}, skills {args.skills}")

    def planner_printing(start):
        result = planner(start)
        print("\n".join(describe_plan(result)))
        return result

    frames = [] if args.video else None
    run = plan_and_execute(task, planner_printing, make_perception(args.perception, plugin_context(args, args.perception_model)),
                           make_policy(args.skills, plugin_context(args, args.skills_model)),
                           robot=args.robot, seed=args.seed, frames=frames, camera_size=args.camera_size)
    if args.video:
        from skills.replay import write_video
        stride = 2 if args.video.suffix.lower() == ".gif" else 1  # GIFs: every other frame at half the rate
        print(f"wrote {write_video(frames[::stride], args.video, 20 // stride)}")
    done = sum(r.as_expected for r in run.skills)
    print(f"Goal reached: {'yes' if run.goal_reached else 'no'} ({len(run.skills)} skill(s) executed, "
          f"{done} as expected, {len(run.plans)} plan(s))" + ("" if run.goal_reached else f": {run.reason}"))
    if not run.goal_reached and run.plans and not run.plans[-1].solved:
        return EXIT_OF_STATUS[run.plans[-1].status]
    return SUCCESS if run.goal_reached else EXECUTION_FAILED

