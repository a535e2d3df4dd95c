"""Operation counts (symdyn.codegen.counting): counted from the emitted numba module, and
checked against independent routes — the SymPy tree count of each optimised block
(Block.operation_counts), the closed-form arithmetic of the Cholesky solve and of its
derivative, small sources counted by hand, and the C module compiled as C++ over counting
numbers."""
from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import sympy
from helpers import derived

from symdyn.codegen import OptimisedModule
from symdyn.codegen.counting import count_operations
from symdyn.errors import SymdynError
from symdyn.programs.optimisation import Block

ROOT = Path(__file__).resolve().parent.parent
KINDS = ("multiplications", "additions", "divisions", "functions")


def cholesky_solve_arithmetic(n: int) -> dict:
    """The in-place Cholesky of an (n, n) matrix, one reciprocal square root per column,
    then L y = tau - h and L^T x = y: column j costs j multiply-subtracts for its pivot and
    j + 1 multiplications and j subtractions for each of its n - j - 1 entries below."""
    below = n * (n - 1) // 2
    return {"multiplications": sum(j + (n - j - 1) * (j + 1) for j in range(n)) + 2 * below
            + 2 * n,
            "additions": sum(j + (n - j - 1) * j for j in range(n)) + 2 * below + n,
            "divisions": n, "functions": n}


def cholesky_derivative_arithmetic(n: int) -> dict:
    """The solve, then L^-1 (entry (i, j) below the diagonal: i - j + 1 products, i - j - 1
    sums), one triangle of M^-1 = L^-T L^-1 (entry (i, j): n - i products, n - i - 1 sums)
    and two (n, n) products -M^-1 D (n products and n - 1 sums per entry)."""
    counts = cholesky_solve_arithmetic(n)
    pairs = [(i, j) for j in range(n) for i in range(j + 1, n)]
    counts["multiplications"] += (sum(i - j + 1 for i, j in pairs)
                                  + sum((n - i) * (i + 1) for i in range(n)) + 2 * n ** 3)
    counts["additions"] += (sum(i - j - 1 for i, j in pairs)
                            + sum((n - i - 1) * (i + 1) for i in range(n))
                            + 2 * n * n * (n - 1))
    return counts


def plus(*counts) -> dict:
    total = {kind: sum(count[kind] for count in counts) for kind in KINDS}
    total["total"] = sum(total.values())
    return total


def folded(block: Block) -> Block:
    """``block`` with every temporary computed from numbers only replaced by its value (what
    a compiler folds)."""
    constants, assignments = {}, []
    for symbol, value in block.assignments:
        value = value.xreplace(constants)
        if value.free_symbols:
            assignments.append((symbol, value))
        else:
            constants[symbol] = sympy.Float(value.evalf(17))
    return Block(tuple(assignments), tuple(value.xreplace(constants) for value in block.outputs))


@pytest.fixture(scope="module", params=["planar2r", "scara", "puma560", "crazyflie_x"])
def module(request):
    optimised = OptimisedModule(derived(request.param))
    return optimised, optimised.operation_counts()


def test_plain_functions_count_what_their_blocks_count(module):
    optimised, counts = module
    for spec in optimised.functions:
        if spec.epilogue is None:
            expected = folded(optimised.blocks[spec.name]).operation_counts()
            assert counts[spec.name] == expected, spec.name


def test_epilogues_count_the_closed_form_arithmetic(module):
    optimised, counts = module
    blocks = {name: block.operation_counts() for name, block in optimised.blocks.items()}
    n = optimised.eom.dof
    for spec in optimised.functions:
        if spec.epilogue == "cholesky_solve":
            assert counts[spec.name] == plus(blocks[spec.name], cholesky_solve_arithmetic(n))
        elif spec.epilogue == "cholesky_derivatives":
            assert spec.calls == ("dtau",)
            assert counts[spec.name] == plus(blocks[spec.name], counts["dtau"],
                                             cholesky_derivative_arithmetic(n))
        elif spec.epilogue == "clamped_square_roots":
            roots = dict.fromkeys(KINDS, 0) | {"functions": spec.size}
            assert counts[spec.name] == plus(blocks[spec.name], roots)


def spec(name, sizes, size):
    return SimpleNamespace(name=name, sizes=sizes, size=size)


SOURCE = '''
import math

import numba
import numpy as np


@numba.njit(cache=True)
def _sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@numba.njit(cache=True)
def f_into(q, out):
    c0 = 0.5
    c1 = 2.0*c0 + math.sqrt(2.0)
    x0 = c1*q[0] - q[1]/3.0
    out[0] = -x0*math.sin(q[1]) + abs(q[0])
    out[1] = _sign(q[1])*c1*c0
    return 0


@numba.njit(cache=True)
def g_into(q, out):
    m = np.zeros((3, 3))
    for i in range(3):
        for k in range(i):
            m[i, i] -= m[i, k] * m[k, i]
        out[i] = m[i, i] + q[i]
    f_into(q, out[3:])
    return 0
'''


