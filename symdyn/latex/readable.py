"""SymPy simplification for reading (never used on the code path), within a time budget:
the quadrotor document's entries and :func:`reading_form`.

Per entry: expand and reduce sin² to 1 - cos² (so s² + c² = 1 cancels); where the result
is small enough, ``trigsimp`` it (which folds s1 c2 + c1 s2 into s12); collect the terms of τ by q̈ᵢ and q̇ᵢq̇ⱼ.  An
entry whose expansion stays longer than ``max_terms`` is shown through named
intermediate quantities instead (see :func:`intermediates`).
"""
from __future__ import annotations

import time

import sympy

from ..symbolic.trigonometry import dag_size, pythagorean_reduce
from .notation import Notation, RobotLatexPrinter

TRIGSIMP_TERMS = 16


class Budget:
    """A wall-clock allowance shared by all entries of one document."""

    def __init__(self, seconds: float):
        self.deadline = time.perf_counter() + seconds

    @property
    def left(self) -> bool:
        return time.perf_counter() < self.deadline


def readable(expression, budget: Budget, collect_by=(), simplify=True,
             max_terms: int = 300):
    """A reader-friendly form of ``expression`` (equal in value), or ``None`` when it
    stays over ``max_terms`` terms (show it with :func:`intermediates` then)."""
    expression = sympy.sympify(expression)
    if expression.is_Number:
        return expression
    if dag_size(expression) > 4 * max_terms:
        return None                       # its expansion would be far too long to read
    expanded = pythagorean_reduce(sympy.expand(expression))
    terms = len(sympy.Add.make_args(expanded))
    if simplify and terms <= TRIGSIMP_TERMS and budget.left:
        expanded = sympy.expand(sympy.trigsimp(expanded))
        terms = len(sympy.Add.make_args(expanded))
    if terms > max_terms:
        return None
    if collect_by:
        collected = sympy.collect(expanded, list(collect_by), evaluate=False)
        if len(collected) > 1 or sympy.Integer(1) not in collected:
            parts = []
            for key, coefficient in collected.items():
                if simplify and budget.left and len(sympy.Add.make_args(coefficient)) <= 12:
                    coefficient = sympy.factor_terms(coefficient)
                parts.append(sympy.Mul(coefficient, key, evaluate=False) if key != 1
                             else coefficient)
            return sympy.Add(*parts, evaluate=False)
    return sympy.factor_terms(expanded) if terms <= 12 else expanded


def intermediates(expression, prefix: str = "x"):
    """``(definitions, reduced)``: common subexpressions named x_1, x_2, ... and the entry
    written with them."""
    symbols = sympy.numbered_symbols(f"{prefix}__display", real=True)
    definitions, reduced = sympy.cse([expression], symbols=symbols, order="canonical")
    return definitions, reduced[0]


def _terms(printer, expression) -> list:
    """Printed terms of a sum in the printer's order, each with its sign: ``[(sign, text)]``."""
    if isinstance(expression, sympy.Add):
        ordered = (printer._as_ordered_terms(expression) if expression.is_commutative
                   and not getattr(expression, "_evaluate_false", False)
                   else list(expression.args))
    else:
        ordered = [expression]
    out = []
    for term in ordered:
        text = printer.doprint(term)
        if text.startswith("-"):
            out.append(("-", text[1:].lstrip()))
        else:
            out.append(("+", text))
    return out


def align_lines(left: str, expression, printer, width: int = 100) -> list:
    """Lines of an ``align*`` body: ``left &= ...``, broken after about ``width``
    characters of LaTeX; continuation lines start with ``&\\quad``."""
    terms = _terms(printer, expression)
    lines, current = [], ""
    for index, (sign, text) in enumerate(terms):
        piece = (f"-{text}" if sign == "-" else text) if index == 0 and not current and not lines \
            else f" {sign} {text}"
        if current and len(current) + len(piece) > width:
            lines.append(current)
            current = piece.strip() if piece.strip().startswith("-") else piece
        else:
            current += piece
    lines.append(current)
    body = [f"{left} &= {lines[0].strip()}"]
    body += [rf"&\quad {line.strip()}" for line in lines[1:]]
    return [line + r" \\" for line in body[:-1]] + [body[-1]]


