"""The LaTeX document of a small kinematic tree (model kind ``tree``): M(q) and g(q) in
closed form.

A tree's functions are straight-line programs (:mod:`symdyn.programs.tree_dynamics`:
the CRBA for M, the RNEA at v = a = 0 for g).  Here they are inlined
(:func:`symdyn.programs.program.inline`) into one expression per entry, read into the
ring of trigonometric polynomials the manipulator reports use
(:class:`~symdyn.latex.report.Report`: no sine squared, s² = 1 − c²; angle sums where they
shorten; grouped constants) and printed with the manipulator's M and g sections.

Coordinates are numbered from 1 in Pinocchio's order, q = (q_1, ..., q_nq); on a floating
base (q_1, q_2, q_3) is the base position and (q_4, q_5, q_6, q_7) its unit quaternion
(x, y, z, w), the joints following, and the rows of M and g are the velocity coordinates
v = (base linear and angular velocity in the base frame, joint velocities).

Refused with one line naming the robot and its size: a tree whose inlined M and g have
more than :data:`EXPRESSION_LIMIT` distinct subexpressions (their expansion would run to
thousands of pages, and take minutes), or whose expanded polynomials outgrow the report's
term budget.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy

from ..errors import SymdynError
from ..programs.program import Program, inline
from ..programs.tree_dynamics import crba_program, rnea_program
from ..symbolic.trigonometry import dag_size
from .document import _tex, gravity_section, inertia_section, render_document
from .forms import LINE
from .layout import SMALL_FONT, constant_lines, packed_lines
from .notation import Notation, RobotLatexPrinter
from .polynomials import NotTrigonometricPolynomial, TooManyTerms
from .report import Report

#: the most distinct subexpressions the inlined M and g may have together (the 7-joint
#: planar walker has about 250, a 12-joint quadruped on a free flyer about 40 times more)
EXPRESSION_LIMIT = 4000
TREE_ITEMS = ("M", "g")


@dataclass(frozen=True)
class TreeClosedForm:
    """M(q) and g(q) of a tree as expressions in q_1..q_nq (what :class:`Report` reads).

    Attributes
    ----------
    robot : TreeRobot
    q : tuple of sympy.Symbol
        ``q1 .. q{nq}`` (1-based, Pinocchio's order).
    M : sympy.Matrix
        (nv, nv).
    g : tuple of sympy.Expr
        (nv,).
    params : tuple of sympy.Symbol
    """

    robot: object
    q: tuple
    M: sympy.Matrix
    g: tuple
    params: tuple

    @property
    def dof(self) -> int:
        """The rows of M and g (nv)."""
        return len(self.g)


def closed_form(equations, limit: int = EXPRESSION_LIMIT) -> TreeClosedForm:
    """M and g of a tree's programs inlined, with q renamed q1..q{nq}.

    Raises
    ------
    SymdynError
        When the inlined expressions have more than ``limit`` distinct subexpressions.
    """
    robot = equations.robot
    reserved = [*equations.q, *equations.v, *equations.a, *equations.tau, *equations.params]
    zeros = [sympy.Integer(0)] * robot.nv
    mass_program, mass = crba_program(robot, equations.q, Program("wm", reserved))
    gravity_program, gravity = rnea_program(robot, equations.q, zeros, zeros,
                                            with_friction=False,
                                            program=Program("wg", reserved))
    size = dag_size(sympy.Tuple(*mass_program.assignments, *gravity_program.assignments))
    if size > 4 * limit:            # the inlined forms are larger still: do not build them
        _refuse(robot, f"more than {4 * limit} distinct subexpressions in its programs")
    entries = inline(mass_program.assignments, list(mass)) + inline(
        gravity_program.assignments, list(gravity))
    size = dag_size(sympy.Tuple(*entries))
    if size > limit:
        _refuse(robot, f"{size} distinct subexpressions in M and g, more than {limit}")
    renamed = tuple(sympy.Symbol(f"q{k + 1}", real=True) for k in range(robot.nq))
    entries = [sympy.sympify(e).xreplace(dict(zip(equations.q, renamed))) for e in entries]
    nv = robot.nv
    return TreeClosedForm(robot, renamed, sympy.Matrix(nv, nv, entries[:nv * nv]),
                          tuple(entries[nv * nv:]), tuple(equations.params))


def _refuse(robot, size: str):
    raise SymdynError(f"{robot.name}: too large for a LaTeX report ({size}); symdyn latex "
                      "prints M and g of small trees (a few joints per branch)")


def build_tree_report(equations, what=TREE_ITEMS, digits: int = 4, grouped: bool = True,
                      simplify: bool = True) -> tuple:
    """``(report, sections)`` of a tree's M and g (``what``: ``"M"``, ``"g"`` or both):
    every entry added, constants named; ``report.display(entry)`` equals the model
    through ``report.meaning()`` (as a manipulator's, :func:`symdyn.latex.build_report`).

    Raises
    ------
    SymdynError
        For another item, or a tree too large for a report (one line naming it and its size).
    """
    robot = equations.robot
    items = [item for item in what if item in TREE_ITEMS]
    unknown = [item for item in what if item not in TREE_ITEMS]
    if unknown or not items:
        raise SymdynError(f"{robot.name}: the LaTeX report of a tree has "
                          f"{' and '.join(TREE_ITEMS)} only (--what M,g), not "
                          f"{', '.join(unknown) or 'nothing'}")
    form = closed_form(equations)
    notation = Notation(form.q)
    printer = RobotLatexPrinter(notation, digits)
    try:
        report = Report(form, notation, printer, digits, grouped, simplify,
                        inertia="M" in items)
    except TooManyTerms as error:
        _refuse(robot, f"M and g have {error}")
    except NotTrigonometricPolynomial as error:
        raise SymdynError(f"{robot.name}: the LaTeX export needs entries that are "
                          f"polynomials in the sines and cosines of the joint angles "
                          f"({error})") from error
    sections = []
    if "M" in items:
        sections += inertia_section(report)
    if "g" in items:
        sections += gravity_section(report)
    report.finish()
    report.settle()
    return report, sections


def render_tree_latex(equations, what=TREE_ITEMS, fragment=False, simplify=True,
                      budget_seconds=60.0, max_terms=120, digits=4, grouped=True,
                      figure=None) -> str:
    """The LaTeX of a tree's M and g (see the module docstring and
    :func:`build_tree_report`); ``budget_seconds`` and ``max_terms`` do not apply."""
    report, sections = build_tree_report(equations, what, digits, grouped, simplify)
    return _render(report, sections, fragment, figure)


def _coordinates(robot) -> str:
    if not robot.floating:
        return (r"$q = (q_1, \dots, q_{%d})$ are the joint positions, $v = \dot{q}$" % robot.nq)
    return (r"$q = (q_1, \dots, q_{%d})$: $(q_1, q_2, q_3)$ the base position in the world, "
            r"$(q_4, q_5, q_6, q_7)$ its unit quaternion $(x, y, z, w)$, then the joints "
            r"$q_8, \dots$; the rows of $M$ and $g$ are the velocity coordinates $v$ (base "
            r"linear and angular velocity in the base frame, then the joint velocities), as "
            r"Pinocchio's free flyer" % robot.nq)


def _joint_rows(robot, printer, notation) -> list:
    offset = 7 if robot.floating else 0
    names = robot.body_names
    rows = []
    for k, (link, parent) in enumerate(zip(robot.links, robot.parents)):
        rows.append({
            "index": k + 1 + offset,
            "joint": link.name.replace("_", r"\_") if link.name else f"joint{k + 1}",
            "parent": names[parent + 1].replace("_", r"\_"),
            "type": link.joint,
            "axis": ", ".join(_tex(printer, notation, a) for a in link.axis),
            "mass": _tex(printer, notation, link.mass),
            "com": ", ".join(_tex(printer, notation, c) for c in link.com)})
    return rows


def _render(report, sections, fragment, figure) -> str:
    form = report.eom
    robot, notation, printer = form.robot, report.notation, report.printer
    printer.digits = report.number_format.digits
    rendered = [{"title": s.title, "note": s.note,
                 "lines": packed_lines([report.lines(e) for e in s.entries])}
                for s in sections]
    environment, columns, lines, note = constant_lines(report, bool(form.params))
    small = LINE * SMALL_FONT
    return render_document(
        "latex/tree.tex.jinja", robot, fragment, figure, dof=robot.dof, base=robot.base,
        base_name=robot.base_name.replace("_", r"\_"), coordinates=_coordinates(robot),
        gravity=", ".join(_tex(printer, notation, g) for g in robot.gravity),
        parameters=", ".join(printer.doprint(p) for p in form.params),
        joint_rows=_joint_rows(robot, printer, notation),
        legend=notation.legend(printer), digits=report.number_format.digits,
        sections=rendered, constant_lines=lines, constants_environment=environment,
        constants_note=note, constants_columns=columns,
        node_lines=packed_lines(report.node_equations(small), small))


__all__ = ["EXPRESSION_LIMIT", "TreeClosedForm", "build_tree_report", "closed_form",
           "render_tree_latex"]
