"""Frames rendered from a dataset's stored simulator states, cached per dataset: rendering costs
70-85 ms a frame, so each training run renders only the frames it uses, once.

The cache file is `cache/<dataset name>-<hash>.npz` (plain arrays, no pickles, written
atomically), the hash over the dataset's path, size and modification time, the renderer's
version and the settings that dataset's render depends on (all of them unless the caller says
which, e.g. `ByRobot`): a changed dataset or setting renders again, a setting only the other
robot's datasets use does not, and a killed run re-renders at most the datasets it was on (one per
rendering process).
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from planner.files import write_npz_atomic


Depends = Callable[[Path], Iterable[str]]  # a dataset -> the names of the settings its render uses


@dataclass(frozen=True)
class ByRobot:
    """A `Depends`: a renderer uses the settings `agent` on the datasets of `agent_robot` and
    `demonstrator` on the others (by the robot the dataset records)."""

    agent_robot: str
    agent: tuple[str, ...]
    demonstrator: tuple[str, ...]

    def __call__(self, path: Path) -> tuple[str, ...]:
        from skills.dataset import summary

        return self.agent if summary(path)["env_args"]["robot"] == self.agent_robot else self.demonstrator


def cached_all(paths: list[Path], cache: Path, settings: dict, render, version: dict, progress=None,
               workers: int = 1, depends: Depends | None = None) -> list[dict[str, np.ndarray]]:
    """`cached` of every path, in order, each keyed on the settings `depends(path)` names (all of
    them without `depends`). With `workers` > 1 the datasets not in the cache yet are first
    rendered in that many processes (one dataset each; `render` must be a module-level function),
    and `progress` then counts a dataset's episodes when it is done."""
    files = {p: _file(p, cache, settings, version, depends) for p in paths}
    missing = [p for p in paths if not files[p].exists()]
    counted: set = set()
    if workers > 1 and len(missing) > 1:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, as_completed

        from skills.dataset import summary

        # a worker that dies (out of memory, a simulator crash) raises BrokenProcessPool here, not a hang
        with ProcessPoolExecutor(min(workers, len(missing)), mp_context=mp.get_context("spawn")) as pool:
            jobs = [pool.submit(_render_into_cache, p, files[p], settings, render) for p in missing]
            for job in as_completed(jobs):
                if progress:
                    progress(summary(job.result())["episodes"])
        counted = set(missing)
    return [cached(p, files[p], settings, render, None if p in counted else progress) for p in paths]


def _render_into_cache(path: Path, file: Path, settings: dict, render) -> Path:
    cached(path, file, settings, render)
    return path


def _file(path: Path, cache: Path, settings: dict, version: dict, depends: Depends | None) -> Path:
    """The cache file of `path`: see the module's docstring."""
    used = settings if depends is None else {k: settings[k] for k in depends(path)}
    key = hashlib.sha256(json.dumps({"file": str(Path(path).resolve()), "size": Path(path).stat().st_size,
                                     "mtime": Path(path).stat().st_mtime_ns, **version, **used},
                                    sort_keys=True).encode()).hexdigest()[:16]
    return cache / f"{Path(path).stem}-{key}.npz"


def cached(path: Path, file: Path, settings: dict, render, progress=None) -> dict[str, np.ndarray]:
    """`render(path, progress=progress, **settings)`, read from its cache `file` (`_file`) when
    rendered before; `progress(n)` counts episodes either way."""
    if file.exists():
        if progress:
            from skills.dataset import summary
            progress(summary(path)["episodes"])
        with np.load(file, allow_pickle=False) as f:
            return {k: f[k] for k in f.files}
    arrays = render(path, progress=progress, **settings)
    file.parent.mkdir(parents=True, exist_ok=True)
    write_npz_atomic(file, arrays)
    return arrays
