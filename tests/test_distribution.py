"""The package as it is distributed: ``python -m build`` makes a wheel that carries what the code
reads (the shipped models and strategies, ``py.typed``), with the metadata PyPI shows, and an
sdist that holds what a packager needs to run the tests. (.ci/run installs that wheel in a fresh
virtualenv and runs the quick tier against it from outside the repository.)"""

from __future__ import annotations

import email
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

import pytest

from tests.helpers import ROOT, SOURCES

pytest.importorskip("build", reason="the build frontend is not installed (the test extra has it)")
pytestmark = [pytest.mark.slow,  # a build takes 10-20 s
              pytest.mark.xdist_group("build"),  # one build at a time: it writes the egg-info beside the sources
              pytest.mark.skipif(not SOURCES, reason="builds from the repository's sources")]


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> tuple[Path, Path]:
    out = tmp_path_factory.mktemp("dist")
    proc = subprocess.run([sys.executable, "-m", "build", "--outdir", str(out), str(ROOT)], capture_output=True,
                          text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    wheels, sdists = list(out.glob("*.whl")), list(out.glob("*.tar.gz"))
    assert len(wheels) == len(sdists) == 1
    return wheels[0], sdists[0]


def test_the_wheel_carries_what_the_code_reads(built):
    names = set(zipfile.ZipFile(built[0]).namelist())
    shipped = [p.relative_to(ROOT).as_posix() for folder in ("rbt_arena/models", "rbt_arena/equilibrium/solved")
               for p in (ROOT / folder).iterdir() if p.suffix in (".npz", ".zip")]
    assert len(shipped) >= 18
    for name in [*shipped, "rbt_arena/py.typed", "bots/py.typed", "tournaments/py.typed",
                 "tournaments/cli/__main__.py"]:
        assert name in names, name
    assert not any(n.startswith(("tests/", "docs/", "examples/")) for n in names)


def test_the_wheel_s_metadata_is_what_pypi_shows(built):
    with zipfile.ZipFile(built[0]) as wheel:
        meta_name = next(n for n in wheel.namelist() if n.endswith(".dist-info/METADATA"))
        meta = email.message_from_bytes(wheel.read(meta_name))
        entry_points = wheel.read(meta_name.replace("METADATA", "entry_points.txt")).decode()
    assert meta["Name"] == "rbt-arena" and meta["License-Expression"] == "MIT"
    assert "Typing :: Typed" in meta.get_all("Classifier") and "PettingZoo" in meta["Keywords"]
    assert {u.split(",")[0] for u in meta.get_all("Project-URL")} == {"Documentation", "Changelog", "Source"}
    assert meta.get_payload().startswith("# RBT Arena")  # the README, as the project's page
    assert "rbt = tournaments.cli:main" in entry_points


def test_the_sdist_holds_the_tests_and_what_they_read(built):
    with tarfile.open(built[1]) as sdist:
        names = {n.split("/", 1)[1] for n in sdist.getnames() if "/" in n}
    for name in ("LICENSE", "README.md", "pyproject.toml", "tests/conftest.py", "tests/helpers.py",
                 "tests/test_env.py", "docs/rules.md", "configs/paper-bots.toml", "examples/train_q.py",
                 "rbt_arena/models/q_3x3_k3.npz", "mkdocs.yml"):
        assert name in names, name
