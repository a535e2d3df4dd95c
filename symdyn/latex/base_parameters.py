"""The LaTeX sections of a manipulator's base parameters and base regressor (``--what
base``): each base parameter as its combination of standard parameters, and the nonzero
entries of Y_b(q, dq, ddq) with tau = Y_b beta_b."""
from __future__ import annotations

import sympy

from ..model.standard_parameters import parameter_kind, parameter_link
from ..programs.base_parameters import base_parameters
from ..programs.program import inline
from .readable import Budget, _Renderer, align_lines


def parameter_names_latex(notation, names) -> None:
    """``ZZR2`` -> \\mathrm{ZZR}_{2} (standard and base parameters, by name)."""
    for name in names:
        kind = parameter_kind(name)
        notation.latex[sympy.Symbol(name, real=True)] = \
            rf"\mathrm{{{kind}}}_{{{parameter_link(name)}}}"


def _decimals(expression):
    """Terminating fractions (0.4318^2 = 4661281/25000000) shown as decimals."""
    replacements = {}
    for number in expression.atoms(sympy.Rational):
        if number.is_Integer:
            continue
        denominator = int(number.q)
        for prime in (2, 5):
            while denominator % prime == 0:
                denominator //= prime
        if denominator == 1:
            replacements[number] = sympy.Float(number, 17)
    return expression.xreplace(replacements)


def base_sections(report) -> list:
    """The two sections of the base parameters and the base regressor, as ``(title, note,
    equations)`` with each equation a list of ``align*`` lines (the first with ``&=``)."""
    eom, notation, printer = report.eom, report.notation, report.printer
    renderer = _Renderer(eom, notation, printer, Budget(60.0), True, 120)
    base = base_parameters(eom.robot)
    parameter_names_latex(notation, (*base.standard.names, *base.names))
    equations = []
    for symbol, expression in zip(base.symbols, base.expressions):
        ordered = sympy.Add(*sympy.Add.make_args(_decimals(expression)), evaluate=False)
        equations.append(align_lines(printer.doprint(symbol), notation.display(ordered),
                                     printer))
    zero = ", ".join(rf"$\mathrm{{{parameter_kind(n)}}}_{{{parameter_link(n)}}}$"
                     for n in base.zero_columns)
    parameters = (
        f"Base parameters ({base.count} of {base.standard.count})",
        (r"Standard parameters of link $k$, in its frame: $\mathrm{XX}_k \dots "
         r"\mathrm{ZZ}_k$ the inertia tensor about the frame origin, "
         r"$\mathrm{MX}_k, \mathrm{MY}_k, \mathrm{MZ}_k$ the first moment "
         r"$m_k c_k$, $\mathrm{M}_k$ the mass, $\mathrm{IA}_k$ the rotor inertia at "
         r"the joint, $\mathrm{FV}_k, \mathrm{FC}_k$ viscous and Coulomb friction. "
         f"The base parameters are the combinations that the torques determine "
         f"(numeric rank {base.rank} of the regressor"
         + (", combinations exact" if base.exact else "") + ")."
         + (f" No effect on the torques: {zero}." if zero else "")),
        equations)
    matrix = base.base_regressor
    values = inline(base.assignments, list(matrix))
    columns = matrix.cols
    regressor = []
    for index, value in enumerate(values):
        value = sympy.sympify(value)
        if value == 0:
            continue
        i, j = divmod(index, columns)
        entry = renderer.entry(f"Y_{{{i + 1},{j + 1}}}", value)
        definitions = list(entry["definitions"])
        if definitions:
            definitions[-1] += r" \\"
        regressor.append(definitions + entry["lines"])
    order = ", ".join(printer.doprint(symbol) for symbol in base.symbols)
    regressor_section = (
        r"Base regressor $Y_b(q, \dot{q}, \ddot{q})$",
        (r"$\tau = Y_b\, \beta_b$ with $\beta_b = (" + order + r")^T$; entry "
         r"$Y_{i,j}$ multiplies the $j$-th base parameter in joint $i$'s torque. "
         "Entries not listed are zero."),
        regressor)
    return [parameters, regressor_section]
