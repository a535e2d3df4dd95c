"""The ``symdyn`` command line (click).  Thin: every command calls library functions.

Exit status: 0 on success, 1 when a check fails, 2 on bad input.  Errors are one line on
stderr, never a traceback.
"""
from __future__ import annotations

import json
import logging
import sys

import click
import numpy as np
import sympy

from ._version import __version__
from .errors import CheckFailed, SymdynError


class _Group(click.Group):
    """Turns symdyn's own errors into one line on stderr and the documented exit codes."""

    def invoke(self, context):
        try:
            return super().invoke(context)
        except CheckFailed as error:
            click.echo(f"symdyn: check failed: {error}", err=True)
            sys.exit(1)
        except SymdynError as error:
            click.echo(f"symdyn: error: {error}", err=True)
            sys.exit(2)
        except KeyboardInterrupt:
            click.echo("symdyn: interrupted", err=True)
            sys.exit(130)


@click.group(cls=_Group)
@click.version_option(__version__, prog_name="symdyn")
@click.option("-v", "--verbose", count=True, help="More log output (-v info, -vv debug).")
def main(verbose):
    """Symbolic equations of motion for robots, and fast C / numba code from them."""
    level = logging.WARNING - 10 * min(verbose, 2)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")


def _load(name):
    from .robot_file import load_robot
    return load_robot(name)


def _vector(text, n, option):
    if text is None:
        return np.zeros(n)
    try:
        values = [float(x) for x in text.replace(",", " ").split()]
    except ValueError:
        raise SymdynError(f"{option}: expected {n} comma-separated numbers, got {text!r}") \
            from None
    if len(values) != n:
        raise SymdynError(f"{option}: expected {n} numbers, got {len(values)}")
    return np.array(values)


def _parameters(text, robot):
    names = robot.parameter_names
    values = {}
    for item in (text or "").replace(";", ",").split(","):
        if not item.strip():
            continue
        if "=" not in item:
            raise SymdynError(f"--params: expected name=value, got {item.strip()!r}")
        key, value = item.split("=", 1)
        key = key.strip()
        if key not in names:
            raise SymdynError(f"--params: {key!r} is not a parameter of {robot.name} "
                              f"(parameters: {', '.join(names) or 'none'})")
        try:
            values[key] = float(value)
        except ValueError:
            raise SymdynError(f"--params: {key} needs a number, got {value.strip()!r}") \
                from None
    missing = [n for n in names if n not in values]
    if missing:
        raise SymdynError(f"{robot.name} has free parameters; give --params for "
                          f"{', '.join(missing)}")
    return values


@main.command()
def robots():
    """List the bundled robots."""
    from .robot_file import bundled_robot_names, load_robot
    for name in bundled_robot_names():
        robot = load_robot(name)
        kind = getattr(robot, "kind", "manipulator")
        if kind == "manipulator":
            joints = "".join("R" if link.is_revolute else "P" for link in robot.links)
            parameters = (f", {len(robot.parameters)} free parameters" if robot.parameters
                          else "")
            click.echo(f"{name:<12s} {robot.dof} DOF {joints:<8s} {robot.convention} DH"
                       f"{parameters}")
        else:
            click.echo(f"{name:<12s} {kind}")


_WHAT = ("M", "C", "g", "tau", "christoffel", "friction")


def _what(text):
    items = [w.strip() for w in text.split(",") if w.strip()]
    for item in items:
        if item not in _WHAT:
            raise SymdynError(f"--what: unknown item {item!r} (choose from {', '.join(_WHAT)})")
    return items


@main.command()
@click.argument("robot")
@click.option("--method", type=click.Choice(["lagrange", "jacobian", "newton-euler"]),
              default="lagrange", show_default=True)
