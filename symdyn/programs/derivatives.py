"""Analytic derivatives of straight-line programs: dtau/dq and dtau/d(dq) of the
customised Newton–Euler program, and the Jacobians of closed-form dynamics (a quadrotor's
f(x, u)).

A program is a list of assignments w = f(x_1, ..., x_m) (:mod:`symdyn.programs.program`);
its Jacobian is accumulated by the chain rule over the assignments, every new value named
in a new program so that nothing is expanded.  Two orders are offered:

- **reverse** (adjoint) mode, the default: from each output tau_i backwards, every
  assignment that tau_i depends on gets the adjoint  wbar_i = dtau_i/dw = sum over the
  uses u of w of  (du/dw) ubar_i,  and the gradient with respect to an input is the sum
  of its uses in the same way.  One sweep per *output* gives the derivatives with respect
  to q and dq together, and the inertia products of each link force are met once per
  output instead of once per input direction;
- **forward** (tangent) mode: every assignment gets dw/dv = sum_a df/dx_a dx_a/dv for
  each input v that reaches it (the method of :mod:`symdyn.programs.regressor`); kept as
  the independent route the tests compare with.

Operation counts of dtau (both matrices, after common subexpressions), reverse / forward:
Puma 560 1638 / 1991, Panda 4463 / 6024 (the forward program of the Panda's dense link
inertias also exceeds the instruction cache, about three times slower per call).

Non-smooth terms: ``sign(dq_k)`` of Coulomb friction has derivative zero away from
dq_k = 0 and is differentiated as a constant (SymPy's ``DiracDelta`` is dropped); viscous
friction Fv dq contributes Fv to dtau/d(dq).  Exactly at dq_k = 0 the torque is not
differentiable and the derivative returned is the one-sided limit without friction jump.
"""
from __future__ import annotations

import sympy

from ..symbolic.differentiation import sympy_derivative
from .newton_euler import newton_euler_program
from .program import Program

MODES = ("reverse", "forward")


def _partial(expression, atom):
    """d expression / d atom, with the derivative of ``sign`` taken as zero (what
    ``sympy.diff`` gives, by :func:`~symdyn.symbolic.differentiation.sympy_derivative`)."""
    value = sympy_derivative(expression, atom)
    if value.has(sympy.DiracDelta):
        value = value.replace(lambda node: isinstance(node, sympy.DiracDelta),
                              lambda node: sympy.Integer(0))
    return value


def _name(symbol) -> str:
    return symbol.name


def _active(assignments, variables) -> set:
    """The program symbols whose values depend on ``variables``."""
    active = set(variables)
    for symbol, value in assignments:
        if value.free_symbols & active:
            active.add(symbol)
    return active - set(variables)


def jacobian_program(assignments, outputs, variables, program: Program,
                     mode: str = "reverse"):
    """The Jacobian d outputs / d variables of a straight-line program, as a program.

    Parameters
    ----------
    assignments : sequence of (sympy.Symbol, sympy.Expr)
        The program, in dependency order (copied into ``program`` first).
    outputs : sequence of sympy.Expr
        Expressions in the program's symbols and the inputs.
    variables : sequence of sympy.Symbol
        The inputs to differentiate with respect to.
    program : Program
        Receives the assignments and the named derivative values; its names must not
        collide with the given program's.
    mode : {"reverse", "forward"}

    Returns
    -------
    program : Program
    matrix : sympy.Matrix
        (len(outputs), len(variables)), in terms of ``program``'s symbols.
    """
    if mode not in MODES:
        raise ValueError(f"unknown mode {mode!r}; expected one of {', '.join(MODES)}")
    assignments = [(symbol, sympy.sympify(value)) for symbol, value in assignments]
    outputs = [sympy.sympify(output) for output in outputs]
    variables = list(variables)
    program.assignments.extend(assignments)
    active = _active(assignments, variables)
    if mode == "reverse":
        return program, _reverse(assignments, outputs, variables, active, program)
    return program, _forward(assignments, outputs, variables, active, program)


def _reverse(assignments, outputs, variables, active, program) -> sympy.Matrix:
    """Vector adjoint mode: ``uses[w][i]`` collects the terms of d output_i / d w."""
    wanted = active | set(variables)
    uses = {}

    def push(expression, adjoints):
        for atom in sorted(expression.free_symbols & wanted, key=_name):
            partial = _partial(expression, atom)
            if partial == 0:
                continue
            partial = program.name(partial)
            terms = uses.setdefault(atom, {})
            for output, adjoint in adjoints.items():
                terms.setdefault(output, []).append(partial * adjoint)

    for index, output in enumerate(outputs):
        push(output, {index: sympy.Integer(1)})
    for symbol, value in reversed(assignments):
        terms = uses.pop(symbol, None)
        if not terms:
            continue
        adjoints = {output: program.name(sympy.Add(*parts)) for output, parts in terms.items()}
        adjoints = {output: adjoint for output, adjoint in adjoints.items() if adjoint != 0}
        if adjoints:
            push(value, adjoints)
    matrix = sympy.zeros(len(outputs), len(variables))
    for column, variable in enumerate(variables):
        for output, parts in uses.get(variable, {}).items():
            matrix[output, column] = sympy.Add(*parts)
    return matrix


