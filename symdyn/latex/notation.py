"""Reader's notation for LaTeX: q̇ as \\dot{q}_{i}, s_{12} for sin(q1 + q2), m_{2}, l_{c1}.

:func:`display_form` rewrites an expression over *display symbols* (one per shorthand) and
returns the symbol map, so that the printed form can be mapped back to the exact SymPy
expression (``display.xreplace(meaning)``) — the way tests check what is printed.
"""
from __future__ import annotations

import re

import sympy
from sympy.printing.latex import LatexPrinter

#: fractions whose denominator divides this (2, 3, 4, 6, 12) are printed as fractions
SMALL_DENOMINATORS = 12
_JOINT = re.compile(r"^(q|dq|ddq)(\d+)$")
_PARAMETER = re.compile(r"^([A-Za-z]+?)(\d+)(?:_([A-Za-z]+))?$")


def parameter_latex(name: str) -> str:
    """``m2`` → ``m_{2}``, ``lc1`` → ``l_{c1}``, ``I2_xx`` → ``I_{2,xx}``, ``g`` → ``g``."""
    match = _PARAMETER.match(name)
    if match and match.group(1) in _GREEK:
        letters, digits, suffix = match.groups()
        return rf"\{letters}_{{{digits}{',' + suffix if suffix else ''}}}"
    if match:
        letters, digits, suffix = match.groups()
        head, rest = letters[0], letters[1:]
        subscript = rest + digits + (f",{suffix}" if suffix else "")
        return f"{head}_{{{subscript}}}"
    if "_" in name:
        head, _, tail = name.partition("_")
        return f"{head}_{{{tail.replace('_', ',')}}}"
    if len(name) > 1 and name not in _GREEK:
        return rf"\mathit{{{name}}}"
    return rf"\{name}" if name in _GREEK else name


_GREEK = {"alpha", "beta", "gamma", "delta", "epsilon", "theta", "lambda", "mu", "nu", "rho",
          "sigma", "tau", "phi", "psi", "omega", "kappa", "eta", "zeta", "xi", "chi"}


def joint_latex(symbol: sympy.Symbol) -> str | None:
    match = _JOINT.match(symbol.name)
    if not match:
        return None
    kind, index = match.groups()
    return {"q": f"q_{{{index}}}", "dq": rf"\dot{{q}}_{{{index}}}",
            "ddq": rf"\ddot{{q}}_{{{index}}}"}[kind]


def _angle_indices(argument, joints: dict) -> list | None:
    """Indices i, j, ... when ``argument`` is q_i + q_j + ... (each once, coefficient 1)."""
    indices = []
    for term in sympy.Add.make_args(argument):
        if term in joints:
            indices.append(joints[term])
        else:
            return None
    if len(set(indices)) != len(indices):
        return None
    return sorted(indices)


class Notation:
    """Builds display symbols for trig shorthands and remembers what each means."""

    def __init__(self, q):
        self.joints = {symbol: index + 1 for index, symbol in enumerate(q)}
        self.q = tuple(q)
        self.wide = len(q) >= 10
        self.meaning: dict = {}        # display symbol -> expression it stands for
        self.latex: dict = {}          # display symbol -> LaTeX string
        self.angles: dict = {}         # shorthand symbol -> (1-based joints, offset)

    def _shorthand(self, function, indices, offset=0):
        letter = "s" if function is sympy.sin else "c"
        label = ",".join(map(str, indices)) if self.wide else "".join(map(str, indices))
        name = f"{letter}{'_'.join(map(str, indices))}__display"
        symbol = sympy.Symbol(name, real=True)
        if symbol not in self.meaning:
            argument = sympy.Add(*[q for q, i in self.joints.items() if i in indices], offset)
            self.meaning[symbol] = function(argument)
            self.latex[symbol] = f"{letter}_{{{label}}}"
            self.angles[symbol] = (tuple(indices), offset)
        return symbol

    def angle(self, function, joints, offset=0):
        """The shorthand s_{23} / c_{23} of sin/cos(θ_2 + θ_3) with θ_j = q_j + o_j:
        ``joints`` 0-based, ``offset`` = Σ o_j."""
        return self._shorthand(function, [j + 1 for j in joints], offset)

    def display(self, expression):
        """``expression`` with sin/cos of joint-angle sums replaced by display symbols."""
        replacements = {}
        for node in sympy.preorder_traversal(expression):
            if isinstance(node, (sympy.sin, sympy.cos)):
                indices = _angle_indices(node.args[0], self.joints)
                if indices is not None:
                    replacements[node] = self._shorthand(node.func, indices)
        return expression.xreplace(replacements)

    def legend(self, printer=None) -> list:
        """``[(latex, meaning latex)]`` of every shorthand used, in a stable order."""
        rows = []
        for symbol in sorted(self.angles, key=lambda s: (self.latex[s][0], len(s.name),
                                                         s.name)):
            function = "\\sin" if self.latex[symbol].startswith("s") else "\\cos"
            indices, offset = self.angles[symbol]
            inner = " + ".join(f"q_{{{i}}}" for i in indices)
            if offset != 0:
                text = printer.doprint(offset) if printer is not None else sympy.latex(offset)
                inner += f" - {text[1:].lstrip()}" if text.startswith("-") else f" + {text}"
            rows.append((self.latex[symbol], f"{function}({inner})"))
        return rows


class RobotLatexPrinter(LatexPrinter):
    """LaTeX with the notation above; floats shown to ``digits`` significant digits."""

    def __init__(self, notation: Notation, digits: int = 6):
        super().__init__({"mul_symbol": None, "fold_short_frac": True})
        self.notation = notation
        self.digits = digits

    def _print_Symbol(self, expression, style="plain"):
        shorthand = self.notation.latex.get(expression)
        if shorthand is not None:
            return shorthand
        joint = joint_latex(expression)
        if joint is not None:
            return joint
        return parameter_latex(expression.name)

    def doprint(self, expression, *args, **kwargs):
        """LaTeX of ``expression``; exact decimals (rationals such as 2159/5000, which is how
        robot files' numbers are carried, :mod:`symdyn.model.exact`) are shown as decimals,
        small fractions (halves ... twelfths) as fractions."""
        expression = sympy.sympify(expression)
        decimals = {r: sympy.Float(r, 17) for r in expression.atoms(sympy.Rational)
                    if not r.is_Integer and SMALL_DENOMINATORS % r.q != 0}
        if decimals:
            expression = expression.xreplace(decimals)
        return super().doprint(expression, *args, **kwargs)

    def _print_Float(self, expression):
        value = float(expression)
        text = f"{value:.{self.digits}g}"
        if "e" in text:
            mantissa, exponent = text.split("e")
            return rf"{mantissa} \cdot 10^{{{int(exponent)}}}"
        return text

    def _print_sign(self, expression):
        return rf"\operatorname{{sgn}}\left({self._print(expression.args[0])}\right)"
