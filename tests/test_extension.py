"""The compiled extension (symdyn_native): the plain functions of a loaded module are the
compiled functions themselves, give the bits the ctypes / numba-dispatcher path gives, take
out= and threads=, and hand anything unusual back to the Python path, whose errors they
keep.  Without Python's headers, loading falls back to ctypes after one line of notice."""
import inspect
import os
import subprocess
import sys
import textwrap
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

import symdyn
from symdyn.errors import InputShapeError

ROOT = Path(__file__).resolve().parent.parent
BACKENDS = ["c", "numba"]
DIRECT = ("M", "C", "g", "tau", "h", "fd", "fk", "friction")


@lru_cache(maxsize=None)
def loaded(name: str, backend: str, extension: bool = True):
    return symdyn.runtime.load(ROOT / "generated" / name, backend=backend, extension=extension)


def inputs_of(dynamics, function, rng, count=None):
    shape = (dynamics.n,) if count is None else (count, dynamics.n)
    names = [name for name, _ in dynamics.inputs(function)]
    arrays = [rng.uniform(-1, 1, shape) for _ in names]
    if function == "fd":                              # a torque that keeps M q'' sensible
        arrays[2] = dynamics.tau(*arrays)
    return arrays


@pytest.mark.parametrize("backend", BACKENDS)
def test_plain_functions_are_compiled_and_keep_their_signatures(backend):
    dynamics = loaded("puma560", backend)
    for function in DIRECT:
        method = getattr(dynamics, function)
        assert type(method).__name__ == "builtin_function_or_method", function
        parameters = list(inspect.signature(method).parameters)
        assert parameters == [*(name for name, _ in dynamics.inputs(function)), "params",
                              "out", "threads"]
    assert type(dynamics.V).__name__ == "method"          # V returns a float: Python


@pytest.mark.parametrize("backend", BACKENDS)
def test_same_bits_as_without_the_extension(backend):
    fast, plain = loaded("puma560", backend), loaded("puma560", backend, extension=False)
    assert type(plain.tau).__name__ == "method"
    rng = np.random.default_rng(31)
    for function in DIRECT:
        for count in (None, 1, 13):
            arrays = inputs_of(plain, function, rng, count)
            np.testing.assert_array_equal(getattr(fast, function)(*arrays),
                                          getattr(plain, function)(*arrays))


@pytest.mark.parametrize("backend", BACKENDS)
def test_derivatives_are_compiled_and_return_views_of_one_output(backend):
    """dtau and dfd return their parts (the manifest's ``outputs``) as views made in C: the
    same bits as the Python path, single and batched, on one and two threads."""
    fast, plain = loaded("puma560", backend), loaded("puma560", backend, extension=False)
    rng = np.random.default_rng(32)
    n = fast.n
    for function, count_of_parts in (("dtau", 2), ("dfd", 3)):
        method = getattr(fast, function)
        assert type(method).__name__ == "builtin_function_or_method", function
        assert list(inspect.signature(method).parameters) == [
            *(name for name, _ in fast.inputs(function)), "params", "threads"]
        for count in (None, 1, 13):
            arrays = inputs_of(plain, "fd" if function == "dfd" else function, rng, count)
            expected = getattr(plain, function)(*arrays)
            for threads in (None, 2):
                got = method(*arrays, threads=threads)
                assert isinstance(got, tuple) and len(got) == count_of_parts
                batch = () if count is None else (count,)
                for part, reference in zip(got, expected):
                    assert part.shape == batch + (n, n)
                    np.testing.assert_array_equal(part, reference)
                assert all(part.base is got[0].base for part in got)
        with pytest.raises(TypeError):
            method(*arrays, out=np.empty(3))             # no out=: the Python method's error
        with pytest.raises(InputShapeError):
            method(np.zeros(n + 1), np.zeros(n), np.zeros(n))


