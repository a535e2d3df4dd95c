"""Analytic derivatives of the dynamics (dtau, dfd, linearize, discretize) against
Pinocchio's computeRNEADerivatives / computeABADerivatives (1e-10 relative), central
differences of one integrator step, and the forward-mode program; both backends, single
and batched, bundled and random robots (both conventions, prismatic joints)."""
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import sympy
from click.testing import CliRunner

import symdyn
from helpers import (EMITTED_RANDOM_ROBOTS, derived, derived_random, generated, loaded,
                     random)
from symdyn.checks import derivative_checks, relative_error
from symdyn.checks.derivatives import central_differences, viscous_coefficients
from symdyn.cli import main
from symdyn.errors import SymdynError
from symdyn.programs import Program, newton_euler_program
from symdyn.programs.derivatives import torque_derivatives_program

ROOT = Path(__file__).resolve().parent.parent
ARMS = ["puma560", "ur5", "panda", "scara"]
#: The numba modules on the arms whose size or joints differ (test_backends says why the
#: Panda's and the UR5's add nothing there); the random robots run on both backends.
NUMBA_ARMS = ["puma560", "scara"]
RANDOM = EMITTED_RANDOM_ROBOTS
TOLERANCE = 1e-10


def against_pinocchio(robot, dynamics, seed):
    """Worst relative errors of dtau and dfd (single and batched) against Pinocchio, with
    friction added to Pinocchio's (which has none): dtau/d(dq) + Fv, and dfd at
    tau - friction(dq), d(ddq)/d(dq) - M^-1 Fv."""
    pinocchio = pytest.importorskip("pinocchio")
    from symdyn.numeric.pinocchio_model import pinocchio_model
    model = pinocchio_model(robot)
    data = model.createData()
    n = robot.dof
    viscous = np.diag([float(link.viscous) for link in robot.links])
    rng = np.random.default_rng(seed)
    q, dq, ddq = rng.uniform(-2, 2, (3, 4, n))
    tau = dynamics.tau(q, dq, ddq)
    friction = dynamics.friction(dq)
    batch_dtau = dynamics.dtau(q, dq, ddq)
    batch_dfd = dynamics.dfd(q, dq, tau)
    worst = {}
    for k in range(len(q)):
        reference_dtau = pinocchio.computeRNEADerivatives(model, data, q[k], dq[k], ddq[k])
        expected_dtau = (reference_dtau[0], reference_dtau[1] + viscous)
        reference = pinocchio.computeABADerivatives(model, data, q[k], dq[k],
                                                    tau[k] - friction[k])
        inverse = np.triu(reference[2]) + np.triu(reference[2], 1).T
        expected_dfd = (reference[0], reference[1] - inverse @ viscous, inverse)
        single = (dynamics.dtau(q[k], dq[k], ddq[k]), dynamics.dfd(q[k], dq[k], tau[k]))
        for label, values, expected in (("dtau", single[0], expected_dtau),
                                        ("dtau batch", [b[k] for b in batch_dtau],
                                         expected_dtau),
                                        ("dfd", single[1], expected_dfd),
                                        ("dfd batch", [b[k] for b in batch_dfd],
                                         expected_dfd)):
            for part, (value, wanted) in enumerate(zip(values, expected)):
                key = f"{label} {part}"
                worst[key] = max(worst.get(key, 0.0), relative_error(value, wanted))
    return worst


@pytest.mark.parametrize("name, backend", [(name, "c") for name in ARMS]
                         + [(name, "numba") for name in NUMBA_ARMS])
def test_bundled_arms_against_pinocchio(name, backend):
    dynamics = generated(name, backend)
    worst = against_pinocchio(symdyn.load_robot(name), dynamics, seed=21)
    assert max(worst.values()) < TOLERANCE, worst


@pytest.mark.parametrize("backend", ["c", "numba"])
@pytest.mark.parametrize("spec", RANDOM)
def test_random_robots_against_pinocchio(spec, backend, random_modules):
    robot = random(*spec)
    dynamics = loaded(random_modules / robot.name, backend)
    worst = against_pinocchio(robot, dynamics, seed=22)
    assert max(worst.values()) < TOLERANCE, worst


def test_random_set_covers_prismatic_joints_and_both_conventions():
    robots = [random(*spec) for spec in RANDOM]
    assert {r.convention for r in robots} == {"standard", "modified"}
    assert any(not link.is_revolute for r in robots for link in r.links)
    assert any(link.viscous != 0 and link.coulomb != 0 for r in robots for link in r.links)


