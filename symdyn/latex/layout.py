"""Layout of the document's display blocks: equations packed into rows, the constants.

Widths are estimated in letters (:func:`symdyn.latex.forms.visual_width`); a line holds
:data:`~symdyn.latex.forms.LINE` of them at 10 pt, :data:`SMALL_FONT` times as many in the
``\\small`` reference blocks (constants, intermediate quantities).
"""
from __future__ import annotations

from .forms import LINE, Term, break_lines, sum_chunks, visual_width

#: how much more a line of the \small reference blocks (intermediates) holds
SMALL_FONT = 1.08
#: one-line entries narrower than this (letters) are set several to a row
SHORT = 48


def packed_lines(equations, width: float = LINE, short: float = None) -> list:
    """The ``align*`` lines of several equations (each a list of lines, the first with
    ``&=``) in one environment: consecutive one-line equations narrower than
    :data:`SHORT` share a row, ``\\qquad`` apart, while the row fits ``width``."""
    rows = []
    current, used = None, 0.0
    short = SHORT if short is None else short
    for lines in equations:
        size = visual_width(lines[0])
        if len(lines) == 1 and size <= short:
            if current is not None and used + 4 + size <= width:
                current += r" \qquad " + lines[0].replace("&=", "=", 1)
                used += 4 + size
                continue
            if current is not None:
                rows.append([current])
            current, used = lines[0], size
            continue
        if current is not None:
            rows.append([current])
            current = None
        rows.append(lines)
    if current is not None:
        rows.append([current])
    out = []
    for lines in rows:
        out += lines
        out[-1] += r" \\"
    if out:
        out[-1] = out[-1][:-3]
    return out



def constant_lines(report, symbolic: bool):
    """``(environment, columns, lines, note)`` of the grouped-constants block (set
    ``\\small``): one constant a line with its expression in the link parameters (symbolic
    robots), else as many values a line as fit."""
    rows = []
    for constant in report.table.named:
        primitive = {monomial: value for monomial, value in constant.key}
        if any(any(m) for m in primitive):
            terms = report.writer.parameter_terms({m: v * constant.content
                                                   for m, v in primitive.items()})
        else:
            terms = [Term(constant.content)]
        rows.append((constant.latex, sum_chunks(terms, report.number_format)))
    if not rows:
        return "align*", 0, [], ""
    families = sorted({c.family for c in report.table.named}, reverse=True)
    names = {"inertial": r"inertial $\bar{I}_k$", "gravity": r"gravitational $\bar{g}_k$"}
    note = ("Every coefficient of a trigonometric monomial, named once ("
            + " and ".join(names[f] for f in families) + "); the entries below are written "
            "in them.")
    if symbolic:
        lines = []
        for name, chunks in rows:
            lines += break_lines(name, chunks)
            lines[-1] += r" \\"
        lines[-1] = lines[-1][:-3]
        return "align*", 0, lines, note
    lines = packed_lines([[f"{name} &= {''.join(chunks)}"] for name, chunks in rows],
                         LINE * SMALL_FONT, short=LINE)
    return "align*", 0, lines, note
