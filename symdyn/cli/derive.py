"""``symdyn derive``: the closed-form model as text or JSON."""
from __future__ import annotations

import json

import click

from .. import registry
from ..errors import SymdynError, bounded_repr
from .common import (load_model, main, method_option, output_file, robot_options,
                     write_or_print)

ITEMS = ("M", "C", "g", "tau", "christoffel", "friction")


def _items(text):
    items = [w.strip() for w in text.split(",") if w.strip()]
    for item in items:
        if item not in ITEMS:
            raise SymdynError(f"--what: unknown item {bounded_repr(item)} "
                              f"(choose from {', '.join(ITEMS)})")
    return items


def report_manipulator(robot, method, what, as_json) -> str:
    """M, C, g, tau (``what``) of a manipulator as text lines or a JSON document."""
    import sympy
    from ..symbolic.derivation import derive as derive_equations
    items = _items(what)
    eom = derive_equations(robot, method, show_progress=True)
    entries = {}
    for item in items:
        if item == "christoffel":
            n = eom.dof
            entries[item] = [[[sympy.sstr(eom.christoffel[i][j][k]) for k in range(n)]
                              for j in range(n)] for i in range(n)]
        else:
            matrix = getattr(eom, item)
            if matrix.shape[1] == 1:
                entries[item] = [sympy.sstr(x) for x in matrix]
            else:
                entries[item] = [[sympy.sstr(x) for x in row] for row in matrix.tolist()]
    if as_json:
        document = {"robot": robot.name, "method": method, "dof": eom.dof,
                    "q": [s.name for s in eom.q], "dq": [s.name for s in eom.dq],
                    "ddq": [s.name for s in eom.ddq], "params": [s.name for s in eom.params],
                    "convention": "tau = M ddq + C dq + g + friction", **entries,
                    "seconds": round(eom.timings["derive"], 3)}
        return json.dumps(document, indent=1) + "\n"
    lines = [f"# {robot.name}: {eom.dof} DOF, method {method}, "
             f"derived in {eom.timings['derive']:.2f} s",
             "# tau = M(q) ddq + C(q, dq) dq + g(q) + friction(dq)"]
    for item in items:
        value = entries[item]
        if item == "christoffel":
            for i, plane in enumerate(value):
                for j, row in enumerate(plane):
                    for k, entry in enumerate(row):
                        if entry != "0" and k >= j:
                            lines.append(f"c[{i + 1},{j + 1},{k + 1}] = {entry}")
        elif isinstance(value[0], list):
            for i, row in enumerate(value):
                for j, entry in enumerate(row):
                    if entry != "0" and not (item == "M" and j < i):
                        lines.append(f"{item}[{i + 1},{j + 1}] = {entry}")
        else:
            for i, entry in enumerate(value):
                lines.append(f"{item}[{i + 1}] = {entry}")
    return "\n".join(lines) + "\n"


def report_quadrotor(quadrotor, method, what, as_json) -> str:
    """f(x, u), the mixer, hover and A, B of a quadrotor (``method``, ``what`` unused)."""
    import sympy
    from ..symbolic.derivation import derive as derive_equations
    model = derive_equations(quadrotor)

    def strings(matrix):
        return [[sympy.sstr(x) for x in row] for row in matrix.tolist()]

    if as_json:
        document = {"robot": quadrotor.name, "kind": "quadrotor",
                    "x": [s.name for s in model.x], "u": [s.name for s in model.u],
                    "params": [s.name for s in model.params],
                    "f": [sympy.sstr(e) for e in model.f], "mixer": strings(model.mixer),
                    "hover_speeds": [sympy.sstr(e) for e in model.hover_speeds],
                    "A": strings(model.A), "B": strings(model.B)}
        return json.dumps(document, indent=1) + "\n"
    lines = [f"# {quadrotor.name}: quadrotor ({quadrotor.configuration}), state "
             f"{', '.join(s.name for s in model.x)}; input "
             f"{', '.join(s.name for s in model.u)}"]
    lines += [f"d{name}/dt = {sympy.sstr(e)}" for name, e in zip(
        [s.name for s in model.x], model.f)]
    lines += [f"mixer[{i + 1},{j + 1}] = {sympy.sstr(model.mixer[i, j])}"
              for i in range(4) for j in range(4)]
    lines += [f"hover w{i + 1} = {sympy.sstr(e)}" for i, e in enumerate(model.hover_speeds)]
    lines += [f"A[{i + 1},{j + 1}] = {sympy.sstr(model.A[i, j])}" for i in range(12)
              for j in range(12) if model.A[i, j] != 0]
    lines += [f"B[{i + 1},{j + 1}] = {sympy.sstr(model.B[i, j])}" for i in range(12)
              for j in range(4) if model.B[i, j] != 0]
    return "\n".join(lines) + "\n"


registry.register("manipulator", report=report_manipulator)
registry.register("quadrotor", report=report_quadrotor)


@main.command()
@click.argument("robot")
@robot_options
@method_option
@click.option("--json", "as_json", is_flag=True, help="Machine-readable output.")
@click.option("--text", "as_text", is_flag=True, help="Readable output (the default).")
@click.option("--what", default="M,C,g,tau", show_default=True,
              help="Comma-separated: M, C, g, tau, christoffel, friction.")
@click.option("-o", "--output", type=click.Path(), callback=output_file,
              help="Write to a file.")
def derive(robot, method, as_json, as_text, what, output):
    """Derive M, C, g and tau of ROBOT (a bundled name or a YAML file)."""
    model = load_model(robot)
    write_or_print(registry.slot(model, "report", "derive")(model, method, what, as_json),
                   output)