@pytest.mark.parametrize("backend", BACKENDS)
def test_out_and_threads(backend):
    dynamics = loaded("puma560", backend)
    rng = np.random.default_rng(32)
    q, dq, ddq = rng.uniform(-1, 1, (3, 2500, 6))
    expected = dynamics.tau(q, dq, ddq)
    out = np.empty((2500, 6))
    assert dynamics.tau(q, dq, ddq, out=out) is out
    np.testing.assert_array_equal(out, expected)
    np.testing.assert_array_equal(dynamics.tau(q, dq, ddq, threads=2), expected)
    np.testing.assert_array_equal(dynamics.tau(q, dq, ddq, None, out=None, threads=None),
                                  expected)
    single = np.empty(6)
    assert dynamics.tau(q[0], dq[0], ddq[0], out=single) is single
    np.testing.assert_array_equal(single, dynamics.tau(q[0], dq[0], ddq[0]))
    mass = np.empty((2500, 6, 6))
    assert dynamics.M(q, out=mass, threads=2) is mass
    # out overlapping an input: the result is still right (computed aside, then copied)
    overlapping = q.copy()
    assert dynamics.tau(overlapping, dq, ddq, out=overlapping) is overlapping
    np.testing.assert_array_equal(overlapping, expected)
    with pytest.raises(InputShapeError, match=r"out: .*\(2500, 6\)"):
        dynamics.tau(q, dq, ddq, out=np.empty((2500, 5)))
    with pytest.raises(InputShapeError, match="out"):
        dynamics.tau(q, dq, ddq, out=np.empty((2500, 6), dtype=np.float32))
    with pytest.raises(InputShapeError, match="out"):
        dynamics.tau(q, dq, ddq, out=np.empty((6, 2500)).T)
    for bad in (0, -1, 1.5, "2", True, 4097, 2**70):
        with pytest.raises(InputShapeError, match="threads"):
            dynamics.tau(q, dq, ddq, threads=bad)
        with pytest.raises(InputShapeError, match="threads"):
            dynamics.call("tau", q, dq, ddq, threads=bad)
        with pytest.raises(ValueError, match="threads"):     # InputShapeError is one
            dynamics.dtau(q, dq, ddq, threads=bad)


def test_the_extension_and_python_accept_the_same_thread_counts():
    from symdyn.runtime.extension import native_module
    from symdyn.runtime.threads import MAX_THREADS
    native = native_module()
    if native is None:
        pytest.skip("the extension cannot be built here")
    assert native.MAX_THREAD_REQUEST == MAX_THREADS


@pytest.mark.filterwarnings("ignore:the matrix subclass:PendingDeprecationWarning")
@pytest.mark.parametrize("backend, extension", [("c", True), ("c", False), ("numba", True),
                                                ("numba", False)])
def test_ndarray_subclasses_are_taken_as_their_data(tmp_path, backend, extension):
    """np.memmap and np.matrix used to be refused by the extension ("symdyn_native: M got
    arrays it cannot take") though the Python path took them: both take them now, as
    plain arrays of their data, and out= may be a memmap (written through)."""
    dynamics = loaded("scara", backend, extension)
    rng = np.random.default_rng(12)
    q, dq, ddq = rng.uniform(-1, 1, (3, 5, 3))
    mapped = np.memmap(tmp_path / "q.bin", dtype=np.float64, mode="w+", shape=(5, 3))
    mapped[...] = q
    expected = dynamics.tau(q, dq, ddq)
    np.testing.assert_array_equal(dynamics.tau(mapped, dq, ddq), expected)
    np.testing.assert_array_equal(dynamics.call("tau", mapped, dq, ddq), expected)
    np.testing.assert_array_equal(dynamics.M(mapped[0]), dynamics.M(q[0]))
    np.testing.assert_array_equal(dynamics.dtau(mapped, dq, ddq)[1],
                                  dynamics.dtau(q, dq, ddq)[1])
    matrix = np.matrix(q[0])                                   # (1, 3): a batch of one
    np.testing.assert_array_equal(dynamics.M(matrix), dynamics.M(q[:1]))
    assert type(dynamics.M(matrix)) is np.ndarray
    target = np.memmap(tmp_path / "out.bin", dtype=np.float64, mode="w+", shape=(5, 3))
    assert dynamics.tau(q, dq, ddq, out=target) is target
    np.testing.assert_array_equal(np.asarray(target), expected)


