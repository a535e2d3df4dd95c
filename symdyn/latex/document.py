"""The LaTeX document of a manipulator's equations (or a fragment to ``\\input``).

The document has the model (joint table, link parameters), the grouped constants, and one
section per requested item.  Sections are listed once, in :data:`SECTIONS` (item, builder):
a builder adds its entries to the :class:`~symdyn.latex.report.Report` and returns its
section(s); a new section (say, base parameters) is one function and one row there.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field
from functools import lru_cache

import jinja2
import sympy

from ..codegen.templates import preamble, templates_folder
from ..errors import SymdynError
from ..symbolic.kinematics import forward_kinematics
from ..model.mimic import refuse_mimic
from .base_parameters import base_sections as base_parameter_sections
from .forms import LINE, Factor
from .layout import SMALL_FONT, constant_lines, packed_lines
from .notation import Notation, RobotLatexPrinter
from .polynomials import NotTrigonometricPolynomial, TooManyTerms
from .report import Part, Report

log = logging.getLogger(__name__)

ITEMS = ("M", "C", "g", "tau", "christoffel", "fk", "base")
DEFAULT_ITEMS = ("M", "C", "g")
DEFAULT_DIGITS = 4


@lru_cache(maxsize=1)
def latex_environment() -> jinja2.Environment:
    """The jinja2 environment of the LaTeX templates (``<% %>``, ``<< >>`` delimiters)."""
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(templates_folder())),
        undefined=jinja2.StrictUndefined,
        block_start_string="<%", block_end_string="%>", variable_start_string="<<",
        variable_end_string=">>", comment_start_string="<#", comment_end_string="#>",
        trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True, autoescape=False)


def render_document(template: str, robot, fragment: bool, figure, **fields) -> str:
    """The LaTeX ``template`` rendered for ``robot`` with what every document has (the
    preamble, ``fragment``, the robot's name, ``figure`` and its caption) and ``fields``."""
    return latex_environment().get_template(template).render(
        preamble=preamble(template, robot.hash()), fragment=fragment,
        name_tex=robot.name.replace("_", r"\_"), figure=figure, figure_caption=FIGURE_CAPTION,
        **fields)


@dataclass
class Section:
    """A titled list of entries (``Entry`` objects of the report), and of ``equations``
    already set as ``align*`` lines (each a list, the first line with ``&=``) by sections
    whose entries are not trigonometric polynomials of the report (base parameters)."""

    title: str
    note: str
    entries: list = field(default_factory=list)
    equations: list = field(default_factory=list)


def _index(*indices, wide: bool) -> str:
    return ",".join(str(i + 1) for i in indices) if wide else \
        "".join(str(i + 1) for i in indices)


def _velocity(report, j) -> Factor:
    return Factor(rf"\dot{{q}}_{{{j + 1}}}", report.eom.dq[j], (4, j, 0))


def _squared_velocity(report, j) -> Factor:
    return Factor(rf"\dot{{q}}_{{{j + 1}}}^{{2}}", report.eom.dq[j] ** 2, (4, j, 0))


def _acceleration(report, j) -> Factor:
    return Factor(rf"\ddot{{q}}_{{{j + 1}}}", report.eom.ddq[j], (4, j, 1))


def inertia_section(report) -> list:
    n, wide = report.n, report.n >= 10
    section = Section("Inertia matrix $M(q)$",
                      r"$M$ is symmetric: $M_{ji} = M_{ij}$; the upper triangle is shown, and "
                      r"entries not listed are zero.")
    for i in range(n):
        for j in range(i, n):
            entry = report.add(f"M_{{{_index(i, j, wide=wide)}}}",
                               [Part(report.best(report.M[i, j]), "inertial")],
                               key=("M", i, j), scope="M")
            if entry:
                section.entries.append(entry)
    return [section]


def coriolis_section(report) -> list:
    """C q̇ = B(q)[q̇q̇] + C'(q)[q̇²] (Craig; Armstrong, Khatib and Burdick 1986)."""
    n, wide = report.n, report.n >= 10
    coriolis = Section(r"Coriolis terms $B(q)$",
                       r"$C(q, \dot{q})\,\dot{q} = B(q)\,[\dot{q}\dot{q}] + "
                       r"C'(q)\,[\dot{q}^2]$ with $[\dot{q}\dot{q}] = (\dot{q}_1\dot{q}_2, "
                       r"\dot{q}_1\dot{q}_3, \dots, \dot{q}_{n-1}\dot{q}_n)^T$ and "
                       r"$[\dot{q}^2] = (\dot{q}_1^2, \dots, \dot{q}_n^2)^T$: "
                       r"$b_{ijk}$ ($j < k$) multiplies $\dot{q}_j \dot{q}_k$ in $\tau_i$, "
                       r"$b_{ijk} = 2 c_{ijk}$.  Entries not listed are zero.")
    centrifugal = Section(r"Centrifugal terms $C'(q)$",
                          r"$C'_{ij} = c_{ijj}$ multiplies $\dot{q}_j^2$ in $\tau_i$.  "
                          r"Entries not listed are zero.")
    for i in range(n):
        for j in range(n):
            for k in range(j + 1, n):
                polynomial = report.best(report.christoffel(i, j, k) * 2)
                entry = report.add(f"b_{{{_index(i, j, k, wide=wide)}}}",
                                   [Part(polynomial, "inertial")], key=("b", i, j, k),
                                   scope="b")
                if entry:
                    coriolis.entries.append(entry)
    for i in range(n):
        for j in range(n):
            entry = report.add(f"C'_{{{_index(i, j, wide=wide)}}}",
                               [Part(report.best(report.christoffel(i, j, j)), "inertial")],
                               key=("C'", i, j), scope="C'")
            if entry:
                centrifugal.entries.append(entry)
    return [section for section in (coriolis, centrifugal) if section.entries]


def christoffel_section(report) -> list:
    n, wide = report.n, report.n >= 10
    section = Section(r"Christoffel matrix $C(q, \dot{q})$",
                      r"$C_{ij} = \sum_k c_{ijk} \dot{q}_k$; entries not listed are zero.")
    for i in range(n):
        for j in range(n):
            parts = [Part(report.best(report.christoffel(i, j, k)), "inertial",
                          [_velocity(report, k)]) for k in range(n)]
            entry = report.add(f"C_{{{_index(i, j, wide=wide)}}}", parts, key=("C", i, j))
            if entry:
                section.entries.append(entry)
    return [section]


def gravity_section(report) -> list:
    n, wide = report.n, report.n >= 10
    section = Section("Gravity torques $g(q)$", "Entries not listed are zero.")
    for i in range(n):
        entry = report.add(f"g_{{{_index(i, wide=wide)}}}",
                           [Part(report.best(report.g[i]), "gravity")], key=("g", i),
                           scope="g")
        if entry:
            section.entries.append(entry)
    return [section]


def torque_section(report) -> list:
    eom, n = report.eom, report.n
    section = Section(r"Joint torques $\tau$",
                      r"Collected by $\ddot{q}_j$, $\dot{q}_j \dot{q}_k$ and "
                      r"$\dot{q}_j^2$.")
    for i in range(n):
        parts = [Part(report.best(report.M[i, j]), "inertial", [_acceleration(report, j)])
                 for j in range(n)]
        parts += [Part(report.best(report.christoffel(i, j, k) * 2), "inertial",
                       [_velocity(report, j), _velocity(report, k)])
                  for j in range(n) for k in range(j + 1, n)]
        parts += [Part(report.best(report.christoffel(i, j, j)), "inertial",
                       [_squared_velocity(report, j)]) for j in range(n)]
        parts.append(Part(report.best(report.g[i]), "gravity"))
        friction = sympy.sympify(eom.friction[i])
        entry = report.add(rf"\tau_{{{i + 1}}}", parts,
                           report.printer.doprint(friction) if friction != 0 else "",
                           friction, key=("tau", i))
        if entry is None:
            entry = report.add(rf"\tau_{{{i + 1}}}", [], "0", key=("tau", i))
        section.entries.append(entry)
    return [section]


def pose_section(report) -> list:
    section = Section(r"Pose of the tool frame" if report.eom.robot.tool is not None else
                      r"Pose of the last link ${}^0T_n$",
                      r"Rows 1--3 of the $4 \times 4$ transform; entries not listed are zero.")
    for (i, j), polynomial in zip(((i, j) for i in range(3) for j in range(4)),
                                  report.extra):
        entry = report.add(f"T_{{{i + 1}{j + 1}}}", [Part(report.best(polynomial), None)],
                           key=("T", i, j), scope="T")
        if entry:
            section.entries.append(entry)
    return [section]


def base_sections(report) -> list:
    """Base parameters and the base regressor (``--what base``)."""
    return [Section(title, note, equations=equations)
            for title, note, equations in base_parameter_sections(report)]


#: the document's sections in order: (item of ``what``, builder)
SECTIONS = (("M", inertia_section), ("C", coriolis_section),
            ("christoffel", christoffel_section), ("g", gravity_section),
            ("tau", torque_section), ("fk", pose_section), ("base", base_sections))


def _tex(printer, notation, value) -> str:
    return printer.doprint(notation.display(sympy.sympify(value)))


def _triple(printer, notation, values) -> str:
    return ", ".join(_tex(printer, notation, v) for v in values)


def build_report(eom, what=DEFAULT_ITEMS, digits: int = DEFAULT_DIGITS, grouped: bool = True,
                 simplify: bool = True):
    """``(report, sections)`` of a manipulator: every requested entry added, constants
    named.  The printed equations are ``report.lines(entry)``; their display expressions
    ``report.display(entry)`` equal the model through ``report.meaning()``."""
    for item in what:
        if item not in ITEMS:
            raise SymdynError(f"unknown item {item!r}; choose from {', '.join(ITEMS)}")
    notation = Notation(eom.q)
    printer = RobotLatexPrinter(notation, digits)
    extra = ()
    if "fk" in what:
        pose = forward_kinematics(eom.robot, eom.q)
        extra = [pose[i, j] for i in range(3) for j in range(4)]
    inertia = any(item in what for item in ("M", "C", "christoffel", "tau"))
    report = Report(eom, notation, printer, digits, grouped, simplify, extra, inertia=inertia)
    sections = []
    for item, builder in SECTIONS:
        if item in what:
            sections += builder(report)
    report.finish()
    report.settle()
    return report, sections


def render_manipulator_latex(eom, what=DEFAULT_ITEMS, fragment: bool = False,
                             simplify: bool = True, budget_seconds: float = 60.0,
                             max_terms: int = 120, digits: int = DEFAULT_DIGITS,
                             grouped: bool = True, figure: str | None = None) -> str:
    """The LaTeX text of a manipulator's equations (see :func:`symdyn.latex.render_latex`)."""
    refuse_mimic(eom.robot, "the LaTeX export")
    try:
        report, sections = build_report(eom, what, digits, grouped, simplify)
    except NotTrigonometricPolynomial as error:
        raise SymdynError(f"{eom.robot.name}: the LaTeX export needs entries that are "
                          f"polynomials in the sines and cosines of the joint angles "
                          f"({error})") from error
    except TooManyTerms as error:
        raise SymdynError(f"{eom.robot.name}: its equations have {error}, too many for a "
                          f"report (thousands of pages); give some free parameters numbers "
                          f"in the robot file, or ask for less (--what g)") from error
    return render_report(report, sections, fragment, figure)


#: the caption of ``--figure``'s picture
FIGURE_CAPTION = (r"The robot at rest ($q = 0$): joint axes (orange), frames ($x, y, z$ red, "
                  r"green, blue), centres of mass (black dots); drawn by \texttt{symdyn}.")


def render_report(report, sections, fragment: bool = False, figure: str | None = None) -> str:
    """The document (or fragment) of a built report (:func:`build_report`); ``figure``: a
    picture file (path relative to the document) of the robot at rest, included as a
    figure."""
    eom = report.eom
    notation, printer = report.notation, report.printer
    digits = report.number_format.digits
    printer.digits = digits               # tables and legend as the equations
    rendered = [{"title": s.title, "note": s.note,
                 "lines": packed_lines([report.lines(e) for e in s.entries] + s.equations)}
                for s in sections]
    robot = eom.robot
    n = eom.dof
    modified = robot.convention == "modified"
    tables = _parameter_tables(eom, printer, notation)
    convention_text, transform = _convention(modified, bool(tables["dh_rows"]),
                                             bool(tables["frame_rows"]))
    mounting = _mounting(robot, printer, notation)
    environment, columns, lines, note = constant_lines(report, bool(eom.params))
    small = LINE * SMALL_FONT                # the reference blocks are set \small
    node_lines = packed_lines(report.node_equations(small), small)
    return render_document(
        "latex/document.tex.jinja", robot, fragment, figure,
        robot_kind="Serial manipulator", dof=n, convention_text=convention_text,
        transform=transform,
        gravity="(" + ", ".join(_tex(printer, notation, g) for g in robot.gravity) + ")",
        parameters=", ".join(printer.doprint(p) for p in eom.params),
        a_header="a_{i-1}" if modified else "a_i",
        alpha_header=r"\alpha_{i-1}" if modified else r"\alpha_i",
        mounting=mounting, **tables,
        method={"lagrange": "Euler--Lagrange (matrix form)", "jacobian": "Jacobian Lagrangian",
                "newton-euler": "Newton--Euler"}[eom.method],
        legend=notation.legend(printer), digits=digits, sections=rendered,
        constant_lines=lines, constants_environment=environment, constants_note=note,
        constants_columns=columns,
        node_lines=node_lines, velocity_terms=any(
            s.title.startswith(("Coriolis", "Centrifugal", "Christoffel", "Joint torques"))
            for s in sections))


def _parameter_tables(eom, printer, notation) -> dict:
    """The rows of the document's tables: DH rows, general joint frames, link inertial data
    and friction (empty when no link has any), each entry printed."""
    robot = eom.robot
    dh_rows, frame_rows, link_rows, friction_rows = [], [], [], []

    def tex(value):
        return _tex(printer, notation, value)

    def triple(values):
        return _triple(printer, notation, values)

    for index, link in enumerate(robot.links, start=1):
        if link.is_general:
            frame_rows.append({"index": index, "joint": link.joint,
                               "xyz": triple(link.origin.xyz), "rpy": triple(link.origin.rpy),
                               "axis": triple(link.axis)})
        else:
            q = eom.q[index - 1]
            dh_rows.append({"index": index, "joint": link.joint, "a": tex(link.a),
                            "alpha": tex(link.alpha),
                            "d": tex(link.d + (0 if link.is_revolute else q)),
                            "theta": tex(link.theta + (q if link.is_revolute else 0))})
        link_rows.append({"index": index, "mass": tex(link.mass),
                          "com": [tex(c) for c in link.com],
                          "inertia": [tex(c) for c in link.inertia]})
        friction_rows.append({"index": index, "viscous": tex(link.viscous),
                              "coulomb": tex(link.coulomb),
                              "motor": tex(link.reflected_motor_inertia)})
    has_friction = any(link.viscous != 0 or link.coulomb != 0 or link.motor_inertia != 0
                       for link in robot.links)
    return {"dh_rows": dh_rows, "frame_rows": frame_rows, "link_rows": link_rows,
            "friction_rows": friction_rows if has_friction else []}


def _convention(modified: bool, dh_rows: bool, frame_rows: bool) -> tuple:
    """The sentence naming the robot's joint conventions and the DH transform ("" when
    every joint is in general frames)."""
    convention_text = ("modified (Craig) Denavit--Hartenberg parameters:" if modified else
                       "standard Denavit--Hartenberg parameters:")
    transform = (r"{}^{i-1}T_i = R_x(\alpha_{i-1})\, T_x(a_{i-1})\, R_z(\theta_i)\, T_z(d_i)"
                 if modified else
                 r"{}^{i-1}T_i = R_z(\theta_i)\, T_z(d_i)\, T_x(a_i)\, R_x(\alpha_i)")
    if frame_rows:
        general_text = (r"joint frames: ${}^{i-1}T_i = T(x, y, z)\, R_z(\psi)\, R_y(\vartheta)"
                        r"\, R_x(\varphi)\, X_i(q_i)$, $X_i$ the rotation about (translation "
                        r"along) the unit axis $a_i$ of frame $i$")
        convention_text = (general_text + "." if not dh_rows else
                           convention_text[:-1] + "; and " + general_text + ":")
        transform = transform if dh_rows else ""
    return convention_text, transform


def _mounting(robot, printer, notation) -> list:
    """Sentences giving the base and tool transforms, where the robot has them."""
    mounting = []
    for label, origin in (("Base frame in the world frame", robot.base),
                          ("Tool frame in the last link frame", robot.tool)):
        if origin is not None:
            xyz, rpy = (_triple(printer, notation, v) for v in (origin.xyz, origin.rpy))
            mounting.append(f"{label}: $T({xyz})$, "
                            rf"$(\varphi, \vartheta, \psi) = ({rpy})$.")
    return mounting
