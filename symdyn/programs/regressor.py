"""The dynamic regressor Y(q, dq, ddq) with tau = Y beta, for parameters beta that tau is
linear in (inertia about the frame origin, first moments, masses, friction and rotor
inertias, as in ``benchmarks/puma560_symbolic_inertia.yaml``).

Y = d tau / d beta is formed by forward-mode differentiation of the customised
Newton–Euler program (:mod:`symdyn.programs.newton_euler`, without parameter
grouping): every assignment w = f(x_1, ..., x_m) gets, for each parameter p that reaches
it, dw/dp = sum_a df/dx_a dx_a/dp + df/dp, each named in a new program; kinematic
quantities carry no derivatives, so only the link forces and the backward recursion are
differentiated.  A derivative that still contains a parameter means tau is not linear in
it, and is refused.
"""
from __future__ import annotations

import sympy

from ..errors import SymdynError
from .newton_euler import newton_euler_program
from .program import Program
from ..model.mimic import refuse_mimic


def regressor_program(robot, q, dq, ddq, parameters, program: Program | None = None):
    """Y (n, len(parameters)) as a straight-line program.

    Parameters
    ----------
    robot : symdyn.model.Robot
    q, dq, ddq : sequences of sympy.Symbol, length n
    parameters : sequence of sympy.Symbol
        The parameters beta (each must enter tau linearly).

    Returns
    -------
    program : Program
    matrix : sympy.Matrix
        (n, P) in terms of the program's symbols; tau = matrix * beta.

    Raises
    ------
    SymdynError
        If tau is not linear in ``parameters``.
    """
    refuse_mimic(robot, "the regressor")
    parameters = list(parameters)
    wanted = set(parameters)
    torque_program, torques = newton_euler_program(robot, q, dq, ddq, group=False)
    program = program or Program("wy", [*q, *dq, *ddq, *parameters,
                                        *(s for s, _ in torque_program.assignments)])
    dependent = set(wanted)
    for symbol, value in torque_program.assignments:
        if value.free_symbols & dependent:
            dependent.add(symbol)
        else:
            program.assignments.append((symbol, value))     # kinematics: kept as is
    derivatives = {}

    def differentiate(expression):
        result = {}
        for atom in expression.free_symbols:
            if atom in wanted:
                result[atom] = result.get(atom, 0) + sympy.diff(expression, atom)
            elif atom in derivatives:
                partial = sympy.diff(expression, atom)
                for parameter, inner in derivatives[atom].items():
                    result[parameter] = result.get(parameter, 0) + partial * inner
        return {p: v for p, v in result.items() if v != 0}

    for symbol, value in torque_program.assignments:
        found = differentiate(value)
        if found:
            derivatives[symbol] = {p: program.name(v) for p, v in found.items()}
    matrix = sympy.zeros(robot.dof, len(parameters))
    for i, torque in enumerate(torques):
        for parameter, value in differentiate(sympy.sympify(torque)).items():
            matrix[i, parameters.index(parameter)] = value
    for value in [*(v for _, v in program.assignments), *matrix]:
        if value.free_symbols & dependent:
            raise SymdynError("tau is not linear in the parameters; a regressor needs "
                              "parameters that tau is linear in (inertia about the frame "
                              "origin, first moments, masses, friction, rotor inertias)")
    return program, matrix
