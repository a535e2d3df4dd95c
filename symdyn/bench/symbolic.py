"""Benchmark of a robot with free parameters: derivation time and operation counts only.

This is the "SymPyBotics workload" when run on ``benchmarks/puma560_symbolic_inertia.yaml``
(numeric geometry, every dynamic parameter a symbol): tau, M, C, c = C dq, g and the
regressor Y (tau = Y beta), each derived and optimised for code as ``symdyn emit`` optimises
it (the programs of tau, M, g and c without the subset search, as the emitted tau, M, g and
h, :data:`symdyn.codegen.functions.PROGRAM_SUBSET_SEARCH`; C as the emitted C; Y with it,
as the regressor module's Y), timed per stage.
SymPyBotics is run on the same workload in the same benchmark where it is found
(:mod:`.peers`); elsewhere its figures as quoted in the project's issue 6 are shown,
labelled as quoted.  The generated code's run time is not timed here (it needs numbers for
the parameters).
"""
from __future__ import annotations

import time

import sympy

from ..codegen.functions import PROGRAM_SUBSET_SEARCH
from ..errors import SymdynError
from ..programs.christoffel import coriolis_code
from ..programs.composite import gravity_program, mass_matrix_program
from ..programs.newton_euler import newton_euler_program
from ..programs.optimisation import optimise
from ..programs.program import Program
from ..programs.regressor import regressor_program
from ..symbolic.scope import working
from ..symbolic.derivation import derive
from .peers import run_sympybotics

WORKLOAD = "puma560_symbolic_inertia"
# Quoted, not measured: SymPyBotics in issue 6, Puma 560 geometry with symbolic inertial
# parameters; shown only where SymPyBotics is not found to run side by side.
SYMPYBOTICS_QUOTED = {"seconds": (5.0, 8.0),
                      "operations": {"tau": 962, "M": 780, "g": 206, "c": 895, "C": 6422}}


def run_symbolic_benchmark(robot, peers: bool = True) -> dict:
    """Derive and optimise tau, M, C, c, g and the regressor of ``robot``; a JSON-ready
    report of seconds per stage and operation counts (with SymPyBotics' beside them for
    the workload robot, run now where ``peers`` and it is found)."""
    stages, cpu, counts = {}, {}, {}
    start, began_cpu = time.perf_counter(), time.process_time()
    eom = derive(robot, "lagrange")
    stages["derive (lagrange: M, C, g, tau)"] = time.perf_counter() - start
    cpu["derive (lagrange: M, C, g, tau)"] = time.process_time() - began_cpu
    reserved = [*eom.q, *eom.dq, *eom.ddq, *eom.params]
    zeros = [sympy.Integer(0)] * eom.dof

    def tau():
        return newton_euler_program(robot, eom.q, eom.dq, eom.ddq,
                                    program=Program("wt", reserved))

    def coriolis_vector():
        return newton_euler_program(robot, eom.q, eom.dq, zeros, with_gravity=False,
                                    with_friction=False, program=Program("wv", reserved))

    def coriolis_matrix():
        return coriolis_code(eom, reserved), None

    def mass():
        program, matrix = mass_matrix_program(robot, eom.q, Program("wm", reserved))
        return program, list(matrix)

    geometric = set()
    for link in robot.links:
        for value in (link.a, link.alpha, link.d, link.theta,
                      *(link.origin.expressions() if link.is_general else ())):
            geometric |= sympy.sympify(value).free_symbols
    for value in robot.gravity:
        geometric |= sympy.sympify(value).free_symbols
    dynamic = [p for p in eom.params if p not in geometric]

    def regressor():
        program, matrix = regressor_program(robot, eom.q, eom.dq, eom.ddq, dynamic)
        return program, list(matrix)

    # (name, job, subset search): each optimised as the emitted function is
    jobs = [("tau", tau, PROGRAM_SUBSET_SEARCH), ("M", mass, PROGRAM_SUBSET_SEARCH),
            ("g", lambda: gravity_program(robot, eom.q, Program("wg", reserved)),
             PROGRAM_SUBSET_SEARCH),
            ("c", coriolis_vector, PROGRAM_SUBSET_SEARCH), ("C", coriolis_matrix, None),
            ("regressor", regressor, True)]
    notes = {}
    for name, job, subset_search in jobs:
        start, began_cpu = time.perf_counter(), time.process_time()
        try:
            with working():                  # as while the emission builds its programs
                program, outputs = job()
        except SymdynError as error:
            notes[name] = str(error)
            continue
        block = program if outputs is None else optimise(
            outputs, assignments=program.assignments, subset_search=subset_search)
        stages[f"{name}: program and common subexpressions"] = time.perf_counter() - start
        cpu[f"{name}: program and common subexpressions"] = time.process_time() - began_cpu
        counts[name] = block.operation_counts()
    stages["total"] = sum(stages.values())
    cpu["total"] = sum(cpu.values())
    report = {"robot": robot.name, "dof": robot.dof, "parameters": len(eom.params),
              "regressor_parameters": [p.name for p in dynamic],
              "derivation_seconds": stages, "derivation_cpu_seconds": cpu,
              "operation_counts": counts, "notes": notes,
              "ratios": {}}
    if robot.name == WORKLOAD:
        _add_sympybotics(report, stages["total"], cpu["total"], peers)
    return report


