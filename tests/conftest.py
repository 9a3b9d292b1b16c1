"""Shared fixtures: bundled domains and the reference BlocksWorld set (../shared/reference)."""
import csv
import os
from pathlib import Path

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # headless off-screen rendering for the simulation tests

from domains import ROOT as DOMAINS

REPO = Path(__file__).resolve().parents[1]
REFERENCE = Path(os.environ.get("TAMP_REFERENCE", REPO.parent / "shared" / "reference")) / "blocksworld"


def reference_or_skip() -> Path:
    if not (REFERENCE / "problems" / "domain.pddl").exists():
        pytest.skip(f"reference data not found at {REFERENCE} (set TAMP_REFERENCE)")
    return REFERENCE


def reference_problems(max_blocks=15, min_blocks=3):
    if not REFERENCE.exists():
        return []
    return sorted(p.stem for p in (REFERENCE / "problems").glob("bw-*.pddl")
                  if min_blocks <= int(p.stem.split("-")[1]) <= max_blocks)


def load_summary():
    rows = list(csv.DictReader(open(reference_or_skip() / "scorpion" / "summary.csv")))
    return {(r["problem"], r["config"]): r for r in rows}


def load_optimal():
    rows = csv.DictReader(open(reference_or_skip() / "optimal.csv"))
    return {r["problem"]: int(r["optimal_length"]) for r in rows if r["optimal_length"]}


@pytest.fixture(scope="session")
def summary():
    return load_summary()


@pytest.fixture(scope="session")
def optimal():
    return load_optimal()


def ref_task(name):
    from planner import load_task
    ref = reference_or_skip()
    return load_task(ref / "problems" / "domain.pddl", ref / "problems" / f"{name}.pddl")


def domain_files(domain, problem):
    return DOMAINS / domain / "domain.pddl", DOMAINS / domain / f"{problem}.pddl"
