"""The LaTeX document of a quadrotor model: f(x, u) by rows, the mixer, hover, A and B."""
from __future__ import annotations

import sympy

from ..programs.optimisation import constants_to_floats
from .document import render_document
from .notation import Notation, RobotLatexPrinter
from .readable import Budget, _Renderer


QUADROTOR_SYMBOLS = {"x": "x", "y": "y", "z": "z", "phi": r"\phi", "theta": r"\theta",
                     "psi": r"\psi", "vx": "v_{x}", "vy": "v_{y}", "vz": "v_{z}", "p": "p",
                     "q": "q", "r": "r", "w1": r"\omega_{1}", "w2": r"\omega_{2}",
                     "w3": r"\omega_{3}", "w4": r"\omega_{4}", "T": "T",
                     "tau_x": r"\tau_{x}", "tau_y": r"\tau_{y}", "tau_z": r"\tau_{z}"}


def render_quadrotor_latex(model, what=(), fragment=False, simplify=True,
                           budget_seconds=60.0, max_terms=120, digits=4,
                           grouped=True, figure=None) -> str:
    """The LaTeX of a quadrotor model: f(x, u) by rows, the mixer, hover, A and B
    (``what`` and ``grouped`` apply to manipulators only)."""
    robot = model.robot
    notation = Notation(())
    for symbol in (*model.x, *model.u, *model.wrench):
        notation.latex[symbol] = QUADROTOR_SYMBOLS[symbol.name]
    printer = RobotLatexPrinter(notation, digits)
    renderer = _Renderer(model, notation, printer, Budget(budget_seconds), simplify,
                         max_terms)

    def show(expression):
        return constants_to_floats(sympy.sympify(expression))

    rate_names = [rf"\dot{{{QUADROTOR_SYMBOLS[s.name]}}}" for s in model.x]
    sections = [
        {"title": r"State equations $\dot{x} = f(x, u)$", "note": "",
         "entries": [renderer.entry(name, show(e)) for name, e in zip(rate_names, model.f)]},
        {"title": "Mixer", "note": r"$(T, \tau_x, \tau_y, \tau_z) = K\,(\omega_1^2, \dots, "
                                   r"\omega_4^2)$; entries not listed are zero.",
         "entries": [renderer.entry(f"K_{{{i + 1}{j + 1}}}", show(model.mixer[i, j]))
                     for i in range(4) for j in range(4) if model.mixer[i, j] != 0]},
        {"title": "Hover", "note": r"Rotor speeds (rad/s) with $f(x^*, u^*) = 0$ at "
                                   r"$x^* = 0$:",
         "entries": [renderer.entry(rf"\omega_{{{i + 1}}}^*", show(e))
                     for i, e in enumerate(model.hover_speeds)]},
        {"title": r"Linearisation at hover: $A = \partial f / \partial x$",
         "note": "Entries not listed are zero.",
         "entries": [renderer.entry(f"A_{{{i + 1},{j + 1}}}", show(model.A[i, j]))
                     for i in range(12) for j in range(12) if model.A[i, j] != 0]},
        {"title": r"Linearisation at hover: $B = \partial f / \partial u$",
         "note": "Entries not listed are zero.",
         "entries": [renderer.entry(f"B_{{{i + 1},{j + 1}}}", show(model.B[i, j]))
                     for i in range(12) for j in range(4) if model.B[i, j] != 0]},
    ]

    def tex(value):
        return printer.doprint(show(value))

    return render_document(
        "latex/quadrotor.tex.jinja", robot, fragment, figure,
        configuration=robot.configuration,
        directions=", ".join(str(d) for d in robot.rotor_directions),
        mass=tex(robot.mass), arm=tex(robot.arm_length), kf=tex(robot.thrust_coefficient),
        km=tex(robot.drag_coefficient), gravity=tex(robot.gravity),
        inertia="(" + ", ".join(tex(v) for v in robot.inertia) + ")", digits=digits,
        sections=sections)