def test_the_pinocchio_comparison_can_fail():
    """Swapping the robot behind the module gives errors far above the tolerance."""
    dynamics = generated("ur5", "c")
    worst = against_pinocchio(symdyn.load_robot("puma560"), dynamics, seed=21)
    assert min(worst.values()) > 1e-3


def evaluate_program(assignments, outputs, values):
    """Floats of ``outputs`` of a straight-line program at ``values`` (symbol -> float)."""
    known = dict(values)
    for symbol, value in assignments:
        known[symbol] = sympy.Float(value.xreplace(known), 30)
    return np.array([float(sympy.sympify(o).xreplace(known)) for o in outputs])


def test_reverse_mode_agrees_with_forward_mode_and_is_smaller():
    """The two orders of differentiating the tau program give the same numbers, and the
    reverse order (the one emitted) fewer operations."""
    from symdyn.programs.optimisation import optimise
    robot = random(*RANDOM[2])
    eom = derived_random(*RANDOM[2])
    n = robot.dof
    steps, torques = newton_euler_program(robot, eom.q, eom.dq, eom.ddq,
                                          program=Program("wt", [*eom.q, *eom.dq, *eom.ddq]))
    results, counts = [], []
    for mode in ("reverse", "forward"):
        program, by_q, by_dq = torque_derivatives_program(
            robot, eom.q, eom.dq, eom.ddq, torque=(steps.assignments, torques), mode=mode)
        entries = list(by_q) + list(by_dq)
        rng = np.random.default_rng(3)
        values = dict(zip([*eom.q, *eom.dq, *eom.ddq], rng.uniform(-1, 1, 3 * n)))
        results.append(evaluate_program(program.assignments, entries, values))
        counts.append(optimise(entries, assignments=program.assignments)
                      .operation_counts()["total"])
    assert relative_error(results[0], results[1]) < 1e-13
    assert counts[0] < counts[1], counts


def step(dynamics, q, dq, tau, dt, method):
    """One integrator step with the generated fd (numpy), tau held."""
    if method == "euler":
        return q + dt * dq, dq + dt * dynamics.fd(q, dq, tau)
    if method == "semi-implicit":
        velocity = dq + dt * dynamics.fd(q, dq, tau)
        return q + dt * velocity, velocity
    a1 = dynamics.fd(q, dq, tau)
    q2, v2 = q + 0.5 * dt * dq, dq + 0.5 * dt * a1
    a2 = dynamics.fd(q2, v2, tau)
    q3, v3 = q + 0.5 * dt * v2, dq + 0.5 * dt * a2
    a3 = dynamics.fd(q3, v3, tau)
    q4, v4 = q + dt * v3, dq + dt * a3
    a4 = dynamics.fd(q4, v4, tau)
    return (q + dt / 6 * (dq + 2 * v2 + 2 * v3 + v4),
            dq + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4))


