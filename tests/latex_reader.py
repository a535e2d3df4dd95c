"""A reader of symdyn's LaTeX equations, for tests: the printed text parsed back into
SymPy, so that what a reader sees is checked, not only the objects it was printed from.

The grammar is the small one the manipulator document uses: sums of products of numbers
(``0.25``, ``1.5 \\cdot 10^{-3}``, ``\\frac{1}{2}``), symbols (``\\bar{I}_{3}``, ``A_{5,2}``,
``s_{23}``, ``\\dot{q}_{2}``, parameters such as ``l_{c1}``), powers ``^{2}``, and
brackets ``( )``, ``\\bigl( \\bigr)``, ``\\Bigl( \\Bigr)``.
"""
from __future__ import annotations

import re

import sympy

_TOKEN = re.compile(r"""
    (?P<number>\d+(?:\.\d+)?(?:\s*\\cdot\s*10\^\{-?\d+\})?)
  | (?P<fraction>\\t?frac\{(?P<num>\d+)\}\{(?P<den>\d+)\})
  | (?P<open>\\[bB]igl\(|\()
  | (?P<close>\\[bB]igr\)|\))
  | (?P<power>\^\{(?P<exponent>\d+)\})
  | (?P<sign>[-+])
  | (?P<symbol>\\bar\{[Ig]\}_\{\d+\}|A_\{\d+,\d+\}|\\dot\{q\}_\{\d+\}|\\ddot\{q\}_\{\d+\}
              |[A-Za-z](?:'|)_\{[^{}]*\}|\\[A-Za-z]+(?:_\{[^{}]*\})?|[A-Za-z])
  | (?P<space>\s+)
""", re.X)


def tokens(text: str) -> list:
    out, position = [], 0
    while position < len(text):
        match = _TOKEN.match(text, position)
        if match is None:
            raise ValueError(f"cannot read {text[position:position + 30]!r}")
        position = match.end()
        kind = match.lastgroup
        if kind == "space":
            continue
        if kind in ("num", "den", "exponent"):
            kind = next(k for k in ("fraction", "power") if match.group(k))
        out.append((kind if kind not in ("num", "den") else "fraction", match))
    return out


def _number(match) -> sympy.Expr:
    text = match.group("number")
    if r"\cdot" in text:
        mantissa, exponent = re.match(r"([\d.]+)\s*\\cdot\s*10\^\{(-?\d+)\}", text).groups()
        return sympy.Rational(mantissa) * sympy.Integer(10) ** int(exponent)
    return sympy.Rational(text)


def parse(text: str, symbols: dict) -> sympy.Expr:
    """A printed sum as a SymPy expression; ``symbols`` maps LaTeX names to symbols."""
    items = [t for t in tokens(text)]
    position = 0

    def peek():
        return items[position] if position < len(items) else (None, None)

    def factor():
        nonlocal position
        kind, match = peek()
        position += 1
        if kind == "number":
            value = _number(match)
        elif kind == "fraction":
            value = sympy.Rational(int(match.group("num")), int(match.group("den")))
        elif kind == "symbol":
            name = match.group(0)
            if name not in symbols:
                raise KeyError(f"unknown symbol {name}")
            value = symbols[name]
        elif kind == "open":
            value = total()
            closing, _ = peek()
            assert closing == "close", text
            position += 1
        else:
            raise ValueError(f"unexpected {kind} in {text!r}")
        kind, match = peek()
        if kind == "power":
            position += 1
            value = value ** int(match.group("exponent"))
        return value

    def product():
        value = sympy.Integer(1)
        while peek()[0] in ("number", "fraction", "symbol", "open"):
            value = value * factor()
        return value

    def total():
        nonlocal position
        value = sympy.Integer(0)
        sign = 1
        if peek()[0] == "sign":
            sign = -1 if peek()[1].group(0) == "-" else 1
            position += 1
        value += sign * product()
        while peek()[0] == "sign":
            sign = -1 if peek()[1].group(0) == "-" else 1
            position += 1
            value += sign * product()
        return value

    result = total()
    assert position == len(items), f"unread rest in {text!r}"
    return result


def equations(document: str) -> dict:
    """``{left side: right side text}`` of every equation in the document's display
    environments after the definitions (packed rows and continuation lines joined)."""
    body = document.split(r"\subsection*{Definitions}", 1)[1]
    body = body.split(r"\end{align*}", 1)[1]            # the definitions themselves
    found = {}
    for environment in re.findall(r"\\begin\{(?:align\*|alignat\*)\}(?:\{\d\})?(.*?)\\end\{",
                                  body, re.S):
        current = None
        for row in re.split(r"\\\\\s*\n", environment.strip()):
            row = row.strip()
            if row.startswith(r"&\quad"):
                found[current] += " " + row[len(r"&\quad"):]
                continue
            for cell in re.split(r"&?\\qquad", row):
                left, _, right = cell.partition("=")
                current = left.replace("&", "").strip()
                found[current] = right.strip()
    return found
