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

import functools
import os
import sys
from collections.abc import Callable
from typing import Any, TypeVar

from rbt_arena.errors import UnsupportedGame
from rbt_arena.extras import install, installed

F = TypeVar("F", bound=Callable[..., Any])
INSTALL = install("numba")
DISABLED = os.environ.get("RBT_NO_NUMBA", "") not in ("", "0")
"""``RBT_NO_NUMBA=1`` runs every kernel as Python (the reference: tests compare the two)."""
AVAILABLE = not DISABLED and installed("numba")
"""Whether kernels are compiled."""


class Kernel:
    """A kernel whose module is loaded but whose compiler is not yet: numba (0.2–0.4 s to import)
    loads when the first kernel is called, so a command that never runs one never pays for it.

    The first call turns every waiting kernel into its numba dispatcher and puts the dispatcher
    in place of the kernel wherever a module holds it: numba resolves a kernel's callees by name
    in its module's globals when it compiles, and a caller must find dispatchers there."""

    def __init__(self, fn: Callable[..., Any]):
        self.py_func = fn
        self.dispatcher: Any = None
        functools.update_wrapper(self, fn)

    def __call__(self, *args: Any) -> Any:
        if self.dispatcher is None:
            _compile_waiting()
        return self.dispatcher(*args)

    @property
    def signatures(self) -> list[Any]:
        """The compiled signatures (none before the first call), as numba's dispatcher has them."""
        return [] if self.dispatcher is None else list(self.dispatcher.signatures)


_waiting: list[Kernel] = []
_numba: Any = None


def _dispatcher(fn: Callable[..., Any]) -> Any:
    cached = not fn.__code__.co_filename.startswith("<")  # a function typed in (a doctest) has no file to cache by
    return _numba.njit(cache=cached, nogil=True)(fn)


def _compile_waiting() -> None:
    global _numba
    import numba

    _numba = numba
    waiting, _waiting[:] = list(_waiting), []
    for kernel in waiting:
        kernel.dispatcher = _dispatcher(kernel.py_func)
    by_id = {id(k): k.dispatcher for k in waiting}
    namespaces = [k.py_func.__globals__ for k in waiting]
    namespaces += [vars(m) for m in list(sys.modules.values()) if getattr(m, "__dict__", None) is not None]
    for namespace in namespaces:
        for name, value in list(namespace.items()):
            if type(value) is Kernel and id(value) in by_id:  # type(): some objects warn when asked their __class__
                namespace[name] = by_id[id(value)]


def njit(fn: F) -> F:
    """``numba.njit`` (cached on disk, no Python objects inside) where numba is available, else
    ``fn`` itself. numba itself loads when a kernel is first called (:class:`Kernel`)."""
    if not AVAILABLE:
        return fn
    if _numba is not None:  # numba is loaded: compile as usual
        return _dispatcher(fn)
    kernel = Kernel(fn)
    _waiting.append(kernel)
    return kernel  # type: ignore[return-value]


def require(what: str) -> None:
    """Raise :class:`~rbt_arena.errors.UnsupportedGame` naming ``what`` unless kernels are compiled."""
    if not AVAILABLE:
        why = "RBT_NO_NUMBA is set" if DISABLED else "numba is not installed"
        raise UnsupportedGame(f"{what} needs compiled kernels ({why}): {INSTALL}")


__all__ = ["AVAILABLE", "INSTALL", "Kernel", "njit", "require"]
