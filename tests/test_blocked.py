"""The blocked batch entry points (NAME_FUNC_blocked): vectorised across states, within 1e-13
of the single-state functions, the same bits for a state wherever it falls in a batch, and
correct beyond the range of their sin/cos polynomials.  The per-robot agreement of every
function is in the backend checks (tests/test_backends.py)."""
import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import symdyn
from symdyn.runtime.compiler import find_compiler
from symdyn.runtime.flags import LEVEL_VARIABLE, runtime_flags, unit_flags

ROOT = Path(__file__).resolve().parent.parent
PUMA = ROOT / "generated" / "puma560"


@pytest.fixture(scope="module")
def puma():
    return symdyn.runtime.load(PUMA, backend="c")


def relative_rows(batch, single):
    batch, single = batch.reshape(len(batch), -1), single.reshape(len(single), -1)
    scale = np.maximum(np.abs(single).max(axis=1), 1e-300)
    return (np.abs(batch - single).max(axis=1) / scale).max()


def test_batch_agrees_with_single_states(puma):
    rng = np.random.default_rng(21)
    q, dq, ddq = rng.uniform(-3, 3, (3, 29, 6))            # 29: three blocks and a tail
    for function, inputs in (("tau", (q, dq, ddq)), ("M", (q,)), ("C", (q, dq)),
                             ("g", (q,)), ("h", (q, dq)), ("fk", (q,))):
        method = getattr(puma, function)
        single = np.array([method(*row) for row in zip(*inputs)])
        assert relative_rows(method(*inputs), single) < 1e-13, function
    tau = puma.tau(q, dq, ddq)
    single = np.array([puma.fd(*row) for row in zip(q, dq, tau)])
    assert relative_rows(puma.fd(q, dq, tau), single) < 1e-13


def test_derivatives_batch_agrees_with_single_states(puma):
    """dtau (blocked like any plain function) and dfd (blocked entries, then per state the
    single-state factor, the blocked dtau and the single-state solve)."""
    rng = np.random.default_rng(24)
    q, dq, ddq = rng.uniform(-3, 3, (3, 29, 6))
    tau = puma.tau(q, dq, ddq)
    for function, inputs in (("dtau", (q, dq, ddq)), ("dfd", (q, dq, tau))):
        method = getattr(puma, function)
        singles = [method(*row) for row in zip(*inputs)]
        for index, part in enumerate(method(*inputs)):
            single = np.array([parts[index] for parts in singles])
            assert relative_rows(part, single) < 1e-13, (function, index)
        whole = puma.parts(function, *inputs)
        for first, last in ((0, 1), (3, 20), (9, 29)):
            piece = puma.parts(function, *(array[first:last] for array in inputs))
            for name in whole:
                np.testing.assert_array_equal(piece[name], whole[name][first:last])


def test_dfd_reports_failed_states_in_a_batch():
    dynamics = symdyn.runtime.load(PUMA, backend="c")
    q = np.zeros((10, 6))
    q[4, 2] = np.nan
    with pytest.raises(symdyn.SymdynError, match=r"dfd: .* at 1 state"):
        dynamics.dfd(q, q, q)


def test_a_state_gives_the_same_bits_anywhere_in_a_batch(puma):
    """Partial blocks are padded, so a state's result does not depend on its position, the
    batch size or the split over threads (what makes dask chunks equal the local batch)."""
    rng = np.random.default_rng(22)
    q, dq, ddq = rng.uniform(-2, 2, (3, 3001, 6))
    whole = puma.tau(q, dq, ddq)
    for first, last in ((0, 1), (5, 6), (3, 20), (1000, 3001), (7, 2950)):
        np.testing.assert_array_equal(puma.tau(q[first:last], dq[first:last],
                                               ddq[first:last]), whole[first:last])
    np.testing.assert_array_equal(puma.tau(q, dq, ddq, threads=2), whole)
    np.testing.assert_array_equal(puma.M(q, threads=3), puma.M(q))


def test_angles_beyond_the_polynomials_and_non_finite_inputs(puma):
    """Beyond |q| = 1e5 the blocked code uses <math.h> like the single-state code; NaN and
    infinite inputs give NaN as they do there."""
    rng = np.random.default_rng(23)
    q, dq, ddq = rng.uniform(-1, 1, (3, 8, 6))
    q[1, 2] = 3.0e7
    q[2, 4] = -1.0e5 - 0.5
    q[3, 1] = 9.0e4                                       # inside the range, a large angle
    q[5, 3] = np.nan
    q[6, 0] = np.inf
    batch = puma.tau(q, dq, ddq)
    single = np.array([puma.tau(*row) for row in zip(q, dq, ddq)])
    finite = [0, 1, 2, 3, 4, 7]
    assert relative_rows(batch[finite], single[finite]) < 1e-13
    assert np.isnan(batch[5]).any() and np.isnan(single[5]).any()
    np.testing.assert_array_equal(np.isnan(batch), np.isnan(single))


