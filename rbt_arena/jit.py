"""Compiled kernels, where numba is installed: the one switch for every ``@njit`` in RBT Arena.

The engines beyond the 3x3 board (the m,n,k solver and search, beliefs over bitboards) are loops
over bit masks that numba compiles to machine code; numpy cannot vectorise a game-tree search.
numba is the ``numba`` extra (``pip install -e ".[numba]"``): without it a kernel is the plain
Python function it decorates (the same results, a hundred times slower), and the commands that
need speed say so with :func:`require`.

    >>> from rbt_arena.jit import njit
    >>> @njit
    ... def twice(x):
    ...     return 2 * x
    >>> twice(21)
    42
"""

from __future__ import annotations

import importlib.util
import os
from collections.abc import Callable
from typing import Any, TypeVar

from rbt_arena.errors import UnsupportedGame

F = TypeVar("F", bound=Callable[..., Any])
INSTALL = 'pip install -e ".[numba]"'
DISABLED = os.environ.get("RBT_NO_NUMBA", "") not in ("", "0")
"""``RBT_NO_NUMBA=1`` runs every kernel as Python (the reference: tests compare the two)."""
AVAILABLE = not DISABLED and importlib.util.find_spec("numba") is not None
"""Whether kernels are compiled."""


def njit(fn: F) -> F:
    """``numba.njit`` (cached on disk, no Python objects inside) where numba is available, else
    ``fn`` itself."""
    if not AVAILABLE:
        return fn
    import numba

    cached = not fn.__code__.co_filename.startswith("<")  # a function typed in (a doctest) has no file to cache by
    return numba.njit(cache=cached, nogil=True)(fn)  # type: ignore[return-value]


def require(what: str) -> None:
    """Raise :class:`~rbt_arena.errors.UnsupportedGame` naming ``what`` unless kernels are compiled."""
    if not AVAILABLE:
        why = "RBT_NO_NUMBA is set" if DISABLED else "numba is not installed"
        raise UnsupportedGame(f"{what} needs compiled kernels ({why}): {INSTALL}")


__all__ = ["AVAILABLE", "INSTALL", "njit", "require"]
