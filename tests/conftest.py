"""Shared fixtures: bundled domains and the reference BlocksWorld set.

Two sources of reference problems, and two helpers to say which a test needs:

* the full reference set, `$TAMP_REFERENCE/blocksworld` (default ../shared/reference
  beside the repository): 130 problems with Scorpion's logs and summary.csv and
  the optimal plan lengths. Tests that check *every* reference problem ask for it
  with `full_reference()` and skip without it.
* the vendored subset, tests/data/reference/blocksworld: a few problems of each
  size with their rows and some logs, in the same layout (see tests/data/README.md).
  Tests that need only some problems use `reference()`: the full set when it is
  there, else the subset, so they run on a clone alone.

`subset_problems()` and `full_reference_problems()` list the names of each;
`REFERENCE`, `ref_problem`, `ref_task`, `load_summary`/`summary` and
`load_optimal`/`optimal` all read from `reference()`.
"""
import csv
import os
from pathlib import Path

import pytest

import skills.sim  # noqa: E402,F401  (sets MUJOCO_GL for headless rendering before mujoco loads)

from domains import ROOT as DOMAINS

REPO = Path(__file__).resolve().parents[1]
FULL_REFERENCE = Path(os.environ.get("TAMP_REFERENCE", REPO.parent / "shared" / "reference")) / "blocksworld"
VENDORED_REFERENCE = Path(__file__).resolve().parent / "data" / "reference" / "blocksworld"


TINY_POLICY = dict(image_size=32, demo_size=16, demo_frames=2, width=8, embedding=16, layers=1, heads=2,
                   hidden=32)  # a policy network small enough to train in a test


def have_full_reference() -> bool:
    return (FULL_REFERENCE / "problems" / "domain.pddl").exists()


def full_reference() -> Path:
    """The full reference set; skips the calling test when it is absent."""
    if not have_full_reference():
        pytest.skip(f"full reference set not found at {FULL_REFERENCE} (set TAMP_REFERENCE)")
    return FULL_REFERENCE


def reference() -> Path:
    """The full reference set when present, else the vendored subset under tests/data."""
    return FULL_REFERENCE if have_full_reference() else VENDORED_REFERENCE


REFERENCE = reference()


def _names(root, max_blocks, min_blocks):
    return sorted(p.stem for p in (root / "problems").glob("bw-*.pddl")
                  if min_blocks <= int(p.stem.split("-")[1]) <= max_blocks)


def subset_problems(max_blocks=15, min_blocks=3):
    """Names of the vendored problems with min_blocks..max_blocks blocks (load them with `ref_task`,
    which reads `reference()`: the same files either way)."""
    return _names(VENDORED_REFERENCE, max_blocks, min_blocks)


def full_reference_problems(max_blocks=15, min_blocks=3):
    """Names of the full set's problems; [] without it (the test then skips in `full_reference()`)."""
    return _names(FULL_REFERENCE, max_blocks, min_blocks) if have_full_reference() else []


def load_summary():
    rows = list(csv.DictReader(open(reference() / "scorpion" / "summary.csv")))
    return {(r["problem"], r["config"]): r for r in rows}


def load_optimal():
    rows = csv.DictReader(open(reference() / "optimal.csv"))
    return {r["problem"]: int(r["optimal_length"]) for r in rows if r["optimal_length"]}


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: a long test (seconds to minutes); deselect with -m 'not slow'")


@pytest.fixture(scope="session")
def summary():
    return load_summary()


@pytest.fixture(scope="session")
def optimal():
    return load_optimal()


def ref_problem(name):
    """Paths (domain, problem) of reference problem `name`."""
    ref = reference()
    problem = ref / "problems" / f"{name}.pddl"
    if not problem.exists():
        pytest.fail(f"{name} is not in {ref}: add it to PROBLEMS in tests/data/make_subset.py and rerun it")
    return ref / "problems" / "domain.pddl", problem


def ref_task(name):
    from planner import load_task
    return load_task(*ref_problem(name))


def domain_files(domain, problem):
    return DOMAINS / domain / "domain.pddl", DOMAINS / domain / f"{problem}.pddl"