def _add_sympybotics(report: dict, seconds: float, cpu_seconds: float,
                     peers: bool) -> None:
    """SymPyBotics measured now (``sympybotics``), or its quoted figures where it does not
    run here (``sympybotics_quoted``), and the ratio of the times: wall clock and CPU
    seconds (each side's own process time, what a loaded machine inflates far less)."""
    measured = run_sympybotics() if peers else None
    if measured and "error" not in measured:
        report["sympybotics"] = measured
        report["ratios"]["SymPyBotics seconds / symdyn seconds (measured in this run)"] = (
            measured["seconds"] / seconds)
        report["ratios"]["SymPyBotics CPU seconds / symdyn CPU seconds (this run)"] = (
            measured["cpu_seconds"] / cpu_seconds)
        return
    if measured:
        report["notes"]["SymPyBotics"] = measured["error"]
    low, high = SYMPYBOTICS_QUOTED["seconds"]
    report["sympybotics_quoted"] = SYMPYBOTICS_QUOTED
    report["ratios"]["SymPyBotics seconds as quoted (5-8 s) / symdyn seconds"] = [
        low / seconds, high / seconds]


def format_symbolic_report(report: dict) -> str:
    lines = [f"symdyn bench {report['robot']} ({report['dof']} DOF, "
             f"{report['parameters']} free parameters): derivation and operation counts", ""]
    cpu = report.get("derivation_cpu_seconds", {})
    lines.append(f"  {'stage':<45s} {'wall s':>7s} {'CPU s':>7s}")
    for stage, seconds in report["derivation_seconds"].items():
        lines.append(f"  {stage:<45s} {seconds:7.2f} {cpu.get(stage, float('nan')):7.2f}")
    lines.append("")
    if "sympybotics" in report:
        reference = {name: counts["total"] for name, counts
                     in report["sympybotics"]["operation_counts"].items()}
        heading = "SymPyBotics"
    else:
        reference = report.get("sympybotics_quoted", {}).get("operations", {})
        heading = "SymPyBotics (quoted)"
    lines.append(f"{'function':<11s}{'mul':>7s}{'add':>7s}{'div':>5s}{'calls':>7s}"
                 f"{'total':>8s}" + (f"{heading:>22s}" if reference else ""))
    for name, count in report["operation_counts"].items():
        lines.append(f"{name:<11s}{count['multiplications']:7d}{count['additions']:7d}"
                     f"{count['divisions']:5d}{count['functions']:7d}{count['total']:8d}"
                     + (f"{reference.get(name, '-'):>22}" if reference else ""))
    for name, note in report["notes"].items():
        lines.append(f"{name}: {note}")
    lines.append(f"regressor parameters: {len(report['regressor_parameters'])} (the dynamic "
                 "ones; geometry and gravity excluded)")
    if "sympybotics" in report:
        peer = report["sympybotics"]
        ratio = report["ratios"]["SymPyBotics seconds / symdyn seconds (measured in this run)"]
        cpu_ratio = report["ratios"].get(
            "SymPyBotics CPU seconds / symdyn CPU seconds (this run)", float("nan"))
        lines.append(f"SymPyBotics, run beside it now ({peer['folder']}): RobotDynCode "
                     f"{peer['seconds']:.2f} s wall, {peer.get('cpu_seconds', float('nan')):.2f}"
                     f" s CPU for tau, g, c, C, M and the regressor "
                     f"({peer['parameters']} parameters); SymPyBotics / symdyn: {ratio:.2f}x "
                     f"wall, {cpu_ratio:.2f}x CPU")
    elif report["ratios"]:
        low, high = report["ratios"]["SymPyBotics seconds as quoted (5-8 s) / symdyn seconds"]
        lines.append("SymPyBotics not found (set SYMPYBOTICS_PATH); as quoted in issue 6 "
                     f"(5-8 s, not measured here) / symdyn: {low:.1f}x - {high:.1f}x")
    return "\n".join(lines)
