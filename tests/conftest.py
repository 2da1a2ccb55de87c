"""The test run's set-up: a private solver cache, and the tier's Hypothesis profile.

``python -m pytest -m "not slow"`` (the quick tier) runs the ``dev`` profile: property tests draw a
tenth of their examples. Any other run, the whole suite as CI runs it, the ``ci`` profile: all of
them. ``RBT_TEST_PROFILE=dev`` or ``ci`` overrides the choice (see ``tests/helpers.py``).
"""

import os

import pytest
from hypothesis import settings

from tests.helpers import PROFILE_VARIABLE

settings.register_profile("ci", max_examples=100, deadline=None)
settings.register_profile("dev", max_examples=10, deadline=None)


def pytest_configure(config):
    if os.environ.get(PROFILE_VARIABLE) not in ("dev", "ci"):
        quick = " ".join((config.getoption("markexpr", "") or "").split()) == "not slow"
        os.environ[PROFILE_VARIABLE] = "dev" if quick else "ci"  # workers inherit it
    settings.load_profile(os.environ[PROFILE_VARIABLE])


def pytest_report_header(config):
    return f"hypothesis profile: {os.environ[PROFILE_VARIABLE]} (set {PROFILE_VARIABLE}=dev|ci to choose)"


@pytest.fixture(autouse=True, scope="session")
def _private_cache(tmp_path_factory):
    """Solved tables go to a cache of this test run, never the user's: one for all the run's
    workers (pytest-xdist), which the cache's atomic writes make safe to share."""
    root = tmp_path_factory.getbasetemp()
    cache = (root.parent if os.environ.get("PYTEST_XDIST_WORKER") else root) / "rbt-cache"
    cache.mkdir(exist_ok=True)
    os.environ["RBT_CACHE_DIR"] = str(cache)
    yield
