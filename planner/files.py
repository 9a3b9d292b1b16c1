"""Writing files so that a reader sees the old content or the new, never a part (and a failed
write leaves neither a partial file nor a temporary one behind)."""
from __future__ import annotations

import contextlib
import os
import threading
from pathlib import Path


def temporary_sibling(path: Path) -> Path:
    """A private temporary name beside `path` (same folder, so `os.replace` is atomic)."""
    return path.with_name(f".{path.name}.{os.getpid()}-{threading.get_ident()}.tmp")


@contextlib.contextmanager
def atomic_path(path: str | Path):
    """Yield a temporary path to write; on success it replaces `path` in one rename, on an
    exception it is removed and `path` is left as it was."""
    path = Path(path)
    tmp = temporary_sibling(path)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())  # as a plain open() would (some writers create files 0600)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomic(path: str | Path, data: str | bytes, keep_identical: bool = False) -> None:
    """Write `data` (text or bytes) to `path` atomically. With `keep_identical`, a file that already
    holds exactly `data` is not touched (concurrent readers, e.g. two training runs sharing a data
    folder, never see it change)."""
    path = Path(path)
    raw = data.encode() if isinstance(data, str) else data
    if keep_identical and path.exists() and path.read_bytes() == raw:
        return
    with atomic_path(path) as tmp:
        tmp.write_bytes(raw)


def write_npz_atomic(path: str | Path, arrays: dict) -> None:
    """`arrays` (name -> numpy array) as an uncompressed .npz at `path`, atomically; read it back
    with `numpy.load(path, allow_pickle=False)`."""
    import io

    import numpy as np

    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    write_atomic(path, buffer.getvalue())
