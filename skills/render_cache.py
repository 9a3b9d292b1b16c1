"""Frames rendered from a dataset's stored simulator states, cached per dataset: rendering costs
70-85 ms a frame, so each training run renders only the frames it uses, once.

The cache file is `cache/<dataset name>-<hash>.npz` (plain arrays, no pickles, written
atomically), the hash over the dataset's path, size and modification time, the renderer's
version and its settings: a changed dataset or setting renders again, and a killed run
re-renders at most the datasets it was on (one per rendering process).
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from planner.files import write_npz_atomic


def cached_all(paths: list[Path], cache: Path, settings: dict, render, version: dict, progress=None,
               workers: int = 1) -> list[dict[str, np.ndarray]]:
    """`cached` of every path, in order. With `workers` > 1 the datasets not in the cache yet are
    first rendered in that many processes (one dataset each; `render` must be a module-level
    function), and `progress` then counts a dataset's episodes when it is done."""
    missing = [p for p in paths if not _file(p, cache, settings, version).exists()]
    counted: set = set()
    if workers > 1 and len(missing) > 1:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, as_completed

        from skills.dataset import summary

        # a worker that dies (out of memory, a simulator crash) raises BrokenProcessPool here, not a hang
        with ProcessPoolExecutor(min(workers, len(missing)), mp_context=mp.get_context("spawn")) as pool:
            jobs = [pool.submit(_render_into_cache, p, cache, settings, render, version) for p in missing]
            for job in as_completed(jobs):
                if progress:
                    progress(summary(job.result())["episodes"])
        counted = set(missing)
    return [cached(p, cache, settings, render, version, None if p in counted else progress) for p in paths]


def _render_into_cache(path: Path, cache: Path, settings: dict, render, version: dict) -> Path:
    cached(path, cache, settings, render, version)
    return path


def _file(path: Path, cache: Path, settings: dict, version: dict) -> Path:
    key = hashlib.sha256(json.dumps({"file": str(Path(path).resolve()), "size": Path(path).stat().st_size,
                                     "mtime": Path(path).stat().st_mtime_ns, **version, **settings},
                                    sort_keys=True).encode()).hexdigest()[:16]
    return cache / f"{Path(path).stem}-{key}.npz"


def cached(path: Path, cache: Path, settings: dict, render, version: dict, progress=None) -> dict[str, np.ndarray]:
    """`render(path, progress=progress, **settings)`, from `cache` when rendered before by the same
    renderer `version` with the same settings; `progress(n)` counts episodes either way."""
    file = _file(path, cache, settings, version)
    if file.exists():
        if progress:
            from skills.dataset import summary
            progress(summary(path)["episodes"])
        with np.load(file, allow_pickle=False) as f:
            return {k: f[k] for k in f.files}
    arrays = render(path, progress=progress, **settings)
    cache.mkdir(parents=True, exist_ok=True)
    write_npz_atomic(file, arrays)
    return arrays