@pytest.mark.parametrize("backend", BACKENDS)
def test_anything_unusual_takes_the_python_path(backend):
    dynamics = loaded("scara", backend)
    reference = symdyn.rnea(symdyn.load_robot("scara"), [0.1, 0.2, 0.3], [0.0, 0.1, 0.0],
                            [0.2, 0.0, 0.1])
    np.testing.assert_allclose(dynamics.tau([0.1, 0.2, 0.3], (0.0, 0.1, 0.0),
                                            np.array([0.2, 0.0, 0.1])), reference,
                               rtol=1e-12)
    np.testing.assert_allclose(dynamics.tau(q=[0.1, 0.2, 0.3], dq=[0.0, 0.1, 0.0],
                                            ddq=[0.2, 0.0, 0.1]), reference, rtol=1e-12)
    strided = np.zeros((4, 6))[:, ::2]                        # not contiguous
    assert dynamics.M(strided).shape == (4, 3, 3)
    frozen = np.zeros(3)
    frozen.flags.writeable = False
    assert dynamics.g(frozen).shape == (3,)                  # read-only inputs are fine
    unaligned = np.ndarray((2, 3), dtype=np.float64, buffer=bytearray(56), offset=1)
    unaligned[...] = 0.25                     # as arrays received from another process can be
    assert not unaligned.flags.aligned
    np.testing.assert_array_equal(dynamics.g(unaligned), dynamics.g(np.full((2, 3), 0.25)))
    swapped = np.full(3, 0.25, dtype=">f8")
    np.testing.assert_array_equal(dynamics.g(swapped), dynamics.g(np.full(3, 0.25)))
    with pytest.raises(InputShapeError, match=r"shape \(3,\) or \(N, 3\)"):
        dynamics.M(np.zeros(4))
    with pytest.raises(InputShapeError, match="float64"):
        dynamics.M(np.zeros(3, dtype=np.float32))
    with pytest.raises(InputShapeError, match="batch"):
        dynamics.C(np.zeros((4, 3)), np.zeros((5, 3)))
    with pytest.raises(InputShapeError, match="no free parameters"):
        dynamics.g(np.zeros(3), params=[1.0])
    with pytest.raises(TypeError):
        dynamics.g(np.zeros(3), unknown=1)
    with pytest.raises(TypeError):
        dynamics.tau(np.zeros(3), np.zeros(3))


@pytest.mark.parametrize("backend", BACKENDS)
def test_free_parameters_positional_keyword_and_dict(backend):
    dynamics = loaded("planar2r", backend)
    values = dict(I1=0.1, I2=0.2, g=9.81, l1=1.0, l2=0.8, lc1=0.5, lc2=0.4, m1=1.5, m2=1.2)
    vector = np.array([values[p] for p in dynamics.param_names])
    q = np.array([0.3, 0.4])
    expected = dynamics.g(q, params=values)
    np.testing.assert_array_equal(dynamics.g(q, vector), expected)
    np.testing.assert_array_equal(dynamics.g(q, params=vector), expected)
    np.testing.assert_array_equal(dynamics.g(q, params=list(vector)), expected)
    with pytest.raises(InputShapeError, match="params"):
        dynamics.g(q)
    with pytest.raises(InputShapeError, match="params"):
        dynamics.g(q, params=vector[:3])


def run_python(script, tmp_path, **environment):
    env = dict(os.environ, SYMDYN_CACHE_DIR=str(tmp_path / "cache"), **environment)
    return subprocess.run([sys.executable, "-c", textwrap.dedent(script)], capture_output=True,
                          text=True, env=env, timeout=600, cwd=tmp_path)


def test_without_python_headers_it_falls_back_to_ctypes_with_a_notice(tmp_path):
    """As on a Debian system without python3-dev: sysconfig points at a folder with no
    Python.h; the module loads through ctypes and says so in one line, once."""
    script = f"""
        import sysconfig
        original = sysconfig.get_paths
        sysconfig.get_paths = lambda *a, **k: dict(original(*a, **k), include={str(tmp_path)!r})
        import numpy as np, symdyn
        for backend in ("c", "numba", "c"):
            dynamics = symdyn.runtime.load({str(ROOT / 'generated' / 'scara')!r},
                                           backend=backend)
            assert type(dynamics.tau).__name__ == "method", dynamics.tau
            print(dynamics.tau(np.zeros(3), np.zeros(3), np.ones(3))[0])
    """
    result = run_python(script, tmp_path)
    assert result.returncode == 0, result.stderr
    notices = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(notices) == 1, result.stderr
    assert "Python headers are missing" in notices[0] and "python3-dev" in notices[0]
    assert len(set(result.stdout.split())) == 1


def test_switched_off_by_the_environment(tmp_path):
    script = f"""
        import symdyn
        dynamics = symdyn.runtime.load({str(ROOT / 'generated' / 'scara')!r})
        print(type(dynamics.tau).__name__)
    """
    result = run_python(script, tmp_path, SYMDYN_NO_EXTENSION="1")
    assert result.returncode == 0 and result.stdout.strip() == "method", result.stderr
    assert not result.stderr.strip()


def test_a_broken_cached_extension_is_rebuilt(tmp_path):
    script = f"""
        import numpy as np, symdyn
        dynamics = symdyn.runtime.load({str(ROOT / 'generated' / 'scara')!r})
        print(type(dynamics.tau).__name__, dynamics.g(np.zeros(3))[2])
    """
    first = run_python(script, tmp_path)
    assert first.returncode == 0, first.stderr
    [library] = (tmp_path / "cache").rglob("libsymdyn_native.so")
    library.write_bytes(b"not a shared library")
    second = run_python(script, tmp_path)
    assert second.returncode == 0, second.stderr
    assert second.stdout == first.stdout and first.stdout.startswith("builtin")
    assert not second.stderr.strip(), second.stderr


