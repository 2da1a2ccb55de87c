"""The README's install: what a command loads when it starts, and every module without the extras.

These run in a fresh interpreter, where the optional dependencies can be made absent whatever this
environment has installed, so they check the README's install in every environment."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from rbt_arena.extras import EXTRAS
from tests.helpers import ROOT

HEAVY = ("numba", "scipy", "matplotlib", "gymnasium", "pettingzoo", "torch", "ray", "pyspiel", "starlette",
         "uvicorn", "websockets")
"""What a command's start must not load: the extras, and the env's libraries (loaded with an env)."""

GUARDED = {
    "bots.vector_sb3": "rl",
    "rbt_arena.integrations.openspiel": "openspiel",
    "tournaments.server.app": "server",
}
"""The modules wholly about an extra: without it, importing one is a MissingExtra naming it."""


def _loaded_after(code: str) -> list[str]:
    probe = f"{code}\nimport sys, json\nprint(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}})))"
    out = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.splitlines()[-1])


@pytest.mark.parametrize("code", [
    "import tournaments.cli; tournaments.cli.build_parser()",  # what rbt --version and --help load
    "import rbt_arena, bots, tournaments",
    "import bots.loading, bots.base, tournaments.config",
])
def test_the_command_line_starts_without_numba_the_env_or_any_extra(code):
    assert [m for m in _loaded_after(code) if m in HEAVY] == []


def test_the_env_loads_pettingzoo_and_gymnasium_when_it_is_made():
    loaded = _loaded_after("import rbt_arena; rbt_arena.env()")
    assert "pettingzoo" in loaded and "gymnasium" in loaded and "numba" not in loaded


def test_numba_loads_with_the_first_kernel_and_the_kernels_still_agree():
    from rbt_arena import jit

    if not jit.AVAILABLE:
        pytest.skip("needs the extra 'numba' (pip install -e \".[numba]\")")
    code = """
import sys
from rbt_arena.rules import batch_kernels
before = 'numba' in sys.modules or batch_kernels.loaded()  # the module is loaded, no kernel has run
import numpy as np
from rbt_arena.rules.streams import uniform_at
keys, index = np.arange(5, dtype=np.uint64), np.arange(5, dtype=np.int64)
same = bool((batch_kernels.uniforms_at(keys, index) == uniform_at(keys, index)).all())
print(before, 'numba' in sys.modules, same, len(batch_kernels.uniforms_at.signatures))
"""
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "True", "True", "1"]


BLOCKED = """
import sys
for name in {names!r}:
    sys.modules[name] = None  # as if not installed: an import fails, find_spec finds nothing
import importlib, json
from rbt_arena.extras import MissingExtra
sys.path.insert(0, {root!r})
from tests.helpers import our_module_names
failed = {{}}
for name in our_module_names():
    try:
        importlib.import_module(name)
    except MissingExtra as exc:
        failed[name] = "MissingExtra: " + str(exc)
    except Exception as exc:
        failed[name] = type(exc).__name__ + ": " + str(exc)
print(json.dumps(failed))
"""


def test_every_module_imports_without_the_extras_but_those_wholly_about_one_which_name_it():
    names = sorted({m for modules in EXTRAS.values() for m in modules})
    out = subprocess.run([sys.executable, "-c", BLOCKED.format(names=names, root=str(ROOT))], cwd=ROOT,
                         capture_output=True, text=True, check=True)
    failed = json.loads(out.stdout.splitlines()[-1])
    assert sorted(failed) == sorted(GUARDED)
    for name, extra in GUARDED.items():
        assert failed[name].startswith("MissingExtra: ") and f"needs the extra {extra!r}" in failed[name]
        assert f'pip install -e ".[{extra}]"' in failed[name]
