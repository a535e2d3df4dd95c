"""Quadrotor: hover, thrust and per-rotor moment signs, generated f against an independent
rotation-matrix Newton–Euler model, A/B against finite differences, a torque-free tumble,
the inverse mixer's saturation, bad files and the flight scenario."""
import math
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
import sympy
import yaml
from click.testing import CliRunner

import symdyn
from symdyn.cli import main
from symdyn.errors import RobotFileError
from symdyn.sim import fly

ROOT = Path(__file__).resolve().parent.parent
NAMES = ["crazyflie_x", "crazyflie_plus"]


@lru_cache(maxsize=None)
def model(name):
    return symdyn.derive(symdyn.load_robot(name))


@lru_cache(maxsize=None)
def generated(name, backend="c"):
    return symdyn.runtime.load(ROOT / "generated" / name, backend=backend)


def physical(name):
    """Numbers of the robot file, for the independent model below."""
    robot = symdyn.load_robot(name)
    inertia = np.array(robot.inertia_matrix.tolist(), dtype=float)
    l = float(robot.arm_length)
    if robot.configuration == "plus":
        rotors = np.array([[l, 0, 0], [0, l, 0], [-l, 0, 0], [0, -l, 0]])
    else:
        h = l / math.sqrt(2)
        rotors = np.array([[h, h, 0], [-h, h, 0], [-h, -h, 0], [h, -h, 0]])
    return dict(m=float(robot.mass), g=float(robot.gravity), I=inertia, rotors=rotors,
                kf=float(robot.thrust_coefficient), km=float(robot.drag_coefficient),
                directions=np.array(robot.rotor_directions, dtype=float))


def independent_derivative(p, state, speeds):
    """Newton–Euler on a rigid body written from scratch with a rotation matrix."""
    phi, theta, psi = state[3:6]
    velocity, omega = state[6:9], state[9:12]
    cx, sx, cy, sy, cz, sz = (math.cos(phi), math.sin(phi), math.cos(theta),
                              math.sin(theta), math.cos(psi), math.sin(psi))
    rotation = (np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
                @ np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
                @ np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]]))
    thrusts = p["kf"] * speeds ** 2
    force_body = np.array([0.0, 0.0, thrusts.sum()])
    moment = sum(np.cross(r, [0, 0, t]) for r, t in zip(p["rotors"], thrusts))
    moment = moment + np.array([0, 0, (p["directions"] * p["km"] * speeds ** 2).sum()])
    acceleration = np.array([0, 0, -p["g"]]) + rotation @ force_body / p["m"]
    angular = np.linalg.solve(p["I"], moment - np.cross(omega, p["I"] @ omega))
    # body rates -> ZYX Euler rates (the standard kinematic matrix)
    rates = np.array([[1, sx * math.tan(theta), cx * math.tan(theta)],
                      [0, cx, -sx], [0, sx / cy, cx / cy]]) @ omega
    return np.concatenate([velocity, rates, acceleration, angular])


@pytest.mark.parametrize("name", NAMES)
def test_hover_is_an_exact_equilibrium(name):
    eom = model(name)
    point = {**{s: 0 for s in eom.x}, **dict(zip(eom.u, eom.hover_speeds))}
    assert all(sympy.simplify(e.xreplace(point)) == 0 for e in eom.f)
    p = physical(name)
    hover = generated(name).hover()
    assert hover == pytest.approx(np.full(4, math.sqrt(p["m"] * p["g"] / (4 * p["kf"]))),
                                  rel=1e-14)
    assert np.abs(generated(name).f(np.zeros(12), hover)).max() < 1e-12