@click.option("--json", "as_json", is_flag=True, help="Machine-readable output.")
@click.option("--text", "as_text", is_flag=True, help="Readable output (the default).")
@click.option("--what", default="M,C,g,tau", show_default=True,
              help="Comma-separated: M, C, g, tau, christoffel, friction.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), help="Write to a file.")
def derive(robot, method, as_json, as_text, what, output):
    """Derive M, C, g and tau of ROBOT (a bundled name or a YAML file)."""
    from .atomic import write_atomic
    from .derivation import derive as derive_equations
    machine = _load(robot)
    if getattr(machine, "kind", "manipulator") == "quadrotor":
        _derive_quadrotor(machine, as_json, output)
        return
    items = _what(what)
    eom = derive_equations(machine, method, show_progress=True)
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
        document = {"robot": machine.name, "method": method, "dof": eom.dof,
                    "q": [s.name for s in eom.q], "dq": [s.name for s in eom.dq],
                    "ddq": [s.name for s in eom.ddq], "params": [s.name for s in eom.params],
                    "convention": "tau = M ddq + C dq + g + friction", **entries,
                    "seconds": round(eom.timings["derive"], 3)}
        text = json.dumps(document, indent=1) + "\n"
    else:
        lines = [f"# {machine.name}: {eom.dof} DOF, method {method}, "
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
        text = "\n".join(lines) + "\n"
    if output:
        write_atomic(output, text)
        click.echo(f"wrote {output}", err=True)
    else:
        click.echo(text, nl=False)


def _derive_quadrotor(machine, as_json, output):
    from .atomic import write_atomic
    from .derivation import derive as derive_equations
    model = derive_equations(machine)

    def strings(matrix):
        return [[sympy.sstr(x) for x in row] for row in matrix.tolist()]

    if as_json:
        document = {"robot": machine.name, "kind": "quadrotor",
                    "x": [s.name for s in model.x], "u": [s.name for s in model.u],
                    "params": [s.name for s in model.params],
                    "f": [sympy.sstr(e) for e in model.f], "mixer": strings(model.mixer),
                    "hover_speeds": [sympy.sstr(e) for e in model.hover_speeds],
                    "A": strings(model.A), "B": strings(model.B)}
        text = json.dumps(document, indent=1) + "\n"
    else:
        lines = [f"# {machine.name}: quadrotor ({machine.configuration}), state "
                 f"{', '.join(s.name for s in model.x)}; input {', '.join(s.name for s in model.u)}"]
        lines += [f"d{name}/dt = {sympy.sstr(e)}" for name, e in zip(
            [s.name for s in model.x], model.f)]
        lines += [f"mixer[{i + 1},{j + 1}] = {sympy.sstr(model.mixer[i, j])}"
                  for i in range(4) for j in range(4)]
        lines += [f"hover w{i + 1} = {sympy.sstr(e)}" for i, e in enumerate(model.hover_speeds)]
        lines += [f"A[{i + 1},{j + 1}] = {sympy.sstr(model.A[i, j])}" for i in range(12)
                  for j in range(12) if model.A[i, j] != 0]
        lines += [f"B[{i + 1},{j + 1}] = {sympy.sstr(model.B[i, j])}" for i in range(12)
                  for j in range(4) if model.B[i, j] != 0]
        text = "\n".join(lines) + "\n"
    if output:
        write_atomic(output, text)
        click.echo(f"wrote {output}", err=True)
    else:
        click.echo(text, nl=False)


def _verify_quadrotor(machine, states, seed):
    import tempfile
    from .codegen import emit as emit_code
    from .derivation import derive as derive_equations
    from .quadrotor.checks import quadrotor_checks
    from .runtime import load
    model = derive_equations(machine)
    checks = []
    with tempfile.TemporaryDirectory(prefix="symdyn-verify-") as folder:
        emit_code(model, "all", folder)
        for backend in ("c", "numba"):
            checks += quadrotor_checks(model, load(f"{folder}/{machine.name}", backend),
                                       states, seed)
    return checks


def _manipulator_only(machine, command):
    if getattr(machine, "kind", "manipulator") != "manipulator":
        raise SymdynError(f"'{command}' is for manipulators; {machine.name} is a "
                          f"{machine.kind} (try derive, emit, verify, latex or simulate)")


def _format_matrix(name, value):
    value = np.atleast_2d(value)
    rows = [" ".join(f"{x: .9e}" for x in row) for row in value]
    return f"{name} =\n  " + "\n  ".join(rows)


@main.command("eval")
@click.argument("robot")
@click.option("--q", "q_text", required=True, help="Joint positions, comma-separated.")
@click.option("--dq", "dq_text", help="Joint velocities (default 0).")
@click.option("--ddq", "ddq_text", help="Joint accelerations (default 0).")
@click.option("--params", "params_text", help="Free parameters: name=value,...")
@click.option("--method", type=click.Choice(["lagrange", "jacobian", "newton-euler"]),
              default="lagrange", show_default=True)
@click.option("--json", "as_json", is_flag=True)
def evaluate(robot, q_text, dq_text, ddq_text, params_text, method, as_json):
    """Evaluate M, C, g and tau of ROBOT at one state (and the numeric RNEA's tau)."""
    from .derivation import derive as derive_equations
    from .numeric_model import numeric_equations
    from .numeric_rnea import rnea
    machine = _load(robot)
    _manipulator_only(machine, "eval")
    n = machine.dof
    q, dq, ddq = (_vector(q_text, n, "--q"), _vector(dq_text, n, "--dq"),
                  _vector(ddq_text, n, "--ddq"))
    parameters = _parameters(params_text, machine)
    eom = derive_equations(machine, method, show_progress=True)
    numeric = numeric_equations(eom, parameters)
    result = {"M": numeric.M(q), "C": numeric.C(q, dq), "g": numeric.g(q),
              "tau": numeric.tau(q, dq, ddq), "tau_rnea": rnea(machine, q, dq, ddq,
                                                               parameters or None)}
    if as_json:
        click.echo(json.dumps({"robot": machine.name, "q": q.tolist(), "dq": dq.tolist(),
                               "ddq": ddq.tolist(),
                               **{k: v.tolist() for k, v in result.items()}}, indent=1))
        return
    for key in ("M", "C", "g", "tau", "tau_rnea"):
        click.echo(_format_matrix(key, result[key]))
    difference = np.abs(result["tau"] - result["tau_rnea"]).max()
    click.echo(f"max |tau - tau_rnea| = {difference:.3e}")


@main.command()
@click.argument("robot")
@click.option("--target", type=click.Choice(["c", "numba", "all"]), default="all",
              show_default=True)
@click.option("-o", "--output", "out_dir", default="generated", show_default=True,
              type=click.Path(file_okay=False), help="Folder; files go to OUTPUT/<name>/.")
@click.option("--method", type=click.Choice(["lagrange", "jacobian", "newton-euler"]),
              default="lagrange", show_default=True)
@click.option("--stats", is_flag=True, help="Print operation counts per function.")
def emit(robot, target, out_dir, method, stats):
    """Emit C and/or numba code for ROBOT into OUTPUT/<name>/."""
    import json as json_module
    from .codegen import emit as emit_code
    from .derivation import derive as derive_equations
    machine = _load(robot)
    eom = derive_equations(machine, method, show_progress=True)
    paths = emit_code(eom, target, out_dir)
    for path in paths:
        click.echo(f"wrote {path}")
    if stats:
        manifest = json_module.loads((paths[0].parent / "manifest.json").read_text())
        click.echo(f"{'function':<10s}{'mul':>8s}{'add':>8s}{'div':>6s}{'calls':>7s}"
                   f"{'total':>8s}")
        for name, counts in manifest["operation_counts"].items():
            click.echo(f"{name:<10s}{counts['multiplications']:>8d}{counts['additions']:>8d}"
                       f"{counts['divisions']:>6d}{counts['functions']:>7d}"
                       f"{counts['total']:>8d}")


@main.command()
@click.argument("robot")
@click.option("--states", default=5, show_default=True, help="Random states to test.")
@click.option("--seed", default=0, show_default=True)
@click.option("--tolerance", default=1e-9, show_default=True)
@click.option("--backends/--no-backends", default=True, show_default=True,
              help="Also emit, compile and check the C and numba modules.")
def verify(robot, states, seed, tolerance, backends):
    """Cross-check the three derivations, the numeric RNEA, the identities of dynamics and
    the generated C and numba code."""
    import tempfile
    from .verification import verify_robot
    machine = _load(robot)
    if getattr(machine, "kind", "manipulator") == "quadrotor":
        checks = _verify_quadrotor(machine, states, seed)
        for check in checks:
            click.echo(check.line())
        failed = [c for c in checks if not c.passed]
        click.echo(f"{len(checks) - len(failed)} passed, {len(failed)} failed")
        if failed:
            raise CheckFailed(f"{len(failed)} of {len(checks)} checks failed for "
                              f"{machine.name}")
        return
    derivations = {}
    from .derivation import derive as derive_equations
    derivations["lagrange"] = derive_equations(machine, "lagrange", show_progress=True)
    checks = verify_robot(machine, count=states, seed=seed, tolerance=tolerance,
                          derivations=derivations, show_progress=True)
    if backends:
        from .backend_checks import backend_checks
        from .codegen import emit as emit_code
        from .runtime import load
        with tempfile.TemporaryDirectory(prefix="symdyn-verify-") as folder:
            emit_code(derivations["lagrange"], "all", folder)
            for backend in ("c", "numba"):
                dynamics = load(f"{folder}/{machine.name}", backend=backend)
                checks += backend_checks(derivations["lagrange"], dynamics, count=states,
                                         seed=seed)
    for check in checks:
        click.echo(check.line())
    failed = [c for c in checks if not c.passed]
    click.echo(f"{len(checks) - len(failed)} passed, {len(failed)} failed")
    if failed:
        raise CheckFailed(f"{len(failed)} of {len(checks)} checks failed for {machine.name}")


@main.command()
@click.argument("robot")
@click.option("-o", "--output", required=True, type=click.Path(dir_okay=False),
              help="The .tex file to write.")
@click.option("--pdf", is_flag=True, help="Also run pdflatex (or latexmk).")
@click.option("--what", default="M,C,g,tau", show_default=True,
              help="Comma-separated: M, C, g, tau, christoffel, fk.")
@click.option("--simplify/--no-simplify", default=True, show_default=True,
              help="Trigonometric simplification for reading (time-budgeted).")
@click.option("--fragment", is_flag=True, help="Only the equations, to \\input elsewhere.")
@click.option("--budget", default=60.0, show_default=True,
              help="Seconds allowed for simplification.")
@click.option("--method", type=click.Choice(["lagrange", "jacobian", "newton-euler"]),
              default="lagrange", show_default=True)
def latex(robot, output, pdf, what, simplify, fragment, budget, method):
    """Write ROBOT's equations as a LaTeX document (or fragment)."""
    from .derivation import derive as derive_equations
    from .latex import ITEMS, compile_pdf, write_latex
    items = [w.strip() for w in what.split(",") if w.strip()]
    for item in items:
        if item not in ITEMS:
            raise SymdynError(f"--what: unknown item {item!r} (choose from {', '.join(ITEMS)})")
    if not output.endswith(".tex"):
        raise SymdynError(f"-o: expected a .tex file name, got {output!r}")
    if pdf and fragment:
        raise SymdynError("--pdf needs a whole document; leave out --fragment")
    if pdf:
        import shutil as shutil_module
        if not (shutil_module.which("pdflatex") or shutil_module.which("latexmk")):
            raise SymdynError("--pdf needs pdflatex or latexmk (Debian: apt-get install "
                              "texlive-latex-base texlive-latex-recommended)")
    machine = _load(robot)
    eom = derive_equations(machine, method, show_progress=True)
    path = write_latex(eom, output, what=tuple(items), fragment=fragment, simplify=simplify,
                       budget_seconds=budget)
    click.echo(f"wrote {path}")
    if pdf:
        click.echo(f"wrote {compile_pdf(path)}")


@main.command()
@click.argument("robot", default="puma560")
@click.option("--batch", default=1000, show_default=True, help="States per batched call.")
@click.option("--quick", is_flag=True, help="Few repeats (a smoke run; times are rough).")
@click.option("--json", "as_json", is_flag=True)
def bench(robot, batch, quick, as_json):
    """Benchmark derivation and generated code against the numeric RNEA and Pinocchio.

    A robot with free parameters (such as benchmarks/puma560_symbolic_inertia.yaml, the
    SymPyBotics workload) gets derivation times and operation counts only."""
    from .benchmark import format_report, report_json, run_benchmark
    from .robot_file import load_robot
    model = load_robot(robot)
    if model.parameters:
        from .symbolic_benchmark import format_symbolic_report, run_symbolic_benchmark
        report = run_symbolic_benchmark(model)
        click.echo(report_json(report) if as_json else format_symbolic_report(report))
        return
    report = run_benchmark(robot, batch=batch, quick=quick)
    click.echo(report_json(report) if as_json else format_report(report))


def _fly(machine, robot, backend, t_end, dt, climb, yaw, params_text, output, plot_path):
    from .quadrotor import step_scenario
    from .runtime import load
    parameters = _parameters(params_text, machine)
    dynamics = load(robot, backend=backend)
    vector = [parameters[p] for p in dynamics.param_names] or None
    flight = step_scenario(dynamics, t_end, dt, climb, yaw, params=vector)
    final = flight.x[-1]
    click.echo(f"{machine.name}: {len(flight.t) - 1} RK4 steps of {dt:g} s under LQR "
               f"({backend} backend); hover speed {dynamics.hover(params=vector)[0]:.1f} rad/s")
    click.echo(f"final position {final[0]: .4f} {final[1]: .4f} {final[2]: .4f} m, "
               f"yaw {final[5]: .4f} rad (targets z = {climb:g}, yaw = {yaw:g})")
    click.echo(f"rotor speeds {flight.u.min():.0f} .. {flight.u.max():.0f} rad/s")
    if output:
        flight.to_csv(output)
        click.echo(f"wrote {output}")
    if plot_path:
        _plot_flight(flight, plot_path, f"{machine.name}: altitude and yaw steps, LQR")
        click.echo(f"wrote {plot_path}")


def _plot_flight(flight, path, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figure, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for index, label in ((0, "x"), (1, "y"), (2, "z")):
        axes[0].plot(flight.t, flight.x[:, index], label=label)
    for index, label in ((3, "phi"), (4, "theta"), (5, "psi")):
        axes[1].plot(flight.t, flight.x[:, index], label=label)
    for index in range(4):
        axes[2].plot(flight.t, flight.u[:, index], label=f"w{index + 1}")
    for axis, label in zip(axes, ("position (m)", "attitude (rad)", "rotor speed (rad/s)")):
        axis.set_ylabel(label)
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right", fontsize="small")
    axes[2].set_xlabel("t (s)")
    axes[0].set_title(title)
    figure.tight_layout()
    import io
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    plt.close(figure)
    from .atomic import write_atomic
    write_atomic(path, buffer.getvalue())


def _plot(trajectory, path, title):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise SymdynError("--plot needs matplotlib: pip install 'symdyn[plot]'") from None
    figure, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    n = trajectory.q.shape[1]
    for i in range(n):
        axes[0].plot(trajectory.t, trajectory.q[:, i], label=f"q{i + 1}")
        axes[1].plot(trajectory.t, trajectory.dq[:, i], label=f"dq{i + 1}")
        axes[2].plot(trajectory.t, trajectory.tau[:, i], label=f"tau{i + 1}")
    for axis, label in zip(axes, ("q (rad | m)", "dq (rad/s | m/s)", "tau (N m | N)")):
        axis.set_ylabel(label)
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right", fontsize="small", ncol=min(n, 6))
    axes[2].set_xlabel("t (s)")
    axes[0].set_title(title)
    figure.tight_layout()
    import io
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    plt.close(figure)
    from .atomic import write_atomic
    write_atomic(path, buffer.getvalue())


@main.command()
@click.argument("robot")
@click.option("--q0", "q0_text", help="Initial joint positions (default 0).")
@click.option("--dq0", "dq0_text", help="Initial joint velocities (default 0).")
@click.option("--tau", "tau_text", default="0", show_default=True,
              help="Constant joint torques: one value for all joints or n values.")
@click.option("--t", "t_end", default=5.0, show_default=True, help="Duration (s).")
@click.option("--dt", default=1e-3, show_default=True, help="Step (s).")
@click.option("--method", type=click.Choice(["rk4", "semi-implicit", "scipy"]),
              default="rk4", show_default=True)
@click.option("--backend", type=click.Choice(["c", "numba"]), default="c",
              show_default=True)
@click.option("--controller", type=click.Choice(["none", "ctc"]), default="none",
              show_default=True, help="ctc: computed torque along a quintic to --target.")
@click.option("--target", "target_text", help="ctc goal positions (reached at t/2).")
@click.option("--params", "params_text", help="Free parameters: name=value,...")
@click.option("-o", "--output", type=click.Path(dir_okay=False), help="Trajectory CSV.")
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False),
              help="PNG of q, dq, tau against time (needs matplotlib).")
@click.option("--climb", default=1.0, show_default=True,
              help="Quadrotors: altitude step (m) at t = 0.5 s.")
@click.option("--yaw", default=0.5, show_default=True,
              help="Quadrotors: heading step (rad) at t/2.")
def simulate(robot, q0_text, dq0_text, tau_text, t_end, dt, method, backend, controller,
             target_text, params_text, output, plot_path, climb, yaw):
    """Simulate ROBOT with its generated code: zero/constant torque or computed torque;
    a quadrotor flies an altitude and yaw step under LQR."""
    from .control import computed_torque, quintic_reference
    from .runtime import load
    from .simulation import simulate as run_simulation
    machine = _load(robot)
    if plot_path:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            raise SymdynError("--plot needs matplotlib: pip install 'symdyn[plot]'") from None
    if getattr(machine, "kind", "manipulator") == "quadrotor":
        _fly(machine, robot, backend, t_end, dt, climb, yaw, params_text, output, plot_path)
        return
    n = machine.dof
    q0, dq0 = _vector(q0_text, n, "--q0"), _vector(dq0_text, n, "--dq0")
    values = [float(x) for x in tau_text.replace(",", " ").split()] if tau_text else [0.0]
    if len(values) not in (1, n):
        raise SymdynError(f"--tau: expected 1 or {n} numbers, got {len(values)}")
    parameters = _parameters(params_text, machine)
    dynamics = load(robot, backend=backend)
    vector = [parameters[p] for p in dynamics.param_names] or None
    if controller == "ctc":
        if target_text is None:
            raise SymdynError("--controller ctc needs --target")
        target = _vector(target_text, n, "--target")
        reference = quintic_reference(q0, target, t_end / 2)
        torque = computed_torque(dynamics, reference, params=vector)
    else:
        torque = np.array(values * (n if len(values) == 1 else 1), dtype=float)
        reference = None
    trajectory = run_simulation(dynamics, q0, dq0, torque, t_end, dt, method, params=vector,
                                show_progress=True)
    residual = float(np.abs(trajectory.energy_residual).max())
    click.echo(f"{machine.name}: {len(trajectory.t) - 1} {method} steps of {dt:g} s "
               f"({backend} backend)")
    click.echo("final q  = " + " ".join(f"{x: .6f}" for x in trajectory.q[-1]))
    click.echo("final dq = " + " ".join(f"{x: .6f}" for x in trajectory.dq[-1]))
    click.echo(f"energy balance |E - E0 - W| <= {residual:.3e} J")
    if reference is not None:
        errors = [np.abs(reference(t)[0] - q).max() for t, q in zip(trajectory.t, trajectory.q)]
        click.echo(f"tracking error at the end {errors[-1]:.3e}, max {max(errors):.3e}")
    if output:
        trajectory.to_csv(output)
        click.echo(f"wrote {output}")
    if plot_path:
        _plot(trajectory, plot_path, f"{machine.name}: {method}, dt = {dt:g} s")
        click.echo(f"wrote {plot_path}")


if __name__ == "__main__":
    main()
