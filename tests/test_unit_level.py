"""``SYMDYN_UNIT_LEVEL`` (symdyn/runtime/flags.py ``unit_flags``): one optimisation level for
every unit of generated C built with the default flags (and ``SYMDYN_PINOCCHIO_LEVEL``, the
C++ timer's).  The suite sets it to -O0
(tests/conftest.py) to compile its large modules in a tenth of the CPU; this file checks
that the level computes the users' values bit for bit, on scara (a prismatic joint,
Coulomb friction's sign, the derivatives, the blocked kernels' polynomial sin/cos) loaded
both ways, and checks the module built with the users' default flags (the variable unset).

``python tests/test_unit_level.py FOLDER...`` compares other emitted folders (without free
parameters) the same way (done for Solo12's shared contact module, two_legs', puma560, the
Panda, the UR5 and crazyflie_x: every value of every function identical, single calls and
blocked batches)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

import symdyn
from helpers import GENERATED, derived
from symdyn.checks import backend_checks
from symdyn.errors import SymdynError
from symdyn.runtime.compiler import cache_entry, find_compiler
from symdyn.runtime.flags import (LEVEL_VARIABLE, STRAIGHT_LINE_LEVEL, runtime_flags,
                                  unit_flags)


def _levels(flags) -> list:
    return [flag for flag in flags if flag.startswith("-O")]


def test_the_variable_sets_the_level_of_every_default_unit(monkeypatch):
    flags = runtime_flags()
    monkeypatch.delenv(LEVEL_VARIABLE, raising=False)
    assert _levels(unit_flags(flags, True, True)) == ["-O3"]
    assert _levels(unit_flags(flags, False, True)) == [STRAIGHT_LINE_LEVEL]
    monkeypatch.setenv(LEVEL_VARIABLE, "-O0")
    for vectorised in (True, False):
        chosen = unit_flags(flags, vectorised, True)
        assert _levels(chosen) == ["-O0"]
        assert [flag for flag in chosen if not flag.startswith("-O")] == [
            flag for flag in unit_flags(flags, vectorised, True) if not flag.startswith("-O")]
        assert unit_flags(("-O2", "-std=c99"), vectorised, False) == ("-O2", "-std=c99")
    # the level is in the compile cache's key: no -O0 object is taken for a default one
    source = GENERATED / "scara" / "scara_core.c"
    compiler = find_compiler()
    low = cache_entry(source, compiler, unit_flags(flags, False, True))
    monkeypatch.delenv(LEVEL_VARIABLE)
    assert cache_entry(source, compiler, unit_flags(flags, False, True)) != low
    monkeypatch.setenv(LEVEL_VARIABLE, "fast")
    with pytest.raises(SymdynError, match=LEVEL_VARIABLE):
        unit_flags(flags, False, True)


def test_the_cpp_timer_s_level(monkeypatch, tmp_path):
    """``SYMDYN_PINOCCHIO_LEVEL`` (symdyn.bench.pinocchio_timer): the C++ timer's flags at
    that level, a cache entry of each level, a bad value refused naming the variable."""
    from symdyn.bench import pinocchio_timer
    variable = pinocchio_timer.LEVEL_VARIABLE
    monkeypatch.delenv(variable, raising=False)
    users = pinocchio_timer.cpp_flags()
    assert _levels(users) == ["-O3"]
    monkeypatch.setenv(variable, "-O1")
    assert pinocchio_timer.cpp_flags() == tuple("-O1" if flag == "-O3" else flag
                                                for flag in users)
    if pinocchio_timer.unavailable_reason() is None:
        monkeypatch.setenv("SYMDYN_CACHE_DIR", str(tmp_path))
        low = pinocchio_timer._timer_executable(())
        monkeypatch.delenv(variable)
        assert pinocchio_timer._timer_executable(()) != low
    monkeypatch.setenv(variable, "-O9")
    with pytest.raises(SymdynError, match=variable):
        pinocchio_timer.cpp_flags()


def _inputs(manifest: dict, spec: dict, count: int, rng) -> list:
    arrays = []
    for size in spec["sizes"]:
        x = rng.uniform(-1.5, 1.5, (count, size))
        if manifest.get("base") == "floating" and size == manifest["nq"]:
            x[:, 3:7] /= np.linalg.norm(x[:, 3:7], axis=1, keepdims=True)
        arrays.append(x)
    return arrays


def _flat(value) -> np.ndarray:
    if isinstance(value, dict):
        return np.concatenate([_flat(value[key]) for key in sorted(value)])
    if isinstance(value, (tuple, list)):
        return np.concatenate([_flat(part) for part in value])
    return np.asarray(value, dtype=float).ravel()


def _methods(manifest: dict) -> dict:
    """``{function: (method, leading argument or None)}`` of every emitted function."""
    methods = {name: (name, None) for name in manifest["functions"]}
    for key, method in (("contact_sets", "contact_dynamics"),
                        ("impulse_sets", "impulse_dynamics"),
                        ("task_frames", "task_space_inertia")):
        for argument, function in (manifest.get(key) or {}).items():
            methods[function] = (method, argument)
    return methods


def compare(folder: Path, level: str, monkeypatch) -> int:
    """Load ``folder``'s C module with the default flags and at ``level``, call every
    function on one state and on a batch of 37 (the blocked kernels), and return the count
    of values compared; raises AssertionError at the first that differs in a bit."""
    manifest = json.loads((folder / "manifest.json").read_text())
    monkeypatch.delenv(LEVEL_VARIABLE, raising=False)
    default = symdyn.runtime.load(folder, backend="c")
    monkeypatch.setenv(LEVEL_VARIABLE, level)
    low = symdyn.runtime.load(folder, backend="c")
    rng = np.random.default_rng(7)
    compared = 0
    for function, (method, leading) in _methods(manifest).items():
        if not hasattr(default, method):
            continue
        many = _inputs(manifest, manifest["functions"][function], 37, rng)
        for arrays in ([x[0] for x in many], many):
            arguments = arrays if leading is None else [leading, *arrays]
            ours = _flat(getattr(default, method)(*arguments))
            theirs = _flat(getattr(low, method)(*arguments))
            assert ours.tobytes() == theirs.tobytes(), (folder.name, function)
            compared += ours.size
    return compared


def test_the_suite_s_level_computes_the_users_bits_and_the_users_build_passes(monkeypatch):
    assert compare(GENERATED / "scara", "-O0", monkeypatch) > 1000
    monkeypatch.delenv(LEVEL_VARIABLE, raising=False)
    users = symdyn.runtime.load(GENERATED / "scara", backend="c")     # the users' flags
    failed = [check.line() for check in backend_checks(derived("scara"), users, count=6,
                                                       seed=3) if not check.passed]
    assert not failed, "\n".join(failed)


if __name__ == "__main__":
    from _pytest.monkeypatch import MonkeyPatch
    patch = MonkeyPatch()
    for name in sys.argv[1:]:
        print(f"{name}: {compare(Path(name), '-O0', patch)} values identical at -O0")
    patch.undo()
