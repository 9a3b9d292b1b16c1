"""Single pick-and-place commands and the variations they fall into.

A command names the object to pick and its place: a cube, a free table slot
or a bin. Its `variation` is the key shared by agent and demonstrator data
(e.g. ``pick-place/red_box/bin2`` or ``blocks/red/slot``: every free slot is
one variation).
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Command:
    env: str  # "blocks" | "pick-place"
    pick: str
    place: str

    @property
    def variation(self) -> str:
        place = "slot" if self.place.startswith("slot") else self.place
        return f"{self.env}/{self.pick}/{place}"

    @property
    def place_kind(self) -> str:
        """"cube", "slot" or "bin"."""
        if self.place.startswith("slot"):
            return "slot"
        return "bin" if self.place.startswith("bin") else "cube"

    def text(self) -> str:
        slot = "a free slot" if self.place == "slot" else f"free slot {self.place}"
        where = {"cube": f"on cube {self.place}", "slot": f"on {slot}",
                 "bin": f"into {self.place}"}[self.place_kind]
        return f"pick {self.pick}, place it {where}"

    def to_dict(self) -> dict:
        return {"env": self.env, "pick": self.pick, "place": self.place, "variation": self.variation}


def variations(env: str, cubes=("red", "green", "blue", "yellow")) -> list[str]:
    """Every variation key of an env, in a fixed order (Pick-Place: the thesis' 1-16)."""
    if env == "pick-place":
        from skills.sim.pick_place import BIN_NAMES, BOX_COLOURS

        return [f"pick-place/{c}_box/{b}" for c in BOX_COLOURS for b in BIN_NAMES]
    if env == "blocks":
        return [f"blocks/{x}/{y}" for x in cubes for y in list(cubes) + ["slot"] if y != x]
    raise ValueError(f"unknown env {env!r}")


def select_variations(env: str, spec: str, cubes=("red", "green", "blue", "yellow")) -> list[str]:
    """`all`, or a comma-separated list of 1-based indices into `variations(env)` or of variation keys."""
    every = variations(env, cubes)
    if spec == "all":
        return every
    chosen = []
    for item in (s.strip() for s in spec.split(",")):
        if item.isdigit() and 1 <= int(item) <= len(every):
            chosen.append(every[int(item) - 1])
        elif item in every:
            chosen.append(item)
        else:
            raise ValueError(f"unknown variation {item!r}: use 1-{len(every)} or a key such as {every[0]}")
    return chosen


def variations_tag(env: str, chosen: list[str] | None, cubes=("red", "green", "blue", "yellow")) -> str:
    """A result file's mark of the variations a run chose: '' for all of them (or None), else
    'variations-' and their 1-based indices, e.g. 'variations-1-6-11-16'."""
    every = variations(env, cubes)
    if chosen is None or list(chosen) == every:
        return ""
    return "variations-" + "-".join(str(every.index(v) + 1) for v in chosen)
