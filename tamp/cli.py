"""The `tamp` command line: one entry point, a subcommand per job.

Exit codes (mirroring Fast Downward's where it has one):
   0  solved / success
   2  bad command-line usage (argparse)
  11  unsolvable: the search exhausted the reachable state space
  22  memory limit reached
  23  time limit reached
  31  bad input: unreadable or malformed PDDL, inconsistent problem
  34  unsupported PDDL feature (requirement or construct)
  35  missing, corrupt or incompatible model checkpoint
  36  missing, unreadable or foreign episode dataset
  40  plan-and-execute: the goal was not reached in the simulated scene
"""
from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import time
from pathlib import Path

from planner.errors import PlanningInputError, UnsupportedFeatureError
from tamp.exitcodes import BAD_CHECKPOINT, BAD_DATASET, BAD_INPUT, EXIT_OF_STATUS, SUCCESS, UNSUPPORTED

DESCRIPTION = __doc__


def _positive(kind):
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a {kind.__name__}, got '{text}'")
        if value <= 0:
            raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
        return value
    return parse


def _add_plan_parser(sub):
    from planner.heuristics import HEURISTICS
    from planner.search import ALGORITHMS
    p = sub.add_parser("plan", help="solve a PDDL problem", description="Ground DOMAIN/PROBLEM to STRIPS "
                       "and search for a plan. " + DESCRIPTION.split("\n", 1)[1],
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("domain", type=Path)
    p.add_argument("problem", type=Path)
    p.add_argument("--search", choices=ALGORITHMS, default="astar")
    p.add_argument("--weight", type=_positive(float), default=2.0, help="weight of h in wastar (default 2)")
    p.add_argument("--heuristic", choices=sorted(HEURISTICS), default="lmcut")
    p.add_argument("--time-limit", type=_positive(float), default=None, metavar="S",
                   help="seconds for parsing, grounding and search together")
    p.add_argument("--memory-limit", type=_positive(float), default=None, metavar="MB",
                   help="resident memory at which the search stops")
    p.add_argument("--plan-file", type=Path, default=None, metavar="F",
                   help="write the plan here (Fast Downward's format), atomically")
    p.add_argument("--model", type=Path, default=None, metavar="PATH",
                   help="STRIPS-HGN checkpoint folder (for --heuristic hgn)")
    p.add_argument("--hgn-steps", type=int, default=None, metavar="M",
                   help="message-passing steps at inference, 1..trained (default: trained)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    p.set_defaults(run=cmd_plan)


def heuristic_options(args) -> dict:
    if args.heuristic != "hgn":
        if args.model is not None or args.hgn_steps is not None:
            raise PlanningInputError(f"--model and --hgn-steps are for --heuristic hgn, not {args.heuristic}")
        return {}
    return {"model": args.model, "steps": args.hgn_steps}


def cmd_plan(args) -> int:
    from planner import load_task
    from planner.heuristics import make_heuristic
    from planner.search import search
    t0 = time.perf_counter()
    task = load_task(args.domain, args.problem)
    evaluator = make_heuristic(args.heuristic, task, **heuristic_options(args))
    result = search(task, evaluator, args.search, weight=args.weight, time_limit=args.time_limit,
                    memory_limit_mb=args.memory_limit, heuristic_name=args.heuristic, start_time=t0)
    if args.plan_file and result.solved:
        write_plan(args.plan_file, result.plan, result.plan_cost, task.unit_cost)
    if args.json:
        out = result.to_json()
        out["task"] = {"name": task.name, "facts": task.n_facts, "operators": task.n_ops}
        print(json.dumps(out))
    else:
        print(f"Task {task.describe()}")
        if result.initial_h is not None:
            print(f"Initial heuristic value for {args.heuristic}: {_fmt_h(result.initial_h)}")
        print("\n".join(result.plan))
        print("\n".join(result.fd_lines()))
    return EXIT_OF_STATUS[result.status]


def _fmt_h(h: float) -> str:
    return "infinity" if h == float("inf") else (str(int(h)) if h == int(h) else f"{h:.4f}")


def write_plan(path: Path, plan: list[str], cost: int, unit_cost: bool) -> None:
    """Write a plan as Fast Downward does, via a temporary file and rename."""
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        tmp.write_text("".join(a + "\n" for a in plan) + f"; cost = {cost} ({'unit cost' if unit_cost else 'general cost'})\n")
        os.replace(tmp, path)
    except OSError as e:
        raise PlanningInputError(f"cannot write plan file: {e.strerror}", str(path))


def _add_validate_parser(sub):
    p = sub.add_parser("validate", help="check a plan against a PDDL problem")
    p.add_argument("domain", type=Path)
    p.add_argument("problem", type=Path)
    p.add_argument("plan", type=Path)
    p.set_defaults(run=cmd_validate)


def cmd_validate(args) -> int:
    from planner import load_task
    from planner.validate import read_plan, validate
    task = load_task(args.domain, args.problem)
    try:
        plan = read_plan(args.plan)
    except (OSError, UnicodeDecodeError) as e:
        raise PlanningInputError(f"cannot read plan file: {getattr(e, 'strerror', None) or e}", str(args.plan))
    report = validate(task, plan)
    print(report)
    return SUCCESS if report.valid else 1


def _add_plan_and_execute_parser(sub):
    from domains import DEFAULT_SCENE_PROBLEM
    from tamp.pipeline import PERCEPTION, SKILLS
    p = sub.add_parser("plan-and-execute", help="perceive, plan, execute skills, check, re-plan",
                       description="Build a BlocksWorld problem's initial state as a simulated tabletop "
                       "scene, then perceive, plan with A*, execute each pick-and-place skill, check its "
                       "effects and re-plan from the perceived state until the goal holds.")
    p.add_argument("--problem", type=Path, default=DEFAULT_SCENE_PROBLEM,
                   help="PDDL problem of the scene, cubes named by colour (default: the bundled default scene)")
    p.add_argument("--heuristic", choices=["blind", "hmax", "hadd", "hff", "lmcut"], default="lmcut")
    p.add_argument("--time-limit", type=_positive(float), default=60.0, help="per plan, seconds")
    p.add_argument("--robot", choices=["ur5e", "panda"], default="ur5e")
    p.add_argument("--perception", choices=PERCEPTION, default=PERCEPTION[0],
                   help="ground-truth: facts read off the simulator (the COD detector is not built yet)")
    p.add_argument("--skills", choices=SKILLS, default=SKILLS[0],
                   help="scripted: the ground-truth-pose expert (the OCCP policy is not built yet)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--plan-only", action="store_true", help="print the plan and its skills, do not execute")
    p.add_argument("--video", type=Path, default=None,
                   help="write the execution as .mp4 or .gif with ground-truth boxes (renders every step)")
    p.add_argument("--camera-size", type=_positive(int), default=128, metavar="PX")
    p.set_defaults(run=cmd_plan_and_execute)


def cmd_plan_and_execute(args) -> int:
    from domains import BLOCKSWORLD_DOMAIN
    from planner import load_task
    from planner.heuristics import make_heuristic
    from planner.search import search
    from tamp.exitcodes import EXECUTION_FAILED
    from tamp.pipeline import plan_and_execute, scene_from_task, skill_commands
    task = load_task(BLOCKSWORLD_DOMAIN, args.problem)
    scene_from_task(task)  # a problem that is no tabletop scene fails here, before any simulation
    result = search(task, make_heuristic(args.heuristic, task), "astar", time_limit=args.time_limit,
                    heuristic_name=args.heuristic)
    print(f"Scene {task.describe()}")
    print("\n".join(result.plan))
    print("\n".join(result.fd_lines()))
    if not result.solved:
        return EXIT_OF_STATUS[result.status]
    skills = skill_commands(result.plan, lambda: "slot")  # the slot is chosen when the skill runs
    print(f"{len(skills)} pick-and-place skill(s):")
    for i, (command, _) in enumerate(skills, 1):
        print(f"  {i}. {command.text()}")
    if args.plan_only:
        return SUCCESS
    os.environ.setdefault("MUJOCO_GL", "egl")
    print(f"Executing in simulation: robot {args.robot}, perception {args.perception}, skills {args.skills}")
    frames = [] if args.video else None
    run = plan_and_execute(task, lambda t: make_heuristic(args.heuristic, t), args.time_limit,
                           robot=args.robot, seed=args.seed, frames=frames, camera_size=args.camera_size)
    if args.video:
        from skills.replay import write_video
        stride = 2 if args.video.suffix.lower() == ".gif" else 1  # GIFs: every other frame at half the rate
        print(f"wrote {write_video(frames[::stride], args.video, 20 // stride)}")
    done = sum(r.as_expected for r in run.skills)
    print(f"Goal reached: {'yes' if run.goal_reached else 'no'} ({len(run.skills)} skill(s) executed, "
          f"{done} as expected, {len(run.plans)} plan(s))" + ("" if run.goal_reached else f": {run.reason}"))
    return SUCCESS if run.goal_reached else EXECUTION_FAILED


def _size_range(text: str) -> list[int]:
    """'5-10' or '3,4,11' -> sizes."""
    try:
        sizes = []
        for part in text.split(","):
            lo, _, hi = part.partition("-")
            sizes += list(range(int(lo), int(hi or lo) + 1))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected sizes like 5-10 or 3,4,11, got '{text}'")
    if not sizes or min(sizes) < 1:
        raise argparse.ArgumentTypeError(f"sizes must be >= 1, got '{text}'")
    return sizes


def _add_generate_parser(sub):
    p = sub.add_parser("generate", help="write random problems of a domain",
                       description="Uniformly random BlocksWorld problems (initial and goal states drawn "
                       "uniformly from all states), files bw-NN-KK.pddl plus domain.pddl.")
    p.add_argument("domain", choices=["blocksworld"])
    p.add_argument("out", type=Path)
    p.add_argument("--blocks", type=_size_range, default=_size_range("5-10"))
    p.add_argument("--per-size", type=_positive(int), default=10)
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(run=cmd_generate)


def cmd_generate(args) -> int:
    from domains.blocksworld.generator import generate
    paths = generate(args.out, args.blocks, args.per_size, args.seed)
    print(f"wrote {len(paths)} problems and domain.pddl to {args.out}")
    return SUCCESS


def _add_train_gnn_parser(sub):
    p = sub.add_parser("train-gnn", help="train the STRIPS-HGN heuristic",
                       description="Generate BlocksWorld problems, label the states along reference plans "
                       "(opt: Fast Downward astar(lmcut()); noopt: lama-first), train STRIPS-HGN, and write "
                       "OUT/config.json + OUT/model.safetensors. Resumes an interrupted run in OUT.")
    p.add_argument("--train-blocks", type=_size_range, default=_size_range("5-10"))
    p.add_argument("--per-size", type=_positive(int), default=40, help="training problems per size")
    p.add_argument("--labels", choices=["opt", "noopt"], default="opt")
    p.add_argument("--steps", type=_positive(int), default=10, help="message-passing steps M")
    p.add_argument("--hidden", type=_positive(int), default=32)
    p.add_argument("--epochs", type=_positive(int), default=60)
    p.add_argument("--batch-size", type=_positive(int), default=32)
    p.add_argument("--lr", type=_positive(float), default=1e-3)
    p.add_argument("--label-time-limit", type=_positive(float), default=120, metavar="S")
    p.add_argument("--jobs", type=_positive(int), default=2, help="planner processes for labelling")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--data", type=Path, default=Path("runs/hgn-data"), help="problems and label cache")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--no-resume", action="store_true")
    p.add_argument("--init-from", type=Path, default=None, metavar="CHECKPOINT",
                   help="start from this checkpoint's weights (same architecture), e.g. to train on more data")
    p.set_defaults(run=cmd_train_gnn)


def cmd_train_gnn(args) -> int:
    from planner.hgn.data import LABEL_SOURCES, build_dataset, label_problems
    from planner.hgn.train import TrainConfig, train
    from domains.blocksworld.generator import generate
    from tamp import __version__
    problems = generate(args.data / "problems", args.train_blocks, args.per_size, args.seed)
    domain = args.data / "problems" / "domain.pddl"
    print(f"labelling {len(problems)} problems with {LABEL_SOURCES[args.labels]} (cached in {args.data / 'labels'})")
    records = label_problems(domain, problems, args.labels, args.data / "labels", args.label_time_limit, args.jobs)
    tasks, samples = build_dataset(domain, problems, records)
    print(f"{len(tasks)} of {len(problems)} problems solved, {len(samples)} labelled states")
    if not samples:
        raise PlanningInputError("no labelled states: every labelling run failed", str(args.data))
    cfg = TrainConfig(epochs=args.epochs, batch_size=args.batch_size, lr=args.lr, hidden=args.hidden,
                      steps=args.steps, seed=args.seed)
    metadata = {"domain": "blocksworld", "code_version": __version__,
                "data": {"generator": "domains.blocksworld.generator (uniform states)",
                         "train_blocks": args.train_blocks, "per_size": args.per_size, "seed": args.seed,
                         "labels": args.labels, "label_planner": f"fast-downward {LABEL_SOURCES[args.labels]}",
                         "label_time_limit_s": args.label_time_limit, "problems_solved": len(tasks),
                         "states": len(samples)}}
    if args.init_from:
        metadata["data"]["init_from"] = str(args.init_from)
    summary = train(tasks, samples, cfg, args.out, metadata, resume=not args.no_resume, init_from=args.init_from)
    print(f"best validation loss {summary['best_val_loss']:.4f} after {summary['epochs']} epochs; "
          f"model in {args.out}")
    return SUCCESS


def _add_benchmark_parser(sub):
    p = sub.add_parser("benchmark", help="run heuristic benchmarks; 'benchmark report' makes the tables",
                       description="Run every (problem, configuration) pair of PROBLEMS (a folder with "
                       "domain.pddl) in worker processes, appending one JSON line per run to OUT/runs.jsonl; "
                       "a rerun skips finished pairs. 'tamp benchmark report RESULTS' writes the tables.",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("action", nargs="?", choices=["run", "report"], default="run")
    p.add_argument("results", nargs="?", type=Path, help="(report) the results folder with runs.jsonl")
    p.add_argument("--problems", type=Path, help="folder of problems with domain.pddl")
    p.add_argument("--heuristics", default="hmax,hadd,lmcut",
                   help="comma-separated; learned: hgn:PATH@M (M message-passing steps)")
    p.add_argument("--search", choices=["astar", "gbfs", "wastar"], default="astar")
    p.add_argument("--time-limit", type=_positive(float), default=300, metavar="S")
    p.add_argument("--memory-limit", type=_positive(float), default=None, metavar="MB")
    p.add_argument("--jobs", type=_positive(int), default=1)
    p.add_argument("--executor", choices=["local", "ray"], default="local")
    p.add_argument("--address", default=None, help="Ray cluster address HOST:PORT (default: start a local Ray)")
    p.add_argument("--out", type=Path, help="(run) results folder; (report) output folder, default RESULTS")
    p.add_argument("--reference", type=Path, default=None,
                   help="(report) Fast Downward / Scorpion logs folder or summary.csv to compare against")
    p.add_argument("--in-distribution", type=_size_range, default=_size_range("5-10"))
    p.add_argument("--title", default="Heuristic benchmark")
    p.set_defaults(run=cmd_benchmark)


def cmd_benchmark(args) -> int:
    import platform
    if args.action == "report":
        from benchmarks.report import write_report
        if args.results is None or not (args.results / "runs.jsonl").exists():
            raise PlanningInputError("no runs.jsonl in the results folder", str(args.results))
        if args.reference is not None and not args.reference.exists():
            raise PlanningInputError("reference logs not found", str(args.reference))
        machine = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
        report = write_report(args.results, args.out, args.reference,
                              (min(args.in_distribution), max(args.in_distribution)), args.title,
                              shlex.join(["tamp", *sys.argv[1:]]) if sys.argv[0].endswith("tamp") else None, machine)
        print(f"wrote {report}")
        return SUCCESS
    from benchmarks.runner import parse_configurations, run_benchmark
    if args.problems is None or args.out is None:
        raise PlanningInputError("benchmark run needs --problems DIR and --out DIR")
    if not (args.problems / "domain.pddl").exists():
        raise PlanningInputError("no domain.pddl in the problems folder", str(args.problems))
    try:
        configs = parse_configurations(args.heuristics, args.search)
    except ValueError as e:
        raise PlanningInputError(f"--heuristics: {e}")
    from planner.hgn.checkpoint import read_config
    for c in configs:
        if c.model:
            read_config(c.model)  # a bad model fails here, once, not in every run
    new = run_benchmark(args.problems, configs, args.out, args.time_limit, args.memory_limit, args.jobs,
                        args.executor, args.address)
    print(f"{len(new)} runs appended to {args.out / 'runs.jsonl'}")
    return SUCCESS


def _add_collect_parser(sub):
    p = sub.add_parser("collect", help="scripted-expert episodes into an HDF5 dataset; 'collect info|replay'",
                       description="Run the scripted expert for --episodes episodes spread evenly over the "
                       "chosen variations and write them to OUT (robomimic layout). A killed run keeps its "
                       "finished episodes in OUT.parts/ and the same command resumes it. "
                       "'tamp collect info DATASET' summarises a dataset; 'tamp collect replay DATASET "
                       "--episode I --video V.mp4' re-renders an episode with its ground-truth boxes.")
    p.add_argument("action", nargs="?", choices=["run", "info", "replay"], default="run")
    p.add_argument("dataset", nargs="?", type=Path, help="(info, replay) the dataset file")
    p.add_argument("--env", choices=["blocks", "pick-place"], default="blocks")
    p.add_argument("--robot", choices=["ur5e", "panda"], default="ur5e",
                   help="ur5e (the agent, Robotiq 2F-85) or panda (the demonstrator)")
    p.add_argument("--variations", default="all", help="'all' or comma-separated 1-based indices or keys")
    p.add_argument("--cubes", default="red,green,blue,yellow", help="(blocks) 3-6 cube colours")
    p.add_argument("--episodes", type=_positive(int), default=16)
    p.add_argument("--workers", type=_positive(int), default=1)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--camera-size", type=_positive(int), default=None, metavar="PX",
                   help="square image size (run: default 128; replay: default the dataset's)")
    p.add_argument("--no-depth", action="store_true", help="store RGB only")
    p.add_argument("--eye-in-hand", action="store_true", help="also render the wrist camera")
    p.add_argument("--no-render", action="store_true", help="no images (states, actions and labels only)")
    p.add_argument("--out", type=Path, help="(run) the dataset file to write")
    p.add_argument("--episode", type=int, default=0, help="(replay) episode index")
    p.add_argument("--video", type=Path, help="(replay) output .mp4 or .gif")
    p.add_argument("--stride", type=_positive(int), default=1, help="(replay) keep every STRIDE-th frame")
    p.add_argument("--json", action="store_true", help="(run, info) print a JSON summary")
    p.set_defaults(run=cmd_collect)


def cmd_collect(args) -> int:
    os.environ.setdefault("MUJOCO_GL", "egl")
    from skills import dataset
    if args.action in ("info", "replay"):
        if args.dataset is None:
            raise PlanningInputError(f"collect {args.action} needs a DATASET file")
        if args.action == "info":
            info = dataset.summary(args.dataset)
            print(json.dumps(info, indent=1) if args.json else "\n".join(f"{k}: {v}" for k, v in info.items()))
            return SUCCESS
        if args.video is None:
            raise PlanningInputError("collect replay needs --video OUT.mp4")
        from skills.replay import replay_frames, write_video
        frames = replay_frames(args.dataset, args.episode, size=args.camera_size, stride=args.stride)
        fps = max(1, round(20 / args.stride))
        print(f"wrote {write_video(frames, args.video, fps)} ({len(frames)} frames)")
        return SUCCESS
    from skills.collect import collect, env_args
    from skills.commands import select_variations
    if args.out is None:
        raise PlanningInputError("collect needs --out DATASET.hdf5")
    cubes = [c.strip() for c in args.cubes.split(",")]
    try:
        variations = select_variations(args.env, args.variations, cubes)
        from skills.sim.blocks import TabletopBlocks
        if args.env == "blocks":
            TabletopBlocks.check_cubes(cubes)
    except ValueError as e:
        raise PlanningInputError(str(e))
    setup = env_args(args.env, args.robot, args.camera_size or 128, not args.no_depth, args.eye_in_hand, cubes,
                     not args.no_render)
    result = collect(args.out, setup, variations, args.episodes, args.workers, args.seed)
    if args.json:
        print(json.dumps(result))
    elif result.get("already"):
        print(f"{args.out} already complete; nothing to do")
    else:
        print(f"wrote {args.out}: {result['written']} episodes collected now ({result['successes']} successful), "
              f"{result['skipped']} kept from an earlier run")
    return SUCCESS


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="tamp", description="Object-centric task planning with learned "
                                     "heuristics and skills.\n" + DESCRIPTION.split("\n", 1)[1],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_plan_parser(sub)
    _add_validate_parser(sub)
    _add_plan_and_execute_parser(sub)
    _add_generate_parser(sub)
    _add_train_gnn_parser(sub)
    _add_benchmark_parser(sub)
    _add_collect_parser(sub)
    return parser


def main(argv=None) -> int:
    from planner.hgn.checkpoint import CheckpointError
    from skills.dataset import DatasetError
    args = build_parser().parse_args(argv)
    try:
        code = args.run(args)
    except CheckpointError as e:
        print(f"tamp {args.command}: bad checkpoint: {e}", file=sys.stderr)
        code = BAD_CHECKPOINT
    except DatasetError as e:
        print(f"tamp {args.command}: bad dataset: {e}", file=sys.stderr)
        code = BAD_DATASET
    except UnsupportedFeatureError as e:
        print(f"tamp {args.command}: unsupported: {e}", file=sys.stderr)
        code = UNSUPPORTED
    except PlanningInputError as e:
        print(f"tamp {args.command}: error: {e}", file=sys.stderr)
        code = BAD_INPUT
    except KeyboardInterrupt:
        print(f"tamp {args.command}: interrupted", file=sys.stderr)
        code = 130
    sys.stdout.flush()
    return code


if __name__ == "__main__":
    sys.exit(main())
