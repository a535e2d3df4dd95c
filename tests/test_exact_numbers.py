"""Exact numbers before derivation (symdyn.model.exact): decimals are the rationals they are
written as, angles and unit-like values within 1e-9 of the special values are exact, and
the generated modules hold no round-off residue constants."""
import math
import re
from pathlib import Path

import numpy as np
import pytest
import sympy
import yaml

import symdyn
from helpers import derived
from symdyn.codegen import render_all
from symdyn.io import bundled_robot_path, parse_expression, to_expression
from symdyn.io.manipulator_file import robot_from_document
from symdyn.latex.notation import Notation, RobotLatexPrinter
from symdyn.model.exact import (cos_sin, exact_angle, exact_decimal, exact_numbers,
                                exact_unit, rational_from_decimal)

ROOT = Path(__file__).resolve().parent.parent
#: a double that is the round-off left of an exact cancellation (as the before-stop hook greps)
RESIDUE = re.compile(r"[0-9]\.[0-9]+e-(1[6-9]|[2-9][0-9])")


@pytest.mark.parametrize("text, expected", [
    ("0.4318", sympy.Rational(4318, 10000)), ("1.5e-3", sympy.Rational(3, 2000)),
    ("62.6111", sympy.Rational(626111, 10000)), (".5", sympy.Rational(1, 2)),
    ("5.", sympy.Integer(5)), ("2.5E+2", sympy.Integer(250)),
    ("1.48e-3 * 62.6111**2", sympy.Rational(148, 100000) * sympy.Rational(626111, 10000) ** 2),
])
def test_decimals_are_the_rationals_they_are_written_as(text, expected):
    value = parse_expression(text)
    assert value == expected and not value.atoms(sympy.Float)


def test_yaml_floats_are_their_shortest_decimal():
    assert to_expression(0.4318) == sympy.Rational(2159, 5000)
    assert to_expression(0.1 + 0.2) == sympy.Rational(30000000000000004, 10 ** 17)
    assert exact_decimal(sympy.Float(2.5)) == sympy.Rational(5, 2)
    assert exact_numbers(sympy.Float(0.25) * sympy.Symbol("x")) == sympy.Symbol("x") / 4


def test_a_huge_exponent_is_refused_not_expanded():
    with pytest.raises(ValueError, match="range of doubles"):
        rational_from_decimal("1e999999999")
    with pytest.raises(symdyn.SymdynError, match="range of doubles"):
        parse_expression("2 * 1e999999999")


@pytest.mark.parametrize("value, expected", [
    (1.5707963267948966, sympy.pi / 2), (-1.5707963267948966, -sympy.pi / 2),
    (3.141592653589793, sympy.pi), (-3.14159265359, sympy.pi),     # -pi: the same turn
    (1.57079632679, sympy.pi / 2), (4.71238898038469, 3 * sympy.pi / 2),
    (1e-12, sympy.Integer(0)), (6.283185307179586, 2 * sympy.pi),
])
def test_angles_near_quarter_turns_are_exact(value, expected):
    assert exact_angle(value) == expected


@pytest.mark.parametrize("value", [1.570796325, 0.7853981633974483, 0.3, 1e-8])
def test_other_angles_are_taken_as_given(value):
    assert exact_angle(value) == exact_decimal(value)


def test_unit_like_values_and_cosines():
    assert exact_unit(6.123233995736766e-17) == 0
    assert exact_unit(-0.9999999999999999) == -1
    assert exact_unit(0.5) == sympy.Float(0.5)
    assert cos_sin(1.5707963267948966) == (0, 1)
    assert cos_sin(sympy.pi) == (-1, 0)
    cosine, sine = cos_sin(0.3)
    assert abs(float(cosine) - math.cos(0.3)) < 1e-16 and abs(float(sine) - math.sin(0.3)) < 1e-16
    q = sympy.Symbol("q")
    assert cos_sin(q + sympy.pi / 2) == (-sympy.sin(q), sympy.cos(q))