def test_native_builds_carry_the_cpu_in_their_flags_and_so_in_the_cache_key():
    from symdyn.runtime.flags import cpu_identity, runtime_flags, with_cpu_key
    flags = runtime_flags()
    assert {"-fno-math-errno", "-fno-trapping-math", "-ffp-contract=off"} <= set(flags)
    assert "-ffast-math" not in flags
    if "-march=native" in flags:
        assert f"-DSYMDYN_CPU={cpu_identity()}" in flags
    assert with_cpu_key(("-O2", "-mcpu=native")) == ("-O2", "-mcpu=native",
                                                     f"-DSYMDYN_CPU={cpu_identity()}")
    assert with_cpu_key(("-O2", "-fPIC")) == ("-O2", "-fPIC")


@pytest.mark.parametrize("level", ["-O2", "-O3"])
@pytest.mark.parametrize("pairs", [4, 16])
def test_code_for_this_cpu_has_no_fused_multiply_adds(tmp_path, monkeypatch, pairs, level):
    """gcc 12 -march=native turns interleaved a*b - c / a*b + c into vfmaddsub despite
    -ffp-contract=off; the flags of a straight-line unit (-mno-fma where the compiler takes
    it, and with AVX-512F, whose FMA instructions -mno-fma leaves on, -mno-avx512vl
    -mprefer-vector-width=256) keep every product rounded on its own: 4 pairs (a ymm
    vfmaddsub with AVX-512VL) and 16 (a zmm one with AVX-512F alone); at the straight-line
    units' level and at -O3 (not at the suite's SYMDYN_UNIT_LEVEL, where -O0 vectorises
    nothing)."""
    from symdyn.runtime.flags import LEVEL_VARIABLE, at_level, runtime_flags, unit_flags
    monkeypatch.delenv(LEVEL_VARIABLE, raising=False)
    _x86_native_only()
    flags = at_level(unit_flags(runtime_flags(), vectorised=False, default=True), level)
    source = tmp_path / "pairs.c"
    source.write_text(
        "void pairs(const double *restrict a, const double *restrict b,\n"
        "           const double *restrict c, double *restrict out)\n"
        "{\n" + "".join(f"    out[{k}] = a[{k}] * b[{k}] {'-+'[k % 2]} c[{k}];\n"
                        for k in range(pairs)) + "}\n")
    assembly = _assembly(source, flags)
    assert _fused(assembly) == 0 and "vmul" in assembly.lower()


def test_generated_units_for_this_cpu_have_no_fused_multiply_adds(monkeypatch):
    """Every C unit of the bundled URDF UR5 compiled as the runtime compiles it (the users'
    levels, each unit's kind: unit_flags) has no FMA instruction: on an AVX-512 host its
    derivatives unit had a vfmaddsub132pd under -march=native -mno-fma alone."""
    import json

    from symdyn.runtime.flags import LEVEL_VARIABLE, runtime_flags, unit_flags
    monkeypatch.delenv(LEVEL_VARIABLE, raising=False)
    _x86_native_only()
    folder = Path(__file__).resolve().parents[1] / "generated" / "ur5_urdf"
    units = json.loads((folder / "manifest.json").read_text())["units"]["c"]
    fused = {}
    for unit in units:
        assembly = _assembly(folder / unit["file"],
                             unit_flags(runtime_flags(), unit["vectorised"], True), folder)
        fused[unit["file"]] = _fused(assembly)
    assert len(fused) >= 4 and not any(fused.values()), fused


def _fused(assembly: str) -> int:
    """The fused multiply-add instructions in ``assembly`` (vfmadd, vfmsub, vfnmadd,
    vfnmsub and their addsub/subadd forms, FMA4's included)."""
    import re
    return len(re.findall(r"^\s+v(?:fn?m(?:add|sub))", assembly, re.M))


def _x86_native_only():
    """Skip unless the runtime builds for this x86 CPU (-march=native)."""
    import platform

    from symdyn.runtime.flags import runtime_flags
    if "-march=native" not in runtime_flags() or platform.machine() not in ("x86_64", "AMD64"):
        pytest.skip("the x86 native build only")


def _assembly(source, flags, include=None) -> str:
    """The assembly the runtime's compiler writes for ``source`` with ``flags`` (those of
    the library form dropped)."""
    from symdyn.runtime.compiler import find_compiler
    kept = [flag for flag in flags if flag not in ("-shared", "-fPIC")]
    extra = ["-I", str(include)] if include is not None else []
    return subprocess.run([find_compiler(None), *kept, *extra, "-S", "-o", "-", str(source)],
                          capture_output=True, text=True, timeout=600, check=True).stdout
