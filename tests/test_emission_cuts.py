"""Issue 27's third round of emission cuts give what the routes they replace give, piece by
piece (generated/ checks the bundled robots byte for byte)."""
import sympy

from symdyn.programs.newton_euler import newton_euler_program
from symdyn.programs.program import Program
from symdyn.symbolic.conventions import joint_symbols
from symdyn.symbolic.differentiation import sympy_derivative
from symdyn.symbolic.kinematics import chain_kinematics

from helpers import robot

x, y, z = sympy.symbols("x y z", real=True)


def _same(first, second) -> bool:
    """The same SymPy tree (not only equal): same structure, same argument order."""
    return sympy.srepr(first) == sympy.srepr(second)


def test_derivative_is_sympys_tree():
    cases = [x * y * sympy.cos(x + z), sympy.Rational(3, 7) * x ** 2 * y - sympy.sin(2 * x) * z,
             sympy.sqrt(x * x + y) / (1 + x), (x + y) ** 3 * sympy.Float(0.25), x ** y,
             sympy.sign(x) * y + 2 * x * sympy.sign(y), sympy.cos(x) * sympy.sin(x) * x,
             -x * (y - z), sympy.Integer(5), y, sympy.Abs(x) * y]
    for expression in cases:
        for variable in (x, y, z):
            assert _same(sympy_derivative(expression, variable),
                         sympy.diff(expression, variable)), (expression, variable)


def test_derivative_of_every_step_of_a_torque_program():
    """Every right-hand side of the Puma 560's Newton-Euler program, by every symbol in it
    (the calls dtau's reverse sweep makes), as SymPy's ``diff`` builds it."""
    model = robot("puma560")
    q, dq, ddq = joint_symbols(model.dof)
    program, torques = newton_euler_program(model, q, dq, ddq, program=Program("wt", q))
    checked = 0
    for _, value in program.assignments:
        for atom in sorted(value.free_symbols, key=str):
            assert _same(sympy_derivative(value, atom), sympy.diff(value, atom)), (value, atom)
            checked += 1
    assert checked > 500


def test_chain_kinematics_are_built_once_and_copied():
    """The second call reuses the first one's transforms, and a caller that changes its
    matrices changes nothing another caller sees."""
    model = robot("planar2r")
    q, _, _ = joint_symbols(model.dof)
    first = chain_kinematics(model, q)
    expected = [frame.copy() for frame in first.link_frames]
    first.link_frames[-1][0, 0] = sympy.Integer(7)
    second = chain_kinematics(model, q)
    assert second.link_frames == expected
    assert second.link_frames[-1] is not first.link_frames[-1]
    assert chain_kinematics(model, [0] * model.dof).link_frames[-1] != expected[-1]
