"""Frames rendered from a dataset's stored simulator states, cached per dataset: rendering costs
70-85 ms a frame, so each training run renders only the frames it uses, once.

The cache file is `cache/<dataset name>-<hash>.npz` (plain arrays, no pickles, written
atomically), the hash over the dataset's path, size and modification time, the renderer's
version and its settings: a changed dataset or setting renders again, and a killed run
re-renders at most the dataset it was on.
"""
from __future__ import annotations

import hashlib
import io
import json
from pathlib import Path

import numpy as np

from planner.files import write_atomic


def cached(path: Path, cache: Path, settings: dict, render, version: dict, progress=None) -> dict[str, np.ndarray]:
    """`render(path, progress=progress, **settings)`, from `cache` when rendered before by the same
    renderer `version` with the same settings; `progress(n)` counts episodes either way."""
    key = hashlib.sha256(json.dumps({"file": str(Path(path).resolve()), "size": Path(path).stat().st_size,
                                     "mtime": Path(path).stat().st_mtime_ns, **version, **settings},
                                    sort_keys=True).encode()).hexdigest()[:16]
    file = cache / f"{Path(path).stem}-{key}.npz"
    if file.exists():
        if progress:
            from skills.dataset import summary
            progress(summary(path)["episodes"])
        with np.load(file, allow_pickle=False) as f:
            return {k: f[k] for k in f.files}
    arrays = render(path, progress=progress, **settings)
    cache.mkdir(parents=True, exist_ok=True)
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    write_atomic(file, buffer.getvalue())
    return arrays