def test_count_operations_by_hand():
    """f: c0 and c1 are constants (folded, sqrt(2.0) too); x0: 1 multiplication, 1
    subtraction, 1 division; out[0]: the negation is free, 1 multiplication, sin, abs, 1
    addition; out[1]: sign, then two multiplications ((sign * c1) * c0).  g: its loops as
    they run (3 multiply-subtracts, on the zeros of np.zeros too), 3 additions, then the
    arithmetic of the call of f."""
    counts = count_operations(SOURCE, [spec("f", (2,), 2), spec("g", (3,), 5)], 0)
    assert counts["f"] == {"multiplications": 4, "additions": 2, "divisions": 1,
                           "functions": 3, "total": 10}
    assert counts["g"] == {"multiplications": 7, "additions": 8, "divisions": 1,
                           "functions": 3, "total": 19}


@pytest.mark.parametrize("body, message", [
    ("    if q[0]:\n        out[0] = 1.0\n    return 0\n", "truth"),
    ("    import os\n    out[0] = q[0]\n    return 0\n", "imports os"),
])
def test_uncountable_code_is_refused(body, message):
    source = "import math\n\n\ndef f_into(q, out):\n" + body
    with pytest.raises(SymdynError, match=message):
        count_operations(source, [spec("f", (1,), 1)], 0)


SIGN = "static inline double symdyn_sign(double x) { return (double)((x > 0.0) - (x < 0.0)); }"


@pytest.mark.skipif(shutil.which("g++") is None, reason="needs a C++ compiler (g++)")
@pytest.mark.parametrize("name", ["planar2r", "scara", "crazyflie_x"])
def test_the_c_module_does_the_counted_arithmetic(name, tmp_path):
    """An independent count of the C module: its source compiled as C++ with every double a
    counting number (tests/data/counting_numbers.hpp) and each single-state function called
    once gives the manifest's counts (those of the numba module), so the two macro
    libraries do the same arithmetic.  planar2r: the parameter vector; scara: the sign of
    Coulomb friction, a prismatic joint and the Cholesky macros over three joints;
    crazyflie_x: the quadrotor's functions and the clamped square roots.  (The Puma's
    module, the slowest to compile, has nothing these lack: its macros are the same loops
    over six joints, whose counts the tests above check against the closed forms.)"""
    folder = ROOT / "generated" / name
    manifest = json.loads((folder / "manifest.json").read_text())
    for file in manifest["targets"]["c"]:
        shutil.copy(folder / file, tmp_path)
    support = tmp_path / f"{name}_support.h"
    source = support.read_text()
    assert SIGN in source, "the C sign helper changed: update this test"
    support.write_text(
        source.replace(SIGN, "static inline double symdyn_sign(double x) { return function(x); }"))
    parameters = len(manifest["parameters"])
    lines = [f'#include "{ROOT / "tests" / "data" / "counting_numbers.hpp"}"',
             f'#include "{name}_dynamics.c"', "#undef double", "int main() {"]
    for function, entry in manifest["functions"].items():
        arrays = list(zip(entry["inputs"], entry["sizes"]))
        arrays += [("params", parameters)] if parameters else []
        arrays += [("out", int(np.prod(entry["shape"])))]
        lines += ["    {", *(f"        Counted {array}[{size}];" for array, size in arrays),
                  "        tally = Tally();",
                  f"        {name}_{function}({', '.join(array for array, _ in arrays)});",
                  (f'        std::printf("{function} %ld %ld %ld %ld\\n", '
                   "tally.multiplications, tally.additions, tally.divisions, "
                   "tally.functions);"), "    }"]
    (tmp_path / "count.cpp").write_text("\n".join(lines + ["    return 0;", "}"]) + "\n")
    subprocess.run(["g++", "-std=c++17", "-O0", "-w", "-o", str(tmp_path / "count"),
                    str(tmp_path / "count.cpp")], check=True, capture_output=True, timeout=600)
    printed = subprocess.run([str(tmp_path / "count")], check=True, capture_output=True,
                             text=True, timeout=60).stdout
    counted = {}
    for line in printed.splitlines():
        function, *values = line.split()
        counted[function] = dict(zip(KINDS, map(int, values)))
    expected = {function: {kind: count[kind] for kind in KINDS}
                for function, count in manifest["operation_counts"].items()}
    assert counted == expected
