"""The optional dependencies: which extra brings each one, and one clear error where it is missing.

The base install is pettingzoo, gymnasium, numpy and rich. Everything else comes with an extra
(``pip install -e ".[rl]"``) and is imported where it is used, never when a module loads; a
module that is wholly about an extra (the OpenSpiel game, the server's app) calls
:func:`require` at its top, so importing it without the extra is one :class:`MissingExtra` that
names the extra.

    >>> require("numpy", "base", "the engines").__name__
    'numpy'
    >>> require("no_such_module", "rl", "the ppo bot")
    Traceback (most recent call last):
    ...
    rbt_arena.extras.MissingExtra: the ppo bot needs the extra 'rl' (no_such_module is not installed): ...
"""

from __future__ import annotations

import importlib
import importlib.util
from types import ModuleType

from rbt_arena.errors import RBTError

EXTRAS: dict[str, tuple[str, ...]] = {
    "plots": ("matplotlib",),
    "equilibrium": ("scipy",),
    "numba": ("numba",),
    "rl": ("torch", "stable_baselines3", "sb3_contrib"),
    "openspiel": ("pyspiel",),
    "ray": ("ray",),
    "server": ("starlette", "uvicorn", "websockets"),
}
"""Each extra of ``pyproject.toml`` that code imports, and the modules it brings."""


class MissingExtra(RBTError, ImportError):
    """An optional dependency is not installed; the message names the extra that brings it.

    It is an ``ImportError`` too, so ``pytest.importorskip`` and code that catches a failed
    import keep working, and an :class:`~rbt_arena.errors.RBTError`, so ``rbt`` prints it as one line."""


def install(extra: str) -> str:
    """The command that installs ``extra``."""
    return f'pip install -e ".[{extra}]"'


def installed(extra: str) -> bool:
    """Whether every module of ``extra`` can be imported (found, without importing it)."""
    return all(importlib.util.find_spec(m) is not None for m in EXTRAS[extra])


def require(module: str, extra: str, what: str) -> ModuleType:
    """Import ``module``, or raise :class:`MissingExtra` saying that ``what`` needs ``extra``."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise missing(extra, what, exc) from None


def missing(extra: str, what: str, exc: ImportError) -> ImportError:
    """The error to raise for ``exc``, a failed import of one of ``extra``'s modules: a
    :class:`MissingExtra` if the module is not installed, else ``exc`` itself (an installed
    module that fails to import is not a missing extra). A module wholly about an extra guards
    its imports with it::

        try:
            import pyspiel
        except ImportError as exc:
            raise missing("openspiel", "the OpenSpiel game", exc) from None
    """
    top = (exc.name or "").split(".")[0]
    if top and importlib.util.find_spec(top) is not None:
        return exc
    return MissingExtra(f"{what} needs the extra {extra!r} ({exc.name or 'a module'} is not installed): "
                        f"{install(extra)}")


__all__ = ["EXTRAS", "MissingExtra", "install", "installed", "missing", "require"]
