"""The C example compiles against the generated header with no Python and computes tau."""
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import symdyn

ROOT = Path(__file__).resolve().parent.parent


def test_c_example_program(tmp_path):
    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        pytest.fail("a C compiler is required")
    program = tmp_path / "puma560_tau"
    subprocess.run([compiler, "-O2", "-std=c99", "-Wall", "-Werror", "-pedantic",
                    "-I", str(ROOT / "generated" / "puma560"),
                    str(ROOT / "examples" / "c" / "puma560_tau.c"),
                    str(ROOT / "generated" / "puma560" / "puma560_dynamics.c"), "-lm",
                    "-o", str(program)], check=True, capture_output=True, timeout=300)
    rng = np.random.default_rng(5)
    q, dq, ddq = rng.uniform(-1.5, 1.5, (3, 6))
    arguments = [repr(float(x)) for x in np.concatenate([q, dq, ddq])]
    result = subprocess.run([str(program), *arguments], capture_output=True, text=True,
                            check=True, timeout=60)
    lines = result.stdout.strip().splitlines()
    tau = np.array([float(x) for x in lines[:6]])
    expected = symdyn.rnea(symdyn.load_robot("puma560"), q, dq, ddq)
    np.testing.assert_allclose(tau, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())
    assert float(lines[6].split()[-1]) < 1e-10
