"""A small on-disk cache for solved tables, safe against corruption and concurrent writers.

Files live in ``$RBT_CACHE_DIR`` or the user's cache directory (``$XDG_CACHE_HOME/rbt-arena``,
``~/Library/Caches/rbt-arena``, ``%LOCALAPPDATA%\\rbt-arena``). Each file is an ``.npz`` with a
format version and a SHA-256 of its arrays; a file that fails any check is ignored (and later
replaced). Writes go to a temporary file that is renamed into place, so a reader never sees a
half-written file and two writers cannot interleave.
"""

from __future__ import annotations

import hashlib
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from rbt_arena.errors import CacheError

FORMAT_VERSION = 1


def cache_dir() -> Path:
    """Where cached tables are kept."""
    env = os.environ.get("RBT_CACHE_DIR")
    if env:
        return Path(env)
    if sys.platform == "darwin":
        return Path.home() / "Library" / "Caches" / "rbt-arena"
    if os.name == "nt":
        return Path(os.environ.get("LOCALAPPDATA", Path.home())) / "rbt-arena"
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "rbt-arena"


def _digest(arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(name.encode())
        h.update(str(a.dtype).encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def check_writable() -> Path:
    """The cache directory, made if missing, or :class:`~rbt_arena.errors.CacheError` if it
    cannot take files (a file in its place, no permission): checked before a long solve."""
    directory = cache_dir()
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CacheError(f"the solver cache {directory} cannot be created ({exc.strerror or exc}); "
                         "set RBT_CACHE_DIR to a writable directory") from None
    if not directory.is_dir():
        raise CacheError(f"the solver cache {directory} is not a directory; set RBT_CACHE_DIR to one")
    probe = directory / f".rbt-write-check-{os.getpid()}"
    try:  # os.access says yes to root; a file made and removed says what the file system allows
        probe.touch()
        probe.unlink()
    except OSError as exc:
        raise CacheError(f"the solver cache {directory} cannot be written ({exc.strerror or exc}); "
                         "set RBT_CACHE_DIR to a writable directory") from None
    return directory


def save(name: str, meta: str, arrays: dict[str, np.ndarray]) -> Path:
    """Write ``arrays`` under ``name``, tagged with ``meta`` (what they were computed for)."""
    directory = check_writable()
    path = directory / name
    payload: dict[str, Any] = {**arrays, "_meta": np.array(meta), "_version": np.array(FORMAT_VERSION)}
    payload["_sha256"] = np.array(_digest(payload))
    try:
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{name}.", suffix=".tmp")
    except OSError as exc:
        raise CacheError(f"cannot write to the solver cache {directory}: {exc.strerror or exc}") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **payload)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def load(name: str, meta: str) -> dict[str, np.ndarray] | None:
    """The arrays saved under ``name`` for ``meta``, or None if missing, stale or corrupt."""
    path = cache_dir() / name
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except Exception:  # missing, truncated, not a zip, bad array: not to be trusted
        return None
    try:
        digest = str(arrays.pop("_sha256"))
        if _digest(arrays) != digest:
            return None
        if int(arrays.pop("_version")) != FORMAT_VERSION or str(arrays.pop("_meta")) != meta:
            return None
    except (KeyError, ValueError, TypeError):
        return None
    return arrays
