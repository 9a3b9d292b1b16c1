"""`tamp generate`: uniformly random BlocksWorld problems."""
from __future__ import annotations

from tamp.arguments import add_subcommand, output_folder, positive, problem_sizes
from tamp.exitcodes import SUCCESS


def add_parser(sub) -> None:
    p = add_subcommand(sub, "generate", "write random problems of a domain",
                       "Uniformly random BlocksWorld problems (initial and goal states drawn uniformly from all "
                       "states), files bw-NN-KK.pddl plus domain.pddl.")
    p.add_argument("domain", choices=["blocksworld"], help="the domain")
    p.add_argument("out", type=output_folder, help="output folder")
    p.add_argument("--blocks", type=problem_sizes, default="5-10", help="problem sizes, e.g. 5-10 or 3,4,11")
    p.add_argument("--per-size", type=positive(int), default=10, help="problems per size")
    p.add_argument("--seed", type=int, default=0, help="problem (n, k) depends only on (seed, n, k)")
    p.set_defaults(run=run)


def run(args) -> int:
    from domains.blocksworld.generator import generate

    paths = generate(args.out, args.blocks, args.per_size, args.seed)
    print(f"wrote {len(paths)} problems and domain.pddl to {args.out}")
    return SUCCESS