def _float_angles_puma():
    """The bundled Puma 560 with its angles as converters write them (doubles)."""
    text = bundled_robot_path("puma560").read_text()
    text = text.replace("-pi/2", repr(-math.pi / 2)).replace("pi/2", repr(math.pi / 2))
    assert "pi" not in text.split("links:")[1]
    return robot_from_document(yaml.safe_load(text), "<float angles>")


def test_float_angles_give_the_same_robot_and_code_as_exact_ones():
    floats = _float_angles_puma()
    exact = derived("puma560").robot
    assert floats == exact and floats.hash() == exact.hash()
    assert render_all(symdyn.derive(floats)) == render_all(derived("puma560"))


def test_generated_modules_hold_no_round_off_residue():
    found = []
    for path in sorted((ROOT / "generated").glob("*/*")):
        if path.suffix in (".c", ".py"):
            found += [f"{path.relative_to(ROOT)}: {m.group(0)}"
                      for m in RESIDUE.finditer(path.read_text())]
    assert not found, f"round-off residue constants: {found[:10]}"


def test_latex_shows_exact_decimals_as_decimals():
    x = sympy.Symbol("x", real=True)
    printer = RobotLatexPrinter(Notation([]))
    text = printer.doprint(sympy.Rational(2159, 5000) * x + x ** 2 / 2)
    assert "0.4318" in text and "5000" not in text


# --- rotations are never moved by more than the rule allows (issue 26: so101, g1) ------

def test_an_angle_is_made_exact_only_as_a_whole():
    """cos(1.5708) = -3.67e-6 stays, although sin(1.5708) is within 1e-9 of 1: snapping it
    alone made the rotation non-orthogonal (so101's shoulder was 3.7e-6 off)."""
    from symdyn.model.exact import cos_sin
    cosine, sine = cos_sin(sympy.Rational(15708, 10000))
    assert float(cosine) == pytest.approx(math.cos(1.5708), rel=1e-15)
    assert float(sine) == pytest.approx(math.sin(1.5708), rel=1e-15) and sine != 1
    assert cos_sin(1.5707963267948966) == (0, 1)            # within 1e-9 of pi/2: exact
    assert exact_angle(-3.14159265359) == sympy.pi           # -pi and pi: one angle


def test_rpy_rotation_snaps_no_entry_on_its_own():
    """g1's shoulder origin rpy (0.27931, 5.4949e-5, -1.9159e-4) has an entry of 4.2e-10,
    which the entry-wise snapping made 0 (3.3e-10 off against Pinocchio)."""
    from symdyn.model.spatial import rotation_rpy
    rpy = (0.27931, 5.4949e-05, -0.00019159)
    ours = np.array(rotation_rpy(tuple(sympy.Float(v) for v in rpy)).evalf(30).tolist(),
                    dtype=float)
    roll, pitch, yaw = rpy
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch),
                              math.sin(pitch), math.cos(yaw), math.sin(yaw))
    reference = np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                          [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                          [-sp, cp * sr, cp * cr]])
    assert np.abs(ours - reference).max() < 1e-15


@pytest.mark.parametrize("rpy", [(-1.5708, -1.5708, 0.0), (0.3, 1.5707963, -2.0),
                                 (2.0, -1.5707963267948966, 1.0), (0.1, 0.2, 0.3)])
def test_a_composed_rotation_is_read_back_to_round_off_even_at_gimbal_lock(rpy):
    """R -> rpy in 50 digits -> R again moves R by round-off only (the entry-snapping
    extraction moved so101's gimbal-locked frame by 3.67e-6)."""
    from symdyn.model.spatial import rotation_rpy, rpy_from_rotation
    rotation = rotation_rpy(tuple(sympy.Float(v, 30) for v in rpy))
    again = rotation_rpy(tuple(float(a) for a in rpy_from_rotation(rotation)))
    difference = np.array((rotation - again).evalf(30).tolist(), dtype=float)
    assert np.abs(difference).max() < 1e-15
