"""Failures of emission and loading: one clear error each, and no half-written files."""
import os
import shutil
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import symdyn
from helpers import derived
from symdyn.errors import CompilationError, InputShapeError, SymdynError

ROOT = Path(__file__).resolve().parent.parent


def copy_module(tmp_path, name="scara"):
    target = tmp_path / name
    shutil.copytree(ROOT / "generated" / name, target,
                    ignore=shutil.ignore_patterns("__pycache__"))
    return target


def rehash(folder):
    """Make the manifest list the files as they are now (a deliberate edit)."""
    import hashlib, json
    manifest = json.loads((folder / "manifest.json").read_text())
    for name in manifest["files"]:
        if (folder / name).exists():
            manifest["files"][name] = hashlib.sha256((folder / name).read_bytes()).hexdigest()
    (folder / "manifest.json").write_text(json.dumps(manifest))


def test_compiler_error_is_shown_in_full(tmp_path):
    """A core unit that does not compile: the compiler's output in full, nothing left in
    the cache (no other unit is started)."""
    folder = copy_module(tmp_path)
    source = folder / "scara_core.c"
    source.write_text(source.read_text() + "\nthis is not C;\n")
    rehash(folder)
    cache = tmp_path / "cache"
    with pytest.raises(CompilationError) as caught:
        symdyn.runtime.load(folder, backend="c", cache_dir=cache)
    message = str(caught.value)
    assert "C compilation failed" in message and "scara_core.c" in message
    assert "error" in message.lower() and "this is not C" in message
    leftovers = [p for p in cache.rglob("*") if p.is_file()]
    assert leftovers == []


def test_a_unit_that_does_not_compile_fails_where_it_is_first_used(tmp_path):
    """The derivatives' unit broken: loading and the core's functions work; dtau raises
    the compiler's error, and so does waiting for the whole module."""
    folder = copy_module(tmp_path)
    source = folder / "scara_derivatives.c"
    source.write_text(source.read_text() + "\nthis is not C;\n")
    rehash(folder)
    dynamics = symdyn.runtime.load(folder, backend="c", cache_dir=tmp_path / "cache")
    q = np.zeros(dynamics.n)
    assert np.isfinite(dynamics.tau(q, q, q)).all()
    with pytest.raises(CompilationError, match="scara_derivatives.c"):
        dynamics.dtau(q, q, q)
    with pytest.raises(CompilationError, match="this is not C"):
        dynamics.wait_compiled()


def test_missing_compiler(tmp_path):
    folder = copy_module(tmp_path)
    with pytest.raises(CompilationError, match="no C compiler found"):
        symdyn.runtime.load(folder, backend="c", compiler="no-such-compiler-xyz",
                            cache_dir=tmp_path / "cache")


def test_missing_compiler_from_the_cli(tmp_path):
    folder = copy_module(tmp_path)
    script = textwrap.dedent(f"""
        import symdyn, sys
        try:
            symdyn.runtime.load({str(folder)!r}, backend="c")
        except symdyn.CompilationError as error:
            print(error); sys.exit(3)
    """)
    environment = dict(os.environ, CC="no-such-compiler-xyz",
                       SYMDYN_CACHE_DIR=str(tmp_path / "cache"))
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                            env=environment, timeout=120)
    assert result.returncode == 3 and "no C compiler found" in result.stdout


UNITS = ("core", "core_blocked", "derivatives", "derivatives_blocked")


def test_cache_is_reused(tmp_path):
    """One library per translation unit; loading again compiles nothing; other flags
    compile each unit again; a unit edited alone is the only one compiled again."""
    folder = copy_module(tmp_path)
    cache = tmp_path / "cache"
    symdyn.runtime.load(folder, backend="c", cache_dir=cache).wait_compiled()
    libraries = sorted(cache.rglob("*.so"))      # the robot's units and symdyn_native
    assert len(libraries) in (4, 5)
    assert all(len(list(cache.rglob(f"libscara_{unit}.so"))) == 1 for unit in UNITS)
    stamps = [library.stat().st_mtime_ns for library in libraries]
    symdyn.runtime.load(folder, backend="c", cache_dir=cache).wait_compiled()
    assert sorted(cache.rglob("*.so")) == libraries
    assert [library.stat().st_mtime_ns for library in libraries] == stamps
    # one unit changed (a deliberate edit): that unit alone is compiled again
    source = folder / "scara_derivatives.c"
    source.write_text(source.read_text() + "\n/* edited */\n")
    rehash(folder)
    dynamics = symdyn.runtime.load(folder, backend="c", cache_dir=cache)
    dynamics.wait_compiled()
    added = sorted(set(cache.rglob("*.so")) - set(libraries))
    assert [library.name for library in added] == ["libscara_derivatives.so"]
    assert [library.stat().st_mtime_ns for library in libraries] == stamps
    q = np.full(3, 0.3)
    assert np.isfinite(dynamics.dtau(q, q, q)[0]).all()
    # different flags -> a different library of each unit
    symdyn.runtime.load(folder, backend="c", cache_dir=cache,
                        flags=("-O2", "-std=c99", "-fPIC", "-shared")).wait_compiled()
    assert len(list(cache.rglob("libscara_core.so"))) == 2
    assert len(list(cache.rglob("libscara_core_blocked.so"))) == 2


