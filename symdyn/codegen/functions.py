"""Which functions a generated module contains, and the expressions behind each.

A :class:`FunctionSpec` names a function, its input vectors (``q``, ``dq``, ``ddq``,
``tau``), and the matrix of expressions it returns.  ``fd`` is special: it evaluates the
lower triangle of M and h, then solves M ddq = tau - h by an in-place Cholesky
factorisation laid out by the template.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import sympy

from ..derivation.jacobian import potential_energy
from ..kinematics import chain_kinematics, forward_kinematics


@dataclass(frozen=True)
class FunctionSpec:
    """One generated function.

    Attributes
    ----------
    name : str
        ``M``, ``C``, ``g``, ``tau``, ``h``, ``fd``, ``fk``, ``friction`` or ``V``.
    inputs : tuple of str
        Names of the input vectors, in argument order (each of length n).
    shape : tuple of int
        Shape of the output, e.g. (n, n) or (n,) or (4, 4).
    expressions : tuple of sympy.Expr
        The output entries, row-major (for ``fd``: M's lower triangle then h).
    description : str
        One line for the header / docstring, with units.
    sizes : tuple of int
        Length of each input vector.
    assignments : tuple of (sympy.Symbol, sympy.Expr)
        A straight-line program the expressions refer to (empty for closed forms).
    block : symdyn.codegen.optimisation.Block or None
        The optimised code, where it was already made while choosing between forms.
    kind : {"plain", "fd", "rotor_speeds"}
        ``fd`` and ``rotor_speeds`` get extra code from the templates (Cholesky solve;
        clamping of negative w^2 and square roots).
    """

    name: str
    inputs: tuple
    shape: tuple
    expressions: tuple
    description: str
    sizes: tuple = ()
    kind: str = "plain"
    assignments: tuple = ()
    block: object = field(default=None, compare=False)

    @property
    def size(self) -> int:
        total = 1
        for extent in self.shape:
            total *= extent
        return total


def _entries(matrix) -> tuple:
    return tuple(sympy.sympify(x) for x in sympy.Matrix(matrix))


def lower_triangle(matrix) -> tuple:
    """Entries (i, j) with j <= i, row by row."""
    n = matrix.shape[0]
    return tuple(matrix[i, j] for i in range(n) for j in range(i + 1))


def christoffel_program(eom, program):
    """C(q, dq) as a program: each distinct non-zero Christoffel symbol c_ikm (k <= m) in
    its Pythagorean-reduced form is named once, then C_ik = sum_m c_ikm dq_m.

    Returns the program and the (n, n) matrix of expressions in its symbols."""
    from ..trigonometry import compact_forms
    n = eom.dof
    symbols = eom.christoffel
    keys = [(i, k, m) for i in range(n) for k in range(n) for m in range(k, n)
            if symbols[i][k][m] != 0]
    values = compact_forms([symbols[i][k][m] for i, k, m in keys])
    named = {key: program.name(value) for key, value in zip(keys, values)}

    def entry(i, k, m):
        return named.get((i, min(k, m), max(k, m)), 0)

    matrix = sympy.Matrix(n, n, lambda i, k: sum(
        (entry(i, k, m) * eom.dq[m] for m in range(n)), sympy.Integer(0)))
    return program, matrix


def coriolis_code(eom, reserved):
    """The optimised block of C: the smaller of the composite world-frame program
    (:func:`symdyn.derivation.lagrange_program.coriolis_program`) and the model's named,
    reduced Christoffel symbols (:func:`christoffel_program`).  The second is only
    optimised when its expression graph is smaller than the first one's code (its
    common-subexpression search is the slow part for large arms)."""
    from ..codegen.optimisation import optimise
    from ..codegen.program import Program
    from ..derivation.lagrange_program import coriolis_program
    from ..trigonometry import dag_size
    program, matrix = coriolis_program(eom.robot, eom.q, eom.dq, Program("wc", reserved))
    composite = optimise(list(matrix), assignments=program.assignments)
    size = composite.operation_counts()["total"]
    program, matrix = christoffel_program(eom, Program("wk", reserved))
    graph = dag_size(sympy.Tuple(*(v for _, v in program.assignments), *matrix))
    if graph > size:
        return composite
    closed = optimise(list(matrix), assignments=program.assignments)
    return closed if closed.operation_counts()["total"] < size else composite


def manipulator_functions(eom) -> list[FunctionSpec]:
    """The functions emitted for a manipulator (docs/DESIGN.md, "Generated code").

    Every function is a straight-line program: M and g are the Euler–Lagrange sums
    evaluated through composite pseudo-inertias
    (:mod:`symdyn.derivation.lagrange_program`); C is built from ``eom``'s Christoffel
    symbols, each named once, in Pythagorean-reduced form where that is smaller; tau and h
    come from the customised Newton–Euler recursion
    (:mod:`symdyn.derivation.newton_euler_program`); fd solves with M and h.  The backend
    checks compare each emitted function with the closed-form model and the numeric RNEA.
    """
    from ..codegen.program import Program
    from ..derivation.lagrange_program import gravity_program, mass_matrix_program
    from ..derivation.newton_euler_program import newton_euler_program
    n = eom.dof
    zeros = [sympy.Integer(0)] * n
    reserved = [*eom.q, *eom.dq, *eom.ddq, *eom.params]
    mass_program, mass_matrix = mass_matrix_program(eom.robot, eom.q, Program("wm", reserved))
    gravity_steps, gravity = gravity_program(eom.robot, eom.q, Program("wg", reserved))
    bias_program, h = newton_euler_program(eom.robot, eom.q, eom.dq, zeros,
                                           program=Program("wh", reserved))
    coriolis_block = coriolis_code(eom, reserved)
    torque_program, tau = newton_euler_program(eom.robot, eom.q, eom.dq, eom.ddq,
                                               program=Program("wt", reserved))
    pose = forward_kinematics(eom.robot, eom.q)
    specs = [
        FunctionSpec("M", ("q",), (n, n), _entries(mass_matrix),
                     "joint-space inertia matrix M(q), (n, n), kg m^2 / kg",
                     assignments=tuple(mass_program.assignments)),
        FunctionSpec("C", ("q", "dq"), (n, n), coriolis_block.outputs,
                     "Coriolis/centrifugal matrix C(q, dq) from Christoffel symbols, (n, n)",
                     block=coriolis_block),
        FunctionSpec("g", ("q",), (n,), _entries(gravity), "gravity torques g(q) = dV/dq, (n,)",
                     assignments=tuple(gravity_steps.assignments)),
        FunctionSpec("tau", ("q", "dq", "ddq"), (n,), _entries(tau),
                     "inverse dynamics tau = M ddq + C dq + g + friction (by the customised "
                     "Newton-Euler recursion), (n,), N m / N",
                     assignments=tuple(torque_program.assignments)),
        FunctionSpec("h", ("q", "dq"), (n,), _entries(h),
                     "bias forces h = C dq + g + friction, (n,)",
                     assignments=tuple(bias_program.assignments)),
        FunctionSpec("fd", ("q", "dq", "tau"), (n,),
                     lower_triangle(mass_matrix) + _entries(h),
                     "forward dynamics ddq = M^-1 (tau - h) by Cholesky, (n,)",
                     assignments=tuple(mass_program.assignments + bias_program.assignments)),
        FunctionSpec("fk", ("q",), (4, 4), _entries(pose),
                     "pose of the last link frame ^0T_n, (4, 4) row-major, m"),
        FunctionSpec("friction", ("dq",), (n,), _entries(eom.friction),
                     "joint friction Fv dq + Fc sign(dq), (n,)"),
        FunctionSpec("V", ("q",), (1,),
                     (potential_energy(eom.robot, chain_kinematics(eom.robot, eom.q)),),
                     "potential energy V(q) = -sum m_k g0 . p_ck, (1,), J"),
    ]
    from dataclasses import replace
    return [replace(spec, sizes=(n,) * len(spec.inputs),
                    kind="fd" if spec.name == "fd" else "plain") for spec in specs]


def quadrotor_functions(model) -> list[FunctionSpec]:
    """The functions emitted for a quadrotor: f, A_hover, B_hover, mixer, rotor_speeds,
    hover."""
    squared = sympy.Matrix([w ** 2 for w in model.u])
    inverse = model.mixer.inv()
    return [
        FunctionSpec("f", ("x", "u"), (12,), _entries(model.f),
                     "state derivative dx/dt = f(x, u), (12,)", sizes=(12, 4)),
        FunctionSpec("A_hover", (), (12, 12), _entries(model.A),
                     "A = df/dx at hover, (12, 12)"),
        FunctionSpec("B_hover", (), (12, 4), _entries(model.B),
                     "B = df/du at hover, (12, 4), per rad/s"),
        FunctionSpec("mixer", ("u",), (4,), _entries(model.mixer * squared),
                     "wrench [T, tau_x, tau_y, tau_z] from rotor speeds, (4,), N / N m",
                     sizes=(4,)),
        FunctionSpec("rotor_speeds", ("wrench",), (4,),
                     _entries(inverse * sympy.Matrix(model.wrench)),
                     "rotor speeds (rad/s) for a wrench [T, tau_x, tau_y, tau_z]; negative "
                     "squares are clamped to 0 and counted", sizes=(4,), kind="rotor_speeds"),
        FunctionSpec("hover", (), (4,), _entries(model.hover_speeds),
                     "rotor speeds at hover, (4,), rad/s"),
    ]
