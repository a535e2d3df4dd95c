import os
import sys
import tempfile
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

# Compiled libraries of this test session go to a private cache, not the user's.
os.environ.setdefault("SYMDYN_CACHE_DIR", tempfile.mkdtemp(prefix="symdyn-test-cache-"))


def pytest_addoption(parser):
    parser.addoption("--update-generated", action="store_true", default=False,
                     help="rewrite generated/ instead of failing when it is out of date")


@pytest.fixture
def update_generated(request):
    return request.config.getoption("--update-generated")


@pytest.fixture(scope="session")
def random_modules(tmp_path_factory):
    """A folder with the modules (C and numba) of helpers.EMITTED_RANDOM_ROBOTS, emitted
    once per session."""
    from helpers import EMITTED_RANDOM_ROBOTS, derived_random

    import symdyn
    folder = tmp_path_factory.mktemp("random-modules")
    for spec in EMITTED_RANDOM_ROBOTS:
        symdyn.emit(derived_random(*spec), "all", folder)
    return folder
