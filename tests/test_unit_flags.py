"""The flags of the vectorised translation units (symdyn/runtime/flags.py ``unit_flags``):
a blocked kernel with more memory references than gcc's default
``loop-max-datarefs-for-datadeps`` (1000) is still vectorised across states.

Solo12's contact derivatives (1 323 outputs stored per lane) ran lane by lane without it,
slower per state than one call (issue 23).  The suite checks the flags (no compiler run
but the probe); ``python tests/test_unit_flags.py`` compiles a kernel of the same shape
(one loop over the lanes, 1 010 stores: gcc's dependence analysis is quadratic in them,
about 8 CPU s with the raised limit, 1 s without it, unvectorised) and checks gcc's report
that the loop is vectorised.
"""
from __future__ import annotations

import re
import subprocess
import tempfile
from pathlib import Path

import pytest

from symdyn.runtime.compiler import find_compiler
from symdyn.runtime.flags import LEVEL_VARIABLE, LOOP_DATAREFS, code_flags, unit_flags

STORES = 1010


def _kernel() -> str:
    lines = ["void kernel(const double *restrict x, double *restrict out)", "{",
             "    for (int k = 0; k < 8; ++k) {",
             "        const double t = x[k], u = x[8 + k];"]
    lines += [f"        out[{i} * 8 + k] = t * {1.0 + i / 7.0!r} + u;" for i in range(STORES)]
    lines += ["    }", "}", ""]
    return "\n".join(lines)


def _is_gcc(compiler: str) -> bool:
    version = subprocess.run([compiler, "--version"], capture_output=True, text=True).stdout
    return "gcc" in version.lower() or "free software foundation" in version.lower()


def test_vectorised_units_get_the_raised_limit(monkeypatch):
    monkeypatch.delenv(LEVEL_VARIABLE, raising=False)       # the users' flags, not the suite's
    compiler = find_compiler()
    if not _is_gcc(compiler):
        pytest.skip("--param loop-max-datarefs-for-datadeps is gcc's")
    assert LOOP_DATAREFS in unit_flags(code_flags(compiler), True, True, compiler)
    straight = unit_flags(code_flags(compiler), False, True, compiler)
    assert LOOP_DATAREFS not in straight and "-O2" in straight


def check_a_kernel_with_many_stores_is_vectorised(folder: Path) -> None:
    """gcc's -fopt-info-vec of :func:`_kernel` compiled with a vectorised unit's flags."""
    compiler = find_compiler()
    flags = unit_flags(code_flags(compiler), True, True, compiler)
    source = folder / "kernel.c"
    source.write_text(_kernel())
    result = subprocess.run([compiler, *flags, "-std=c99", "-c", "-fopt-info-vec-optimized",
                             "-o", str(folder / "kernel.o"), str(source)],
                            capture_output=True, text=True, timeout=300, check=True)
    assert re.search(r"kernel\.c:3:\d+: optimized: loop vectorized", result.stderr), \
        result.stderr[-2000:]


def test_chosen_flags_are_kept():
    """Flags the caller chose (``default`` False) are passed as they are."""
    chosen = ("-O1", "-std=c99")
    assert unit_flags(chosen, True, False) == chosen
    assert unit_flags(chosen, False, False) == chosen


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as work:
        check_a_kernel_with_many_stores_is_vectorised(Path(work))
    print(f"a kernel with {STORES} stores per lane: vectorised")
