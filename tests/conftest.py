"""Shared fixtures: every test session gets its own table cache, so tests never depend on (or
pollute) the user's ~/.cache/confgas."""

import pytest


@pytest.fixture(autouse=True, scope="session")
def _isolated_cache(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    mp.setenv("CONFGAS_CACHE_DIR", str(tmp_path_factory.mktemp("confgas-cache")))
    yield
    mp.undo()