def _forward(assignments, outputs, variables, active, program) -> sympy.Matrix:
    """Tangent mode: ``tangents[w][v]`` = dw/dv, named."""
    index = {variable: column for column, variable in enumerate(variables)}
    tangents = {}

    def differentiate(expression):
        result = {}
        for atom in sorted(expression.free_symbols, key=_name):
            if atom in index:
                result[atom] = result.get(atom, 0) + _partial(expression, atom)
            elif atom in tangents:
                partial = _partial(expression, atom)
                if partial == 0:
                    continue
                for variable, inner in tangents[atom].items():
                    result[variable] = result.get(variable, 0) + partial * inner
        return {variable: value for variable, value in result.items() if value != 0}

    for symbol, value in assignments:
        if symbol in active:
            found = differentiate(value)
            if found:
                tangents[symbol] = {v: program.name(x) for v, x in found.items()}
    matrix = sympy.zeros(len(outputs), len(variables))
    for row, output in enumerate(outputs):
        for variable, value in differentiate(output).items():
            matrix[row, index[variable]] = value
    return matrix


def torque_derivatives_program(robot, q, dq, ddq, program: Program | None = None,
                               torque: tuple | None = None, mode: str = "reverse"):
    """dtau/dq and dtau/d(dq) of the customised Newton–Euler program, as a program.

    tau(q, dq, ddq) = M(q) ddq + C(q, dq) dq + g(q) + Fv dq + Fc sign(dq); its derivative
    with respect to ddq is M and is not formed here.

    Parameters
    ----------
    robot : symdyn.model.Robot
    q, dq, ddq : sequences of sympy.Symbol, length n
    program : Program, optional
        Receives the result (a fresh one with prefix ``wd`` by default).
    torque : (assignments, torques), optional
        The tau program for these symbols if already built: the assignments of
        :func:`~symdyn.programs.newton_euler.newton_euler_program`'s program and its
        torques.
    mode : {"reverse", "forward"}

    Returns
    -------
    program : Program
    dtau_dq, dtau_dv : sympy.Matrix
        (n, n) each: entry (i, j) is dtau_i/dq_j, resp. dtau_i/dv_j with v = dq
        (Pinocchio's names; N m/rad, N m s/rad for revolute joints).
    """
    n = robot.dof
    if torque is None:
        steps, torques = newton_euler_program(robot, q, dq, ddq,
                                              program=Program("wt", [*q, *dq, *ddq]))
        torque = (steps.assignments, torques)
    assignments, torques = torque
    reserved = [*q, *dq, *ddq, *robot.parameters, *(s for s, _ in assignments)]
    program = program or Program("wd", reserved)
    program, matrix = jacobian_program(assignments, torques, [*q, *dq], program, mode)
    return program, matrix[:, :n], matrix[:, n:]


def expressions_program(expressions, prefix: str, reserved=()):
    """A straight-line program of closed-form ``expressions``: their common subexpressions
    named by ``sympy.cse`` (``prefix0``, ``prefix1``, ...), to be differentiated by
    :func:`jacobian_program`.

    Returns
    -------
    assignments : list of (sympy.Symbol, sympy.Expr)
    outputs : list of sympy.Expr
    """
    expressions = [sympy.sympify(e) for e in expressions]
    taken = {str(s) for s in reserved}
    for expression in expressions:
        taken |= {str(s) for s in expression.free_symbols}
    names = (sympy.Symbol(f"{prefix}{k}", real=True) for k in range(10 ** 9)
             if f"{prefix}{k}" not in taken)
    replacements, reduced = sympy.cse(expressions, symbols=names, order="none")
    return list(replacements), list(reduced)


def closed_form_jacobians(expressions, variables, prefix: str = "wj", reserved=()):
    """The Jacobian of closed-form ``expressions`` with respect to ``variables`` as a program
    (common subexpressions named first, then reverse mode).

    Returns
    -------
    program : Program
    matrix : sympy.Matrix
        (len(expressions), len(variables)).
    """
    assignments, outputs = expressions_program(expressions, prefix, reserved)
    program = Program(prefix + "d", [*reserved, *variables, *(s for s, _ in assignments)])
    return jacobian_program(assignments, outputs, variables, program)
