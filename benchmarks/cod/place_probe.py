"""Where a blocks detector's place box goes wrong: per fresh episode (`tamp eval-cod`'s code, one
episode per seed), the place IoU and false positives grouped by command kind (a cube or a free
slot), and whether the detector's command head names the commanded pick and place from the very
demonstration clip that conditions the episode. A right command read with a wrong place box
points at the agent side (the box head on the agent's scene), a wrong read at the demonstration
encoder:

    python benchmarks/cod/place_probe.py --model checkpoints/cod-blocks --seeds 0 40
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np


def probe_episode(model, seed: int) -> dict:
    """One fresh episode of seed `seed`: its command, place IoU and false positives, and the
    command head's pick and place read from its demonstration clip."""
    from perception.cod.evaluate import evaluate
    from perception.cod.train import command_parts

    samples: list = []
    result = evaluate(model, "blocks", 1, seed, samples=samples)
    sample, place, read = samples[0], result["target-place"], result["command_read_right"]
    command = command_parts(sample["variation"])
    return {"variation": sample["variation"], "kind": "slot" if command[1] == "slot" else "cube",
            "place_iou": place["iou_avg"], "frames": place["frames"],
            "false_positives": place["false_positives_reaching"] + place["false_positives_placing"],
            "read_right": read["pick"] == read["place"] == 1}


def summary_rows(episodes: list[dict]) -> list[str]:
    """The Markdown table of `episodes` grouped by place kind."""
    lines = ["| place | episodes | place IoU | false positives / frames | command read right |", "|---|---|---|---|---|"]
    for kind in ("cube", "slot"):
        mine = [e for e in episodes if e["kind"] == kind]
        if mine:
            lines.append(f"| {kind} | {len(mine)} | {np.mean([e['place_iou'] for e in mine]):.3f} | "
                         f"{sum(e['false_positives'] for e in mine)} / {sum(e['frames'] for e in mine)} | "
                         f"{sum(e['read_right'] for e in mine)} / {len(mine)} |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--model", type=Path, default=Path("checkpoints/cod-blocks"))
    parser.add_argument("--seeds", type=int, nargs=2, default=(0, 40), metavar=("FIRST", "END"),
                        help="episode seeds FIRST .. END - 1")
    args = parser.parse_args()

    import torch

    from perception.cod.checkpoint import load_detector

    torch.set_num_threads(1)
    model, _ = load_detector(args.model, "blocks")
    if not (model.config.picks and model.config.places):
        parser.error(f"{args.model} has no command heads")
    episodes = []
    for seed in range(*args.seeds):
        episodes.append(probe_episode(model, seed))
        e = episodes[-1]
        print(f"seed {seed}: {e['variation']}, place IoU {e['place_iou']:.3f}, {e['false_positives']} false positives, "
              f"command read {'right' if e['read_right'] else 'wrong'}", flush=True)
    print(f"\n{args.model}, seeds {args.seeds[0]}-{args.seeds[1] - 1}\n")
    print("\n".join(summary_rows(episodes)))


if __name__ == "__main__":
    main()
