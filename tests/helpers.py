"""Shared, cached derivations for the test suite (derive each robot once per session)."""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

import symdyn
from symdyn.io import bundled_robot_names
from symdyn.model.random_robots import random_robot

# (seed, dof, convention): mixed revolute/prismatic joints, products of inertia, offsets.
RANDOM_ROBOTS = [(11, 3, "standard"), (12, 3, "modified"), (13, 4, "standard"),
                 (14, 4, "modified"), (15, 2, "standard"), (16, 2, "modified")]
#: The random robots whose modules are emitted (both backends) once per session, in the
#: folder of conftest's ``random_modules`` fixture (test_backends, test_derivatives).
EMITTED_RANDOM_ROBOTS = [(38, 3, "standard"), (32, 3, "modified"), (33, 4, "modified")]
GENERATED = Path(__file__).resolve().parent.parent / "generated"


def over_a_caller_never_called(kind, name: str, n: int):
    """The ``kind`` (a Dynamics class) of bundled ``generated/<name>``'s manifest over a
    caller that is never called (no compile)."""
    import json

    from symdyn.runtime.caller import Caller
    manifest = json.loads((GENERATED / name / "manifest.json").read_text())
    return kind(name, n, manifest["parameters"], manifest["functions"], "c", Caller())


@lru_cache(maxsize=None)
def robot(name: str):
    return symdyn.load_robot(name)


@lru_cache(maxsize=None)
def random(seed: int, dof: int, convention: str):
    return random_robot(seed, dof, convention, prismatic_probability=0.4)


@lru_cache(maxsize=None)
def derived(name: str, method: str = "lagrange"):
    return symdyn.derive(robot(name), method)


@lru_cache(maxsize=None)
def derived_random(seed: int, dof: int, convention: str, method: str = "lagrange"):
    return symdyn.derive(random(seed, dof, convention), method)


#: The bundled robots of each kind (from the one list, symdyn.io.bundled_robot_names).
BUNDLED = bundled_robot_names()
BUNDLED_MANIPULATORS = [name for name in BUNDLED if robot(name).kind == "manipulator"]
BUNDLED_QUADROTORS = [name for name in BUNDLED if robot(name).kind == "quadrotor"]


@lru_cache(maxsize=None)
def loaded(folder: Path, backend: str):
    """The module in ``folder`` loaded once per session (a loaded module is not changed by
    its calls): each numba module is compiled, and each C library built, once for all the
    tests that call it."""
    return symdyn.runtime.load(folder, backend=backend)


def generated(name: str, backend: str):
    """The committed module generated/<name>, loaded once per session (:func:`loaded`)."""
    return loaded(GENERATED / name, backend)


#: What the framework backends' tests (test_casadi_backend, test_jax_backend) emit:
#: scara (friction), planar2r (free parameters) and crazyflie_x (a quadrotor).
FRAMEWORK_ROBOTS = ("scara", "planar2r", "crazyflie_x")


def framework_modules(backend: str):
    """A module-scoped fixture: the folder of :data:`FRAMEWORK_ROBOTS` emitted for C and
    ``backend`` (the reference and the module under test side by side)."""
    @pytest.fixture(scope="module")
    def emitted(tmp_path_factory):
        folder = tmp_path_factory.mktemp(backend)
        for name in FRAMEWORK_ROBOTS:
            symdyn.emit(derived(name), ("c", backend), folder)
        return folder
    return emitted


def uniform_states(n: int, count: int, seed: int, bound: float = 1.5) -> list:
    """Three (count, n) arrays of uniform values in [-bound, bound] (q, dq, and ddq or
    tau), from ``seed``."""
    generator = np.random.default_rng(seed)
    return [generator.uniform(-bound, bound, (count, n)) for _ in range(3)]


@lru_cache(maxsize=None)
def rendered_jax_module(name: str):
    """``name``'s JAX module, emitted once per session into a temporary folder (rendering
    only: no C compile) and imported (test_jax_batch_layout, test_jax_helpers)."""
    import tempfile

    from symdyn.runtime.numba_module import import_module_file
    folder = Path(tempfile.mkdtemp(prefix="symdyn_jax_"))
    symdyn.emit(derived(name), ("jax",), folder)
    return import_module_file(next((folder / name).glob("*_jax.py")))
