import pytest


@pytest.fixture(autouse=True, scope="session")
def _private_cache(tmp_path_factory):
    """Solved tables go to a cache of this test run, never the user's: one for all the run's
    workers (pytest-xdist), which the cache's atomic writes make safe to share."""
    import os

    root = tmp_path_factory.getbasetemp()
    cache = (root.parent if os.environ.get("PYTEST_XDIST_WORKER") else root) / "rbt-cache"
    cache.mkdir(exist_ok=True)
    os.environ["RBT_CACHE_DIR"] = str(cache)
    yield