@pytest.mark.parametrize("name", NAMES)
def test_pure_thrust_accelerates_straight_up(name):
    dynamics = generated(name)
    derivative = dynamics.f(np.zeros(12), 1.1 * dynamics.hover())
    assert derivative[8] > 0
    others = np.delete(derivative, 8)
    assert np.abs(others).max() < 1e-12 * abs(derivative[8])


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("rotor", range(4))
def test_each_rotor_moment_signs(name, rotor):
    dynamics = generated(name)
    p = physical(name)
    base = dynamics.hover()
    more = base.copy()
    more[rotor] *= 1.05
    difference = dynamics.mixer(more) - dynamics.mixer(base)
    x_arm, y_arm = p["rotors"][rotor][:2]
    expected = [np.sign(y_arm), -np.sign(x_arm), p["directions"][rotor]]  # r x f, drag
    for axis in range(3):
        if expected[axis] == 0:
            assert abs(difference[1 + axis]) < 1e-15
        else:
            assert np.sign(difference[1 + axis]) == expected[axis], (axis, difference)
    assert difference[0] > 0
    # and the body angular acceleration follows the moment (I^-1 tau at rest)
    derivative = dynamics.f(np.zeros(12), more)
    np.testing.assert_allclose(derivative[9:12], np.linalg.solve(p["I"], difference[1:]),
                               rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("backend", ["c", "numba"])
@pytest.mark.parametrize("name", NAMES)
def test_generated_f_matches_independent_model(name, backend):
    dynamics = generated(name, backend)
    p = physical(name)
    rng = np.random.default_rng(11)
    states = rng.uniform(-1, 1, (20, 12))
    speeds = dynamics.hover() * rng.uniform(0.3, 1.7, (20, 4))
    ours = dynamics.f(states, speeds)
    reference = np.array([independent_derivative(p, s, u) for s, u in zip(states, speeds)])
    scale = np.abs(reference).max(axis=1, keepdims=True)
    assert (np.abs(ours - reference) / scale).max() < 1e-12


@pytest.mark.parametrize("name", NAMES)
def test_linearisation_matches_central_differences(name):
    dynamics = generated(name)
    hover = dynamics.hover()
    A, B = dynamics.A_hover(), dynamics.B_hover()
    p = physical(name)
    step = 1e-6
    for j in range(12):
        e = np.zeros(12)
        e[j] = step
        column = (independent_derivative(p, e, hover) - independent_derivative(p, -e, hover))
        np.testing.assert_allclose(A[:, j], column / (2 * step), rtol=1e-6, atol=1e-7)
    for j in range(4):
        e = np.zeros(4)
        e[j] = 1e-3
        column = (independent_derivative(p, np.zeros(12), hover + e)
                  - independent_derivative(p, np.zeros(12), hover - e)) / 2e-3
        np.testing.assert_allclose(B[:, j], column, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("backend", ["c", "numba"])
@pytest.mark.parametrize("name", NAMES)
def test_linearize_anywhere_matches_the_independent_model(name, backend):
    """A = df/dx, B = df/du at random states and speeds (not hover) against central
    differences of the independent model; batched equals single; discretize(euler)."""
    dynamics = generated(name, backend)
    p = physical(name)
    rng = np.random.default_rng(5)
    states = rng.uniform(-1, 1, (4, 12))
    speeds = dynamics.hover() * rng.uniform(0.5, 1.5, (4, 4))
    A, B = dynamics.linearize(states, speeds)
    assert A.shape == (4, 12, 12) and B.shape == (4, 12, 4)
    for k, (state, speed) in enumerate(zip(states, speeds)):
        single = dynamics.linearize(state, speed)
        # batches run the blocked entry points (polynomial sin and cos): equal to 1e-13
        np.testing.assert_allclose(A[k], single[0], rtol=0, atol=1e-13 * np.abs(single[0]).max())
        np.testing.assert_allclose(B[k], single[1], rtol=0, atol=1e-13 * np.abs(single[1]).max())
        for j in range(12):
            e = np.zeros(12)
            e[j] = 1e-6
            column = (independent_derivative(p, state + e, speed)
                      - independent_derivative(p, state - e, speed)) / 2e-6
            np.testing.assert_allclose(A[k][:, j], column, rtol=1e-6, atol=1e-6)
        for j in range(4):
            e = np.zeros(4)
            e[j] = 1e-3
            column = (independent_derivative(p, state, speed + e)
                      - independent_derivative(p, state, speed - e)) / 2e-3
            np.testing.assert_allclose(B[k][:, j], column, rtol=1e-6, atol=1e-9)
    A_d, B_d = dynamics.discretize(states, speeds, 0.01, method="euler")
    np.testing.assert_allclose(A_d, np.eye(12) + 0.01 * A, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(B_d, 0.01 * B, rtol=1e-15, atol=1e-15)


def test_torque_free_tumble_conserves_energy_and_momentum():
    """Rotors stopped, spinning about a non-principal axis: 1/2 w^T I w and R I w stay
    constant to RK4's order and the centre of mass falls on the free-fall parabola."""
    name = "crazyflie_x"
    dynamics = generated(name)
    p = physical(name)
    x0 = np.zeros(12)
    x0[6:9] = [0.3, -0.2, 1.0]
    x0[9:12] = [0.4, -0.3, 6.0]
    flight = fly(dynamics, x0, lambda t, x: (np.zeros(4), np.zeros(12)), 2.0, 1e-4)

    def invariants(state):
        phi, theta, psi = state[3:6]
        rotation = np.array(sympy.lambdify(model(name).x[3:6], model(name).rotation)(
            phi, theta, psi), dtype=float)
        omega = state[9:12]
        return 0.5 * omega @ p["I"] @ omega, rotation @ p["I"] @ omega

    energy0, momentum0 = invariants(flight.x[0])
    for state in flight.x[::2000]:
        energy, momentum = invariants(state)
        assert abs(energy - energy0) < 1e-9 * energy0
        assert np.abs(momentum - momentum0).max() < 1e-9 * np.abs(momentum0).max()
    assert np.ptp(flight.x[:, 3:6], axis=0).max() > 0.1       # it really tumbles
    t = flight.t[:, None]
    parabola = x0[6:9] * t + 0.5 * np.array([0, 0, -p["g"]]) * t ** 2
    np.testing.assert_allclose(flight.x[:, 0:3], parabola, atol=1e-10)


def test_inverse_mixer_flags_infeasible_commands():
    dynamics = generated("crazyflie_x")
    hover = dynamics.hover()
    speeds, clamped = dynamics.rotor_speeds(dynamics.mixer(hover))
    np.testing.assert_allclose(speeds, hover, rtol=1e-13)
    assert clamped == 0
    _, clamped = dynamics.rotor_speeds([0.05, 0.0, 0.0, 1e-2])     # yaw beyond thrust
    assert clamped > 0
    speeds, clamped = dynamics.rotor_speeds(np.array([[0.3, 0, 0, 0], [0.01, 0.01, 0, 0]]))
    assert speeds.shape == (2, 4) and clamped > 0


def write(tmp_path, change):
    document = yaml.safe_load((ROOT / "symdyn" / "robots" / "crazyflie_x.yaml").read_text())
    change(document)
    path = tmp_path / "quad.yaml"
    path.write_text(yaml.safe_dump(document))
    return path


@pytest.mark.parametrize("change, key, words", [
    (lambda d: d.pop("mass"), "mass", "missing"),
    (lambda d: d.update(mass=-1), "mass", "positive"),
    (lambda d: d.update(configuration="h"), "configuration", "plus"),
    (lambda d: d.update(rotor_directions=[1, 1, 1]), "rotor_directions", "four"),
    (lambda d: d.update(rotor_directions=[1, 2, 1, -1]), "rotor_directions", "four"),
    (lambda d: d.update(propellers=4), "propellers", "unknown key"),
    (lambda d: d.update(arm_length="__import__('os')"), "arm_length", "bad expression"),
])
def test_bad_quadrotor_files(tmp_path, change, key, words):
    path = write(tmp_path, change)
    with pytest.raises(RobotFileError) as caught:
        symdyn.load_robot(path)
    assert caught.value.key == key and words in str(caught.value)
    assert str(path) in str(caught.value)


def test_symbolic_quadrotor_parameters(tmp_path):
    path = write(tmp_path, lambda d: d.update(mass="m", arm_length="l"))
    robot = symdyn.load_robot(path)
    assert robot.parameter_names == ("l", "m")
    eom = symdyn.derive(robot)
    point = {**{s: 0 for s in eom.x}, **dict(zip(eom.u, eom.hover_speeds))}
    assert all(sympy.simplify(e.xreplace(point)) == 0 for e in eom.f)


def test_simulate_flies_the_steps(tmp_path):
    csv = tmp_path / "flight.csv"
    result = CliRunner().invoke(main, ["simulate", "crazyflie_plus", "--t", "6", "-o",
                                       str(csv)])
    assert result.exit_code == 0, result.stderr
    rows = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert rows.shape == (6001, 17)
    final = rows[-1]
    assert abs(final[3] - 1.0) < 1e-3 and abs(final[6] - 0.5) < 1e-2
    assert np.abs(rows[:, 1:3]).max() < 1e-3


def test_quadrotor_latex_compiles(tmp_path):
    import shutil
    from symdyn.latex import compile_pdf, write_latex
    tex = write_latex(model("crazyflie_x"), tmp_path / "quad.tex")
    text = tex.read_text()
    assert r"\dot{\phi}" in text and "A_{" in text and "B_{" in text
    if shutil.which("pdflatex"):
        compile_pdf(tex)
        assert tex.with_suffix(".log").read_text().count("Overfull \\hbox") <= 2
