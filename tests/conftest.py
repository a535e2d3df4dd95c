import os
import sys
import tempfile
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

# Compiled libraries of the tests go to a cache of their own, not the user's: by default a
# persistent one (``$XDG_CACHE_HOME/symdyn-tests``), so that a second run on the same
# machine compiles nothing again.  The cache is keyed by source, compiler, flags and CPU and
# heals damaged entries, so what an earlier run left there is reused only where it is the
# same build; tests of the cache itself use folders of their own.  SYMDYN_TEST_FRESH_CACHE=1
# gives each run an empty one (a cold run, as on a new machine), numba's on-disk cache
# included: numba keeps it in ``__pycache__`` beside each module (``generated/*/`` and
# ``symdyn/numeric/`` of the checkout), which an earlier run left warm, so a fresh run
# points ``NUMBA_CACHE_DIR`` into its empty folder too.  The xdist workers inherit both
# from the main process (``setdefault``: one folder for the whole run).
def _fresh() -> bool:
    return os.environ.get("SYMDYN_TEST_FRESH_CACHE", "").strip() not in ("", "0")


def _test_cache() -> str:
    if _fresh():
        return tempfile.mkdtemp(prefix="symdyn-test-cache-")
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    folder = base / "symdyn-tests"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return tempfile.mkdtemp(prefix="symdyn-test-cache-")
    return str(folder)


os.environ.setdefault("SYMDYN_CACHE_DIR", _test_cache())
if _fresh():
    os.environ.setdefault("NUMBA_CACHE_DIR",
                          str(Path(os.environ["SYMDYN_CACHE_DIR"]) / "numba-modules"))
# The suite's Pinocchio C++ timer runs the wheel's compiled instantiations of every
# algorithm (SYMDYN_PINOCCHIO_INSTANTIATIONS=wheel: symdyn.bench.pinocchio_timer
# .instantiation_defines): a real timer of the same source, built in some 50 CPU s instead
# of 130 on a cold cache; the suite asserts no times.  ``symdyn bench`` keeps the default.
os.environ.setdefault("SYMDYN_PINOCCHIO_INSTANTIATIONS", "wheel")
# The generated C of the suite is compiled at -O0 (SYMDYN_UNIT_LEVEL, symdyn.runtime.flags
# .unit_flags): the same values bit for bit as the users' -O2/-O3 (the flags allow no
# reassociation or contraction; test_unit_level.py compares a module built both ways and
# checks it with the users' flags), at a fraction of the compile: Solo12's module 49 -> 5
# CPU s, two_legs' 14 -> 2.  The level is in the compile cache's key.  The suite calls each
# module on a few hundred states, where the slower code costs nothing that shows.
os.environ.setdefault("SYMDYN_UNIT_LEVEL", "-O0")
# The Pinocchio C++ timer at -O1 (SYMDYN_PINOCCHIO_LEVEL): with the wheel's instantiations
# the timed algorithms are the wheel's compiled code at any level; 39 -> 29 CPU s to build.
os.environ.setdefault("SYMDYN_PINOCCHIO_LEVEL", "-O1")
# One OpenBLAS thread per process: the suite runs one worker per core (``-n auto``), and
# OpenBLAS's own threads, spinning while they wait for work, then oversubscribe the cores
# (test_identification's excitation, eigenvalues of small stacked Gram matrices: 100 -> 29
# CPU s, 125 -> 30 s of wall, cold, on the 2 loaded cores of 2026-12-24).  Set before
# NumPy is first imported; the xdist workers inherit it.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


#: The files that take longest on a cold cache, longest first (CPU seconds of a cold run,
#: 2026-12: the Pinocchio C++ timer's build 147, URDF readers with their derivations and
#: compiles 115, every bundled module compiled 95, identification 91, the URDF regression
#: suite 61, derivations 55, LaTeX 48, simulation 39, the compile cache's fuzzing 37,
#: programs 33; the rest below 25 each).  test_benchmark.py builds the one C++ timer of
#: chains and trees (``symdyn/bench/timers/pinocchio_tree_timer.cpp``: 192 CPU s measured
#: alone under load, nearly all of it reading the headers; the chain's own timer, 133 CPU s
#: more, is gone), which test_tree_runtime.py and test_urdf.py then find in the shared
#: cache; the rest of its quick bench is 40 CPU s.  ``make test`` runs the suite on every
#: core with each file whole on one worker (``-n auto --dist loadfile
#: --no-loadscope-reorder``), and a long file started last would leave the other workers
#: idle at the end.
#: test_urdf.py (its bench test) and test_tree_runtime.py need the C++ timer that
#: test_benchmark.py builds first (~220 s on one core): they come after two heavy files that
#: do not, so that the other worker does not wait on the build's lock (a cold run of
#: 2026-12-24 had test_urdf.py's bench test wait 150 s).  None of the suite's benches times
#: a contact set, so on a cold cache the timer is built without the contact algorithms
#: (``build_timer(contacts=False)``: test_benchmark.py 280 -> 189 CPU s side by side).
HEAVY_FIRST = ("test_benchmark.py", "test_quadruped_contacts.py", "test_backends.py",
               "test_urdf.py", "test_identification.py", "test_tree_impulse_task_space.py",
               "test_urdf_regression.py", "test_derivations.py",
               "test_latex.py", "test_simulation.py", "test_fuzz_folders.py",
               "test_programs.py", "test_tree_emitted_cases.py",
               "test_tree_derivatives_emitted.py")


def pytest_collection_modifyitems(session, config, items):
    """The files of :data:`HEAVY_FIRST` first, in that order; the others after them as
    collected (a stable sort: the tests of a file keep their order)."""
    rank = {name: index for index, name in enumerate(HEAVY_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))


def pytest_addoption(parser):
    parser.addoption("--update-generated", action="store_true", default=False,
                     help="rewrite generated/ instead of failing when it is out of date")


@pytest.fixture
def update_generated(request):
    return request.config.getoption("--update-generated")


@pytest.fixture(scope="session")
def random_modules():
    """A folder with the modules (C and numba) of helpers.EMITTED_RANDOM_ROBOTS, emitted
    once for every worker of the run (tree_helpers.shared_folder: test_backends and
    test_derivatives, on two workers, also share numba's on-disk cache of the modules)."""
    from helpers import EMITTED_RANDOM_ROBOTS, derived_random, random
    from tree_helpers import shared_folder

    import symdyn

    def build(folder):
        for spec in EMITTED_RANDOM_ROBOTS:
            symdyn.emit(derived_random(*spec), "all", folder)
    return shared_folder("random-modules", build,
                         tuple(repr(random(*spec)) for spec in EMITTED_RANDOM_ROBOTS))
