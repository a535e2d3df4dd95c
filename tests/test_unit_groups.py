"""The one rule of a function's translation units (``symdyn.codegen.units``): the files a
backend lists (``unit_files``) are the files of the units it compiles
(``translation_units``), each unit holding the functions of its group, by
``unit_group`` alone (no group read back from a file name).  Synthetic specs, nothing
rendered."""
import sympy

from symdyn.codegen.backends import BACKENDS
from symdyn.codegen.functions import OWN_UNIT, UNITS, FunctionSpec
from symdyn.codegen.units import translation_units, unit_files, unit_group, unit_groups

ZERO = (sympy.Integer(0),)


def spec(name, unit="core", inputs=("q",)):
    return FunctionSpec(name, inputs, (1,), ZERO, f"{name}, (1,)", sizes=(1,) * len(inputs),
                        unit=unit)


FUNCTIONS = [spec("M"), spec("dtau", "derivatives"), spec("step_blocked", OWN_UNIT),
             spec("contact", OWN_UNIT), spec("constant", inputs=())]


def test_the_units_are_the_listed_files_and_hold_their_groups():
    assert unit_groups(FUNCTIONS) == [*UNITS, "step_blocked", "contact"]
    for backend in BACKENDS.values():
        units = translation_units(backend, "robot", FUNCTIONS)
        assert [unit.file for unit in units] == unit_files(backend, "robot", FUNCTIONS)
        for unit in units:
            assert set(unit.functions) == {
                function.name for function in FUNCTIONS if unit_group(function) == unit.group
                and (function.inputs or not unit.vectorised)}
    c = {unit.file: unit for unit in translation_units(BACKENDS["c"], "robot", FUNCTIONS)}
    assert c["robot_step_blocked.c"].functions == ("step_blocked",)
    assert not c["robot_step_blocked.c"].vectorised
    assert c["robot_step_blocked_blocked.c"].symbols == ("robot_step_blocked_blocked",)
    assert c["robot_core.c"].functions == ("M", "constant")