class _Renderer:
    def __init__(self, eom, notation, printer, budget, simplify, max_terms):
        self.eom = eom
        self.notation = notation
        self.printer = printer
        self.budget = budget
        self.simplify = simplify
        self.max_terms = max_terms
        dq = getattr(eom, "dq", ())
        self.collect = list(getattr(eom, "ddq", ())) + [a * b for i, a in enumerate(dq)
                                                        for b in dq[i:]] + list(dq)
        self.intermediate_count = 0
        self.forms = {}

    def _name(self, symbol):
        self.intermediate_count += 1
        self.notation.latex[symbol] = f"x_{{{self.intermediate_count}}}"

    def _split_long_terms(self, named, reduced, width=100):
        """Name every sum inside a term that would not fit on a line, until all fit."""
        named = list(named)
        fresh = sympy.numbered_symbols("split__display", real=True)
        changed = True
        while changed:
            changed = False
            for index in range(len(named) + 1):
                value = reduced if index == len(named) else named[index][1]
                replacements = {}
                for term in sympy.Add.make_args(value):
                    if len(self.printer.doprint(self.notation.display(term))) <= width:
                        continue
                    for factor in sympy.Mul.make_args(term):
                        if isinstance(factor, sympy.Pow):
                            factor = factor.base
                        if isinstance(factor, sympy.Add) and factor not in replacements:
                            replacements[factor] = next(fresh)
                if not replacements:
                    continue
                changed = True
                new = value.xreplace(replacements)
                if index == len(named):
                    reduced = new
                else:
                    named[index] = (named[index][0], new)
                insert_at = min(index, len(named))
                for factor, symbol in replacements.items():
                    named.insert(insert_at, (symbol, factor))
                    insert_at += 1
                break
        return named, reduced

    def form(self, expression, collect=False):
        key = (expression, collect)
        if key not in self.forms:
            self.forms[key] = readable(expression, self.budget,
                                       self.collect if collect else (), self.simplify,
                                       self.max_terms)
        return self.forms[key]

    def is_zero(self, expression) -> bool:
        """Zero in its reading form (e.g. C_22 of the 2R arm)."""
        expression = sympy.sympify(expression)
        return expression == 0 or self.form(expression) == 0

    def entry(self, left: str, expression, collect=False, form=None):
        if form is None:
            form = self.form(expression, collect)
        definitions = []
        if form is None:
            named, reduced = intermediates(sympy.sympify(expression))
            named, reduced = self._split_long_terms(named, reduced)
            for symbol, value in named:
                self._name(symbol)
            for symbol, value in named:
                definitions += align_lines(self.notation.latex[symbol],
                                           self.notation.display(value), self.printer)
                definitions[-1] += r" \\"
            if definitions:
                definitions[-1] = definitions[-1][:-3]
            form = reduced
        else:
            named, form = self._split_long_terms([], form)
            for symbol, value in named:
                self._name(symbol)
                definitions += align_lines(self.notation.latex[symbol],
                                           self.notation.display(value), self.printer)
                definitions[-1] += r" \\"
            if definitions:
                definitions[-1] = definitions[-1][:-3]
        return {"lines": align_lines(left, self.notation.display(form), self.printer),
                "definitions": definitions}


def reading_form(eom, expression, collect: bool = False, simplify: bool = True,
                 budget_seconds: float = 30.0):
    """``(display, meaning, latex)``: the reading form of ``expression`` over display
    symbols, the map from each display symbol back to what it stands for, and its LaTeX.

    ``display.xreplace(meaning)`` equals ``expression`` in value; that is how the printed
    form is checked without parsing LaTeX.  ``display`` is ``None`` for an entry too long to
    show without intermediates.
    """
    notation = Notation(eom.q)
    printer = RobotLatexPrinter(notation)
    renderer = _Renderer(eom, notation, printer, Budget(budget_seconds), simplify, 120)
    form = renderer.form(sympy.sympify(expression), collect)
    if form is None:
        return None, {}, None
    display = notation.display(form)
    return display, dict(notation.meaning), printer.doprint(display)