def test_fd_reports_failed_states_in_a_batch(tmp_path):
    """A batch whose states include a non-finite one: fd raises naming the count."""
    dynamics = symdyn.runtime.load(PUMA, backend="c")
    q = np.zeros((10, 6))
    q[4, 2] = np.nan
    with pytest.raises(symdyn.SymdynError, match=r"fd: .* at 1 state"):
        dynamics.fd(q, q, q)


HARNESS = r"""
#include "puma560_dynamics.c"
#include <stdio.h>
static double ulp(double x) { return nextafter(fabs(x), INFINITY) - fabs(x); }
int main(void)
{
    double worst = 0.0;
    unsigned long long state = 12345;
    for (long i = 0; i < 1000000; ++i) {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        double u = (double)(state >> 11) / 9007199254740992.0, x;
        if (i % 4 == 0) x = (2 * u - 1) * 1e5;
        else if (i % 4 == 1) x = (2 * u - 1) * 10;
        else if (i % 4 == 2) x = (long)((2 * u - 1) * 6e4) * 1.5707963267948966 + (u - 0.5) * 1e-6;
        else x = (2 * u - 1) * 1e-3;
        double s = fabs(symdyn_block_sin(x) - sin(x)) / ulp(sin(x));
        double c = fabs(symdyn_block_cos(x) - cos(x)) / ulp(cos(x));
        if (s > worst) worst = s;
        if (c > worst) worst = c;
    }
    printf("%.3f\n", worst);
    return 0;
}
"""


def test_block_sin_and_cos_are_within_three_ulp_of_libm(tmp_path):
    compiler = find_compiler()
    source = tmp_path / "harness.c"
    source.write_text(HARNESS)
    program = tmp_path / "harness"
    subprocess.run([compiler, "-O2", "-std=c99", "-I", str(PUMA), str(source), "-lm", "-o",
                    str(program)], check=True, capture_output=True, timeout=300)
    worst = float(subprocess.run([str(program)], check=True, capture_output=True, text=True,
                                 timeout=120).stdout)
    assert worst <= 3.0


def test_the_kernels_are_vectorised(monkeypatch):
    """With the runtime's flags gcc vectorises the main loop and the sin/cos pass of every
    blocked kernel (read from -fopt-info-vec, unit by unit as the runtime compiles them);
    a template change that breaks this fails.  The module is loaded with the users' flags
    (not the suite's -O0 of conftest.py)."""
    monkeypatch.delenv(LEVEL_VARIABLE, raising=False)
    compiler = find_compiler()
    version = subprocess.run([compiler, "--version"], capture_output=True, text=True).stdout
    if "gcc" not in version.lower() and "free software foundation" not in version.lower():
        pytest.skip("the vectorisation report is read from gcc's -fopt-info-vec")
    manifest = json.loads((PUMA / "manifest.json").read_text())
    units = [unit["file"] for unit in manifest["units"]["c"] if unit["vectorised"]]
    flags = [f for f in unit_flags(runtime_flags(), vectorised=True, default=True)
             if f != "-shared"]
    loops, vectorised = {}, {}
    for unit in units:
        source = PUMA / unit
        result = subprocess.run([compiler, *flags, "-c", "-fopt-info-vec-optimized", "-o",
                                 "/dev/null", str(source)], capture_output=True, text=True,
                                timeout=600, check=True)
        vectorised[unit] = {int(m.group(1)) for m in re.finditer(
            re.escape(unit) + r":(\d+):\d+: optimized: loop vectorized", result.stderr)}
        kernel = None
        for number, line in enumerate(source.read_text().splitlines(), 1):
            found = re.match(r"static void puma560_(\w+)_kernel\(", line)
            if found:
                kernel = found.group(1)
            elif line.startswith("}"):
                kernel = None
            elif (kernel and "for (int k = 0; k < SYMDYN_BLOCK; ++k)" in line
                  and "beyond the polynomials" not in line):
                loops.setdefault(kernel, []).append((unit, number))
    assert set(loops) >= {"M", "C", "g", "tau", "h", "fd", "fk", "friction", "V", "dtau", "dfd"}
    missing = {kernel: [place for place in places if place[1] not in vectorised[place[0]]]
               for kernel, places in loops.items()}
    assert not any(missing.values()), missing
    if shutil.which("objdump"):
        # the kernel is inlined into its entry point: count packed double arithmetic there
        # (in the cached library: a fresh build is mapped from its build folder, gone once
        # it is cached)
        dynamics = symdyn.runtime.load(PUMA, backend="c", extension=False)
        library = dynamics.library_path("tau", batched=True)
        disassembly = subprocess.run(["objdump", "-d", "--no-show-raw-insn", library],
                                     capture_output=True, text=True, timeout=300).stdout
        body = disassembly.split("<puma560_tau_blocked>:")[1].split("\n\n")[0]
        packed = len(re.findall(r"\b(v?mulpd|v?addpd|v?subpd)\b", body))
        assert packed > 300, f"puma560_tau_blocked has {packed} packed double instructions"
