"""The textbook Lagrangian (the emission benchmark's baseline) computes what symdyn does.

Its M, C dq and g are checked against the numeric RNEA (an independent route: Newton–Euler
in floats) on small random chains of both conventions with prismatic joints, offsets,
products of inertia and rotors, and M, C (the Christoffel form, entry by entry) and g of the
planar 2R arm symbolically against Spong's closed form; refusals name the robot.  The timing harness runs on a 2-joint arm.
"""
from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest
import sympy

from symdyn.bench.emission_speed import emission_against_naive, format_emission_report
from symdyn.bench.naive_lagrange import naive_lagrangian
from symdyn.errors import SymdynError
from symdyn.io.load import load_robot
from symdyn.model.random_robots import random_robot
from symdyn.numeric.rnea import rnea_numpy
from test_textbook_2r import textbook


def _with_rotors(robot):
    """``robot`` with rotors on every joint and no friction (not part of M, C, g)."""
    links = tuple(dataclasses.replace(link, motor_inertia=sympy.Rational(3, 10000 * (k + 1)),
                                      gear_ratio=sympy.Integer(20 + k), viscous=0, coulomb=0)
                  for k, link in enumerate(robot.links))
    return dataclasses.replace(robot, links=links)


def _evaluate(matrix, symbols, values) -> np.ndarray:
    """``matrix`` at ``symbols = values`` (doubles put in, SymPy's arithmetic on numbers
    folds each entry to one double)."""
    floats = {symbol: sympy.Float(float(value)) for symbol, value in zip(symbols, values)}
    return np.array(sympy.Matrix(matrix).xreplace(floats).evalf(), dtype=float)


def _values(result, q, dq):
    return {key: _evaluate(result[key], [*result["q"], *result["dq"]], [*q, *dq])
            for key in ("M", "C", "g")}


@pytest.mark.parametrize("seed, convention, real", [(3, "standard", True),
                                                   (3, "standard", False),
                                                   (4, "modified", True)])
def test_textbook_lagrangian_agrees_with_the_numeric_rnea(seed, convention, real):
    robot = _with_rotors(random_robot(seed, 3, convention=convention,
                                      prismatic_probability=0.4))
    result = naive_lagrangian(robot, real=real)
    rng = np.random.default_rng(seed)
    zero = np.zeros(robot.dof)
    q, dq = rng.uniform(-1.0, 1.0, (2, robot.dof))
    values = _values(result, q, dq)
    gravity = rnea_numpy(robot, q, zero, zero)
    bias = rnea_numpy(robot, q, dq, zero)
    columns = np.array([rnea_numpy(robot, q, zero, unit) - gravity
                        for unit in np.eye(robot.dof)]).T
    assert np.abs(values["g"].ravel() - gravity).max() <= 1e-12 * (1 + abs(gravity).max())
    assert np.abs(values["M"] - columns).max() <= 1e-12 * (1 + abs(columns).max())
    coriolis = values["C"] @ dq
    assert np.abs(coriolis - (bias - gravity)).max() <= 1e-11 * (1 + abs(bias).max())


def test_textbook_lagrangian_of_the_planar_arm_is_spongs_closed_form():
    result = naive_lagrangian(load_robot("planar2r"))
    expected = textbook(SimpleNamespace(q=result["q"], dq=result["dq"]))
    symbols = sorted(set().union(*(sympy.Matrix(matrix).free_symbols
                                   for matrix in (*expected, result["M"], result["C"],
                                                  result["g"]))), key=str)
    values = np.random.default_rng(7).uniform(0.2, 2.0, len(symbols))
    for key, matrix in zip(("M", "C", "g"), expected):   # C: the Christoffel form, entry-wise
        reference = _evaluate(matrix, symbols, values)
        assert np.abs(_evaluate(result[key], symbols, values) - reference).max() <= \
            1e-13 * (1 + np.abs(reference).max())


def test_textbook_lagrangian_refuses_general_frames():
    with pytest.raises(SymdynError, match="ur5_urdf"):
        naive_lagrangian(load_robot("ur5_urdf"))


def test_emission_against_naive_times_both_sides(tmp_path):
    robot = tmp_path / "arm.yaml"
    robot.write_text("""name: arm
convention: standard
gravity: [0, 0, -9.81]
links:
  - {joint: revolute, a: 0.3, alpha: 1.5707963267948966, d: 0, mass: 1, com: [0.1, 0, 0],
     inertia: {xx: 0.01, yy: 0.02, zz: 0.02, xy: 0, xz: 0, yz: 0}}
  - {joint: revolute, a: 0.2, alpha: 0, d: 0, mass: 1, com: [0.1, 0, 0],
     inertia: {xx: 0.01, yy: 0.02, zz: 0.02, xy: 0, xz: 0, yz: 0}}
""")
    report = emission_against_naive(robot, repeats=1, whole_process=False)
    assert report["symdyn"] > 0 and report["naive"] > 0 and report["naive plain"] > 0
    assert report["ratio"] == pytest.approx(report["naive"] / report["symdyn"])
    assert report["ratio plain"] == pytest.approx(report["naive plain"] / report["symdyn"])
    assert "symdyn emit process" not in report
    assert "textbook / symdyn" in format_emission_report(report)
