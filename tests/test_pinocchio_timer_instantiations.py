"""Whose instantiations of Pinocchio's templates the C++ timer runs
(``SYMDYN_PINOCCHIO_INSTANTIATIONS``, symdyn.bench.pinocchio_timer
``instantiation_defines``): ``timer`` (the default) or ``wheel`` (the define that calls the
algorithms on ``Eigen::Ref`` views, the wheel's explicitly instantiated argument types);
a cache entry of each; a bad value refused in one line.  The suite's real build is the
wheel's (tests/conftest.py): its crba and aba are the wheel's symbols, not compiled in."""
import shutil
import subprocess

import pytest

from symdyn.bench import pinocchio_timer
from symdyn.errors import SymdynError

VARIABLE = pinocchio_timer.INSTANTIATIONS_VARIABLE


@pytest.mark.parametrize("value, defines", [
    (None, ()), ("timer", ()), (" wheel ", (pinocchio_timer.WHEEL_INSTANTIATIONS,))])
def test_the_variable_s_values(monkeypatch, value, defines):
    if value is None:
        monkeypatch.delenv(VARIABLE, raising=False)
    else:
        monkeypatch.setenv(VARIABLE, value)
    assert pinocchio_timer.instantiation_defines() == defines
    assert pinocchio_timer.cpp_flags()[-len(defines) - 2:] == (*pinocchio_timer.FLAGS,
                                                                *defines)


def test_a_bad_value_is_refused_naming_the_variable(monkeypatch):
    monkeypatch.setenv(VARIABLE, "prebuilt")
    with pytest.raises(SymdynError, match=f"^{VARIABLE}='prebuilt': expected timer"):
        pinocchio_timer.cpp_flags()


def test_one_cache_entry_for_each(monkeypatch, tmp_path):
    if pinocchio_timer.unavailable_reason() is not None:
        pytest.skip(pinocchio_timer.unavailable_reason())
    monkeypatch.setenv("SYMDYN_CACHE_DIR", str(tmp_path))
    paths = {}
    for value in ("timer", "wheel"):
        monkeypatch.setenv(VARIABLE, value)
        paths[value] = pinocchio_timer._timer_executable(())
    assert paths["timer"] != paths["wheel"]


def test_the_wheel_build_calls_the_wheel_s_crba_and_aba():
    """``nm`` of the suite's build: crba and aba are undefined symbols (the wheel's
    library defines them), as rnea's implementation is in every build."""
    if pinocchio_timer.unavailable_reason() is not None:
        pytest.skip(pinocchio_timer.unavailable_reason())
    if pinocchio_timer.instantiation_defines() != (pinocchio_timer.WHEEL_INSTANTIATIONS,):
        pytest.skip(f"{VARIABLE} is not wheel")
    if shutil.which("nm") is None:
        pytest.skip("no nm")
    executable = pinocchio_timer.build_timer(contacts=False)
    symbols = subprocess.run(["nm", "-C", str(executable)], capture_output=True, text=True,
                             check=True, timeout=60).stdout.splitlines()

    def undefined(name):
        return [line for line in symbols if f" pinocchio::{name}<" in line
                or f"& pinocchio::{name}<" in line]
    for name in ("crba", "aba", "impl::rnea"):
        found = undefined(name)
        assert found and all(line.split()[0] == "U" for line in found), (name, found)
