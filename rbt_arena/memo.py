"""The process's memos: what it keeps once computed, and the one way to forget all of it.

Tables, solvers, belief trackers, bots' decisions and a worker's bots are computed once per
process and kept, so that a tournament pays for each once. They only grow. :func:`clear` empties
every one of them at once (they refer to each other: an opponent model's table, the Q-values
made from it, a bot's decisions under both), for a long-running process, a notebook after a bot
changed, or a benchmark that wants a cold start:

    >>> from rbt_arena import memo
    >>> memo.clear()
    >>> "opponent models" in memo.names()
    True

A memo is a dict made by :func:`table` or a function wrapped by :func:`function`; either
registers itself under a name. Caches of the rules' own tables (positions, placements, window
codes) are bounded by the boards and windows there are, and are not memos.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from typing import Any, TypeVar

_CLEARERS: dict[str, list[Callable[[], None]]] = {}  # the registry itself: never cleared
F = TypeVar("F", bound=Callable[..., Any])


def table(name: str, on_clear: Callable[[dict], None] | None = None) -> dict:
    """A new memo dict registered as ``name``; ``on_clear`` runs on its contents before it is
    emptied (to close what it holds)."""
    memo: dict = {}

    def forget() -> None:
        if on_clear is not None:
            on_clear(memo)
        memo.clear()

    _CLEARERS.setdefault(name, []).append(forget)  # a module imported twice (doctest) registers twice
    return memo


def function(name: str) -> Callable[[F], F]:
    """A decorator: the function memoised (``functools.cache``) and registered as ``name``."""
    def wrap(fn: F) -> F:
        cached = cache(fn)
        _CLEARERS.setdefault(name, []).append(cached.cache_clear)
        return cached  # type: ignore[return-value]

    return wrap


def clear() -> None:
    """Empty every memo of this process."""
    for forgets in list(_CLEARERS.values()):
        for forget in forgets:
            forget()


def names() -> list[str]:
    """The names of the memos registered so far (a module's memos register when it is imported)."""
    return sorted(_CLEARERS)


__all__ = ["clear", "function", "names", "table"]
