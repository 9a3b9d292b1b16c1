"""`tamp train-gnn`: generate BlocksWorld problems, label them with Fast Downward, train STRIPS-HGN."""
from __future__ import annotations

from pathlib import Path

from tamp.arguments import add_subcommand, positive, problem_sizes
from tamp.exitcodes import SUCCESS


def add_parser(sub) -> None:
    p = add_subcommand(sub, "train-gnn", "train the STRIPS-HGN heuristic",
                       "Generate BlocksWorld problems, label the states along reference plans (opt: Fast Downward "
                       "astar(lmcut()); noopt: lama-first), train STRIPS-HGN, and write OUT/config.json + "
                       "OUT/model.safetensors. Resumes an interrupted run in OUT.")
    p.add_argument("--train-blocks", type=problem_sizes, default="5-10", help="training problem sizes")
    p.add_argument("--per-size", type=positive(int), default=40, help="training problems per size")
    p.add_argument("--labels", choices=["opt", "noopt"], default="opt", help="optimal or satisficing plans")
    p.add_argument("--steps", type=positive(int), default=10, help="message-passing steps M")
    p.add_argument("--hidden", type=positive(int), default=32, help="latent width")
    p.add_argument("--epochs", type=positive(int), default=60, help="most epochs (early stopping may end sooner)")
    p.add_argument("--batch-size", type=positive(int), default=32, help="states per optimiser step")
    p.add_argument("--lr", type=positive(float), default=1e-3, help="Adam learning rate")
    p.add_argument("--label-time-limit", type=positive(float), default=120, metavar="S",
                   help="seconds per labelling plan")
    p.add_argument("--jobs", type=positive(int), default=2, help="planner processes for labelling")
    p.add_argument("--seed", type=int, default=0, help="seed of problems, split, initialisation and shuffles")
    p.add_argument("--data", type=Path, default=Path("runs/hgn-data"), help="problems and label cache")
    p.add_argument("--out", type=Path, required=True, help="checkpoint folder")
    p.add_argument("--no-resume", action="store_true", help="start afresh even if OUT holds a training state")
    p.add_argument("--init-from", type=Path, default=None, metavar="CHECKPOINT",
                   help="start from this checkpoint's weights (same architecture), e.g. to train on more data")
    p.set_defaults(run=run)


def run(args) -> int:
    from domains.blocksworld.generator import generate
    from planner.errors import PlanningInputError
    from planner.hgn.checkpoint import read_config
    from planner.hgn.data import LABEL_SOURCES, build_dataset, label_problems
    from planner.hgn.train import TrainConfig, train, training_metadata
    from tamp import __version__

    if args.init_from is not None:
        read_config(args.init_from)  # a bad checkpoint fails now, not after labelling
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
    metadata = training_metadata(args.train_blocks, args.per_size, args.seed, args.labels, args.label_time_limit,
                                 len(tasks), len(samples), __version__, args.init_from)
    summary = train(tasks, samples, cfg, args.out, metadata, resume=not args.no_resume, init_from=args.init_from)
    print(f"best validation loss {summary['best_val_loss']:.4f} after {summary['epochs']} epochs; model in {args.out}")
    return SUCCESS
