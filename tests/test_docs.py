"""Every example in the package docstrings runs and prints what it shows."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import bots
import rbt_arena
import tournaments

MODULES = sorted(f"{pkg.__name__}.{info.name}" for pkg in (rbt_arena, bots, tournaments)
                 for info in pkgutil.iter_modules(pkg.__path__) if info.name not in ("__main__", "probe"))


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # examples that write files write them here
    monkeypatch.setenv("RBT_CACHE_DIR", str(tmp_path / "cache"))
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
