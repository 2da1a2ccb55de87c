"""Checks on the files and directories a command will write, made before the work starts (and
without writing anything: a directory that does not exist yet is made only when it is written)."""

from __future__ import annotations

import os
from pathlib import Path

from rbt_arena.errors import RBTError


class PathError(RBTError):
    """A file or directory that cannot be written where a command must write."""


def check_writable_dir(directory: Path, what: str) -> None:
    """Raise :class:`PathError` unless files can be made in ``directory``: it is a writable
    directory, or it does not exist yet and its nearest existing parent is one."""
    existing = directory
    while not existing.exists():
        if existing.parent == existing:
            break
        existing = existing.parent
    if not existing.is_dir():
        raise PathError(f"{what} {directory} is a file, not a directory" if existing == directory
                        else f"cannot create {what} directory {directory}: {existing} is a file")
    import tempfile

    try:  # os.access says yes to root; a file made and removed says what the file system allows
        fd, probe = tempfile.mkstemp(dir=existing, prefix=".rbt-write-check-")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        verb = "write" if existing == directory else "create"
        place = f"{what} into {directory}" if existing == directory else f"{what} directory {directory}"
        raise PathError(f"cannot {verb} {place}: {exc.strerror or exc}") from None
