"""Golden case: the planar 2R arm against its textbook closed form, symbolically.

Reference: M. W. Spong, S. Hutchinson, M. Vidyasagar, "Robot Modeling and Control",
Wiley 2006, section 7.4.1 (two-link revolute planar arm):
    d11 = m1 lc1^2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 cos q2) + I1 + I2
    d12 = d21 = m2 (lc2^2 + l1 lc2 cos q2) + I2
    d22 = m2 lc2^2 + I2
    h = -m2 l1 lc2 sin q2,   C = [[h dq2, h dq2 + h dq1], [-h dq1, 0]]
    phi1 = (m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1 + q2),   phi2 = m2 lc2 g cos(q1 + q2)
"""
import pytest
import sympy

from helpers import derived
from symdyn.io.expressions import symbol

METHODS = ["lagrange", "jacobian", "newton-euler"]


def textbook(eom):
    m1, m2, l1, lc1, lc2, I1, I2, g = (symbol(s) for s in
                                       ("m1", "m2", "l1", "lc1", "lc2", "I1", "I2", "g"))
    q1, q2 = eom.q
    dq1, dq2 = eom.dq
    c2 = sympy.cos(q2)
    d11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2
    d12 = m2 * (lc2**2 + l1 * lc2 * c2) + I2
    d22 = m2 * lc2**2 + I2
    h = -m2 * l1 * lc2 * sympy.sin(q2)
    M = sympy.Matrix([[d11, d12], [d12, d22]])
    C = sympy.Matrix([[h * dq2, h * dq2 + h * dq1], [-h * dq1, 0]])
    G = sympy.Matrix([(m1 * lc1 + m2 * l1) * g * sympy.cos(q1) + m2 * lc2 * g * sympy.cos(q1 + q2),
                      m2 * lc2 * g * sympy.cos(q1 + q2)])
    return M, C, G


def is_zero(matrix):
    return all(sympy.simplify(sympy.expand_trig(entry)) == 0 for entry in matrix)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("part", ["M", "C", "g"])
def test_mass_coriolis_and_gravity(method, part):
    eom = derived("planar2r", method)
    expected = dict(zip(("M", "C", "g"), textbook(eom)))[part]
    assert is_zero(getattr(eom, part) - expected)


@pytest.mark.parametrize("method", METHODS)
def test_torque(method):
    eom = derived("planar2r", method)
    M, C, G = textbook(eom)
    tau = M * sympy.Matrix(eom.ddq) + C * sympy.Matrix(eom.dq) + G
    assert is_zero(eom.tau - tau)


def test_a_wrong_textbook_entry_is_caught():
    """The comparison can fail: perturb one term and it must."""
    eom = derived("planar2r", "lagrange")
    M, _, _ = textbook(eom)
    wrong = M.copy()
    wrong[0, 1] += symbol("I2") / 100
    assert not is_zero(eom.M - wrong)
