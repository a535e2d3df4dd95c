"""The C compiler's time limit (symdyn.runtime.compiler.run_compiler): 600 s by default,
``$SYMDYN_COMPILE_TIMEOUT`` seconds where set (0: none), a bad value refused in one line
naming the variable, and a compiler stopped at the limit reported with how to raise it.
A sleeping Python process stands in for the compiler (no C is compiled)."""
import sys

import pytest

from symdyn.errors import SymdynError
from symdyn.runtime import compiler

SLEEPER = [sys.executable, "-c", "import time; time.sleep(30)"]


def test_the_default_and_the_variable(monkeypatch):
    monkeypatch.delenv(compiler.TIMEOUT_VARIABLE, raising=False)
    assert compiler.compile_timeout() == 600.0
    monkeypatch.setenv(compiler.TIMEOUT_VARIABLE, "1800")
    assert compiler.compile_timeout() == 1800.0
    monkeypatch.setenv(compiler.TIMEOUT_VARIABLE, "0")
    assert compiler.compile_timeout() is None


@pytest.mark.parametrize("value", ["ten", "-5", "nan", "inf"])
def test_a_bad_value_is_refused_naming_the_variable(monkeypatch, value):
    monkeypatch.setenv(compiler.TIMEOUT_VARIABLE, value)
    with pytest.raises(SymdynError, match=f"SYMDYN_COMPILE_TIMEOUT='{value}' is not a number"):
        compiler.compile_timeout()


def test_a_compiler_past_the_limit_says_how_to_raise_it(monkeypatch):
    monkeypatch.setenv(compiler.TIMEOUT_VARIABLE, "0.3")
    with pytest.raises(compiler.CompilationError,
                       match=r"ran longer than 0.3 s .*set SYMDYN_COMPILE_TIMEOUT=SECONDS"):
        compiler.run_compiler(SLEEPER)
    with pytest.raises(compiler.CompilationError, match="ran longer than 0.2 s"):
        compiler.run_compiler(SLEEPER, timeout=0.2)        # the keyword wins
    monkeypatch.setenv(compiler.TIMEOUT_VARIABLE, "600")
    assert compiler.run_compiler([sys.executable, "-c", "print('done')"]) == (0, "done\n")