def test_two_processes_loading_at_once(tmp_path):
    """Three processes load one module into one empty cache at the same moment (each
    imports symdyn, says it is ready, and starts loading when all are): one library of
    each unit ends in the cache, and all compute the same value."""
    folder = copy_module(tmp_path, "scara")
    cache = tmp_path / "cache"
    start = tmp_path / "start"
    script = textwrap.dedent(f"""
        import pathlib, sys, time
        import numpy as np, symdyn
        pathlib.Path({str(tmp_path)!r}, "ready-" + sys.argv[1]).touch()
        while not pathlib.Path({str(start)!r}).exists():
            time.sleep(0.01)
        dynamics = symdyn.runtime.load({str(folder)!r}, backend="c", cache_dir={str(cache)!r})
        print(dynamics.g(np.zeros(3))[2])
    """)
    processes = [subprocess.Popen([sys.executable, "-c", script, str(index)],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                 for index in range(3)]
    for _ in range(60000):
        if len(list(tmp_path.glob("ready-*"))) == 3 or any(p.poll() is not None
                                                           for p in processes):
            break
        time.sleep(0.01)
    start.touch()
    outputs = [p.communicate(timeout=600) for p in processes]
    assert all(p.returncode == 0 for p in processes), outputs
    values = {float(out.strip()) for out, _ in outputs}
    assert len(values) == 1 and values != {0.0}
    assert len(list(cache.rglob("libscara_core.so"))) == 1
    for unit in UNITS:          # the others, compiled in the background, at most once each
        assert len(list(cache.rglob(f"libscara_{unit}.so"))) <= 1
    assert len(list(cache.rglob("*.so"))) <= 5         # and symdyn_native, once
    assert not [p for p in cache.rglob("*.tmp")]


@pytest.mark.parametrize("backend", ["c", "numba"])
def test_wrong_shapes_and_dtypes(backend):
    dynamics = symdyn.runtime.load(ROOT / "generated" / "scara", backend=backend)
    with pytest.raises(InputShapeError, match=r"shape \(3,\) or \(N, 3\)"):
        dynamics.M(np.zeros(4))
    with pytest.raises(InputShapeError, match="float64"):
        dynamics.M(np.zeros(3, dtype=np.float32))
    with pytest.raises(InputShapeError, match="batch"):
        dynamics.C(np.zeros((4, 3)), np.zeros((5, 3)))
    with pytest.raises(InputShapeError):
        dynamics.tau(np.zeros((2, 2, 3)), np.zeros((2, 2, 3)), np.zeros((2, 2, 3)))
    with pytest.raises(InputShapeError, match="no free parameters"):
        dynamics.g(np.zeros(3), params=[1.0])
    assert dynamics.M([0.0, 0.1, 0.2]).shape == (3, 3)      # lists are accepted


def test_fd_reports_a_singular_mass_matrix(tmp_path):
    """A massless, inertia-free robot has M = 0: fd must say so, not return garbage."""
    from dataclasses import replace
    import sympy
    robot = symdyn.load_robot("scara")
    empty = replace(robot, name="emptyarm", links=tuple(
        replace(link, mass=sympy.Integer(0), inertia=(sympy.Integer(0),) * 6,
                motor_inertia=sympy.Integer(0)) for link in robot.links))
    symdyn.emit(symdyn.derive(empty), "all", tmp_path)
    for backend in ("c", "numba"):
        dynamics = symdyn.runtime.load(tmp_path / "emptyarm", backend=backend)
        with pytest.raises(SymdynError, match="not positive definite"):
            dynamics.fd(np.zeros(3), np.zeros(3), np.ones(3))


@pytest.mark.parametrize("backend, extension", [("c", True), ("c", False), ("numba", True),
                                                ("numba", False)])
def test_fd_at_a_state_that_is_not_finite_says_so(backend, extension):
    """fd at a NaN q used to say "the mass matrix is not positive definite": it names the
    input that is not finite now (single state and batch, fd and dfd, every path); a
    singular M at finite inputs keeps its own message (test above)."""
    dynamics = symdyn.runtime.load(ROOT / "generated" / "puma560", backend=backend,
                                   extension=extension)
    good = np.full(6, 0.2)
    for bad in (np.nan, np.inf):
        state = good.copy()
        state[2] = bad
        with pytest.raises(SymdynError, match=r"^fd: q is not finite \(NaN or infinite\)$"):
            dynamics.fd(state, good, good)
        with pytest.raises(SymdynError, match=r"^dfd: q is not finite"):
            dynamics.dfd(state, good, good)
        batch = np.tile(good, (20, 1))
        batch[[3, 11]] = state
        with pytest.raises(SymdynError, match=r"^fd: q is not finite \(NaN or infinite\) at "
                                              r"2 state\(s\)$"):
            dynamics.fd(batch, np.tile(good, (20, 1)), np.tile(good, (20, 1)))


def make_unwritable(folder: Path) -> bool:
    """Make ``folder`` unwritable even for root (immutable attribute), else by mode."""
    folder.chmod(0o555)
    if os.geteuid() == 0 and shutil.which("chattr"):
        subprocess.run(["chattr", "+i", str(folder)], capture_output=True)
    probe = folder / ".probe"
    try:
        probe.write_text("x")
    except OSError:
        return True
    probe.unlink()
    return False


def restore(folder: Path):
    if shutil.which("chattr"):
        subprocess.run(["chattr", "-i", str(folder)], capture_output=True)
    folder.chmod(0o755)


@pytest.fixture
def read_only_folder(tmp_path):
    """An empty folder this user cannot write to (skipped where the file system cannot
    make one), made writable again afterwards."""
    folder = tmp_path / "readonly"
    folder.mkdir()
    if not make_unwritable(folder):
        restore(folder)
        pytest.skip("this file system cannot make a folder read-only for this user")
    yield folder
    restore(folder)


def test_read_only_output_folder(read_only_folder):
    with pytest.raises(SymdynError, match="cannot write"):
        symdyn.emit(derived("scara", "lagrange"), "all", read_only_folder)
    assert list(read_only_folder.iterdir()) == []


def test_read_only_output_from_the_cli(read_only_folder):
    from click.testing import CliRunner
    from symdyn.cli import main
    result = CliRunner().invoke(main, ["emit", "scara", "-o", str(read_only_folder)])
    assert result.exit_code == 1                  # output that cannot be written: 1
    assert "cannot write" in result.stderr and len(result.stderr.splitlines()) == 1
    assert list(read_only_folder.iterdir()) == []


def test_failed_emission_keeps_the_old_folder(tmp_path, monkeypatch):
    eom = derived("scara", "lagrange")
    symdyn.emit(eom, "all", tmp_path)
    before = {p.name: p.read_bytes() for p in (tmp_path / "scara").iterdir()}
    from pathlib import Path as PathClass
    original = PathClass.write_text

    def failing(self, *args, **kwargs):
        if self.name.endswith("_numba.py"):
            raise OSError(28, "No space left on device")
        return original(self, *args, **kwargs)

    monkeypatch.setattr(PathClass, "write_text", failing)
    with pytest.raises(SymdynError, match="No space left"):
        symdyn.emit(eom, "all", tmp_path)
    monkeypatch.undo()
    after = {p.name: p.read_bytes() for p in (tmp_path / "scara").iterdir()}
    assert after == before
    assert [p.name for p in tmp_path.iterdir()] == ["scara"]


def test_the_same_numba_module_from_a_second_folder_after_the_first_is_gone(tmp_path):
    """A module of the same content imported before from another folder is that module, its
    file gone (symdyn bench emits into a temporary folder each run): loading and
    import_numba_module use the file that was verified, not the module's __file__."""
    first = copy_module(tmp_path / "first")
    symdyn.runtime.load(first, backend="numba").g(np.zeros(3))
    shutil.rmtree(first)
    second = copy_module(tmp_path / "second")
    dynamics = symdyn.runtime.load(second, backend="numba")
    np.testing.assert_array_equal(dynamics.g(np.full(3, 0.2)),
                                  symdyn.runtime.load(ROOT / "generated" / "scara",
                                                      backend="c").g(np.full(3, 0.2)))
    module = symdyn.runtime.import_numba_module(second)
    assert module.DOF == 3 and module.MANIFEST_DIGEST in (second / "scara_numba.py").read_text()
