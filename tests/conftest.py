import pytest


@pytest.fixture(autouse=True, scope="session")
def _private_cache(tmp_path_factory):
    """Solved tables go to a cache of this test session, never the user's."""
    import os

    os.environ["RBT_CACHE_DIR"] = str(tmp_path_factory.mktemp("rbt-cache"))
    yield