@pytest.mark.parametrize("method", ["rk4", "euler", "semi-implicit"])
@pytest.mark.parametrize("backend", ["c", "numba"])
def test_discretize_is_the_jacobian_of_one_step(backend, method):
    dynamics = generated("puma560", backend)
    n, dt = 6, 0.01
    rng = np.random.default_rng(4)
    q, dq = rng.uniform(-1, 1, (2, 3, n))
    tau = dynamics.g(q) + rng.uniform(-5, 5, (3, n))
    A_d, B_d = dynamics.discretize(q, dq, tau, dt, method=method)
    assert A_d.shape == (3, 2 * n, 2 * n) and B_d.shape == (3, 2 * n, n)

    def flat_step(x, u):
        return np.concatenate(step(dynamics, x[:, :n], x[:, n:], u, dt, method), -1)

    x = np.concatenate([q, dq], -1)
    assert relative_error(A_d, central_differences(flat_step, (x, tau), 0)) < 1e-8
    assert relative_error(B_d, central_differences(flat_step, (x, tau), 1)) < 1e-8
    single = dynamics.discretize(q[1], dq[1], tau[1], dt, method=method)
    np.testing.assert_allclose(single[0], A_d[1], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(single[1], B_d[1], rtol=1e-14, atol=1e-15)


def test_linearize_is_the_state_space_of_dfd():
    dynamics = generated("ur5", "c")
    rng = np.random.default_rng(6)
    q, dq, tau = rng.uniform(-1, 1, (3, 6))
    A, B = dynamics.linearize(q, dq, tau)
    ddq_dq, ddq_dv, ddq_dtau = dynamics.dfd(q, dq, tau)
    np.testing.assert_array_equal(A[:6, :6], 0)
    np.testing.assert_array_equal(A[:6, 6:], np.eye(6))
    np.testing.assert_array_equal(A[6:, :6], ddq_dq)
    np.testing.assert_array_equal(A[6:, 6:], ddq_dv)
    np.testing.assert_array_equal(B[:6], 0)
    np.testing.assert_array_equal(B[6:], ddq_dtau)
    np.testing.assert_allclose(ddq_dtau, np.linalg.inv(dynamics.M(q)), rtol=1e-12,
                               atol=1e-14)


def test_free_parameters_reach_the_derivatives():
    """planar2r (every parameter symbolic): params= as for the other functions, checked
    against central differences and the identities."""
    dynamics = generated("planar2r", "c")
    failed = [c.line() for c in derivative_checks(derived("planar2r"), dynamics, seed=9)
              if not c.passed]
    assert not failed, "\n".join(failed)
    with pytest.raises(symdyn.InputShapeError, match="params"):
        dynamics.dtau([0.1, 0.2], [0.0, 0.0], [0.0, 0.0])
    with pytest.raises(symdyn.InputShapeError, match="params"):
        dynamics.linearize([0.1, 0.2], [0.0, 0.0], [0.0, 0.0])


class Tampered:
    """A loaded module whose dtau_dv is off by 1e-6 relative."""

    def __init__(self, dynamics):
        self.dynamics = dynamics

    def __getattr__(self, name):
        return getattr(self.dynamics, name)

    def dtau(self, *arguments, **options):
        by_q, by_dq = self.dynamics.dtau(*arguments, **options)
        return by_q, by_dq * (1 + 1e-6)


def test_derivative_checks_can_fail():
    dynamics = generated("scara", "c")
    checks = derivative_checks(derived("scara"), Tampered(dynamics), seed=2)
    failed = {c.name for c in checks if not c.passed}
    assert "c: dtau_dv = 2 C + Fv" in failed
    assert "c: dtau_dq vs central differences" not in failed


def test_coulomb_friction_has_zero_derivative_and_viscous_its_coefficient():
    """The Puma's joints have viscous and Coulomb friction: on either side of dq = 0 the
    velocity derivative of tau matches a difference quotient that does not cross the jump
    of sign(dq), and its diagonal tends to Fv as dq -> 0 (2C vanishes with dq)."""
    dynamics = generated("puma560", "numba")
    robot = symdyn.load_robot("puma560")
    viscous = viscous_coefficients(derived("puma560"), {})
    assert np.all(viscous > 0) and all(link.coulomb != 0 for link in robot.links)
    q = np.tile(np.full(6, 0.3), (6, 1))
    for sign in (1.0, -1.0):
        dq = sign * np.full(6, 1e-4)
        _, by_dq = dynamics.dtau(q[0], dq, np.zeros(6))
        step = 1e-6
        moved = dynamics.tau(q, dq + step * np.eye(6), np.zeros((6, 6)))
        back = dynamics.tau(q, dq - step * np.eye(6), np.zeros((6, 6)))
        np.testing.assert_allclose(by_dq, ((moved - back) / (2 * step)).T, rtol=1e-6,
                                   atol=1e-8)
        np.testing.assert_allclose(np.diag(by_dq), viscous, rtol=1e-3)


def test_dfd_reports_a_singular_mass_matrix(tmp_path):
    robot = symdyn.load_robot("scara")
    empty = replace(robot, name="emptyarm", links=tuple(
        replace(link, mass=sympy.Integer(0), inertia=(sympy.Integer(0),) * 6,
                motor_inertia=sympy.Integer(0)) for link in robot.links))
    symdyn.emit(symdyn.derive(empty), "c", tmp_path)
    dynamics = symdyn.runtime.load(tmp_path / "emptyarm", backend="c")
    with pytest.raises(SymdynError, match="not positive definite"):
        dynamics.dfd(np.zeros(3), np.zeros(3), np.ones(3))
    with pytest.raises(SymdynError, match="not positive definite"):
        dynamics.linearize(np.zeros((2, 3)), np.zeros((2, 3)), np.ones((2, 3)))


def test_bad_discretize_arguments_are_refused():
    dynamics = generated("scara", "c")
    with pytest.raises(SymdynError, match="rk4, euler, semi-implicit"):
        dynamics.discretize(np.zeros(3), np.zeros(3), np.zeros(3), 0.01, method="rk45")
    with pytest.raises(SymdynError, match="positive"):
        dynamics.discretize(np.zeros(3), np.zeros(3), np.zeros(3), -0.01)
    with pytest.raises(SymdynError, match="returns one array"):
        dynamics.parts("tau", np.zeros(3), np.zeros(3), np.zeros(3))


def test_manifest_layout_and_emit_stats(tmp_path):
    """The manifest names the parts of dtau and dfd and counts their operations; emit
    --stats prints them."""
    import json
    manifest = json.loads((ROOT / "generated" / "puma560" / "manifest.json").read_text())
    functions = manifest["functions"]
    assert [p["name"] for p in functions["dtau"]["outputs"]] == ["dtau_dq", "dtau_dv"]
    assert [p["name"] for p in functions["dfd"]["outputs"]] == ["ddq", "ddq_dq", "ddq_dv",
                                                                "ddq_dtau"]
    assert "returns" not in functions["dtau"]
    assert functions["dfd"]["returns"] == ["ddq_dq", "ddq_dv", "ddq_dtau"]
    assert functions["dfd"]["calls"] == ["dtau"]
    counts = manifest["operation_counts"]
    assert counts["dfd"]["total"] > counts["dtau"]["total"] + counts["fd"]["total"]
    result = CliRunner().invoke(main, ["emit", "scara", "-o", str(tmp_path), "--stats"])
    assert result.exit_code == 0, result.output
    lines = {line.split()[0]: line.split() for line in result.output.splitlines()
             if line and line.split()[0] in ("dtau", "dfd")}
    scara = json.loads((tmp_path / "scara" / "manifest.json").read_text())
    assert int(lines["dtau"][-1]) == scara["operation_counts"]["dtau"]["total"]
    assert int(lines["dfd"][-1]) == scara["operation_counts"]["dfd"]["total"]


@pytest.mark.parametrize("backend", ["c", "numba"])
def test_the_old_part_names_still_work_with_a_deprecation_warning(backend):
    """dtau_ddq, dfd_dq, dfd_ddq, dfd_dtau are Pinocchio's dtau_dv, ddq_dq, ddq_dv,
    ddq_dtau now; the old keys of parts() give the same arrays for one release, with a
    DeprecationWarning naming the new one; the methods return the manifest's parts in its
    order."""
    dynamics = symdyn.runtime.load(ROOT / "generated" / "scara", backend=backend)
    q, dq, x = np.random.default_rng(8).uniform(-1, 1, (3, 3))
    torque = dynamics.parts("dtau", q, dq, x)
    forward = dynamics.parts("dfd", q, dq, x)
    assert list(torque) == ["dtau_dq", "dtau_dv"]
    assert list(forward) == ["ddq", "ddq_dq", "ddq_dv", "ddq_dtau"]
    for function, parts, old, new in [("dtau", torque, "dtau_ddq", "dtau_dv"),
                                      ("dfd", forward, "dfd_dq", "ddq_dq"),
                                      ("dfd", forward, "dfd_ddq", "ddq_dv"),
                                      ("dfd", forward, "dfd_dtau", "ddq_dtau")]:
        with pytest.warns(DeprecationWarning, match=f"'{old}' is now called '{new}'"):
            np.testing.assert_array_equal(parts[old], parts[new])
    with pytest.raises(KeyError):
        forward["dtau_ddq"]                          # an old name of another function
    for got, name in zip(dynamics.dtau(q, dq, x), ("dtau_dq", "dtau_dv")):
        np.testing.assert_array_equal(got, torque[name])
    for got, name in zip(dynamics.dfd(q, dq, x), ("ddq_dq", "ddq_dv", "ddq_dtau")):
        np.testing.assert_array_equal(got, forward[name])
    np.testing.assert_allclose(forward["ddq_dtau"] @ dynamics.M(q), np.eye(3), atol=1e-12)


def test_lqr_example_stabilises_the_raised_pose(tmp_path):
    """examples/lqr_arm.py: the pose is open-loop unstable, the LQR from linearize brings
    the arm to it (final error below 1e-6 rad), the sampled loop is stable and the plot is
    written."""
    import subprocess
    import sys
    plot = tmp_path / "lqr.png"
    result = subprocess.run([sys.executable, str(ROOT / "examples" / "lqr_arm.py"), str(plot)],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    lines = result.stdout.splitlines()
    assert float(lines[0].split("eigenvalues")[1].split()[0]) > 0.1
    assert float(lines[1].split("A_d - B_d K")[1].split()[0]) < 1.0
    assert float(lines[-1].split(":")[-1].split()[0]) < 1e-6
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
