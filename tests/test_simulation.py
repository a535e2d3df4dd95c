"""Simulation with generated code: energy conservation and its order, friction losses,
step-size errors, the double pendulum against an independent integration, and
computed-torque control in numba and in C."""
import math
import shutil
import subprocess
import sys
from dataclasses import replace
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
import sympy

import symdyn
from helpers import generated, robot
from symdyn.sim.simulation import SimulationError

ROOT = Path(__file__).resolve().parent.parent
PENDULUM = dict(I1=0.05, I2=0.03, g=9.81, l1=1.0, l2=0.8, lc1=0.45, lc2=0.35, m1=1.2, m2=0.9)


@lru_cache(maxsize=None)
def variant(name, friction):
    """A bundled robot with friction removed ("none") or viscous only ("viscous")."""
    original = robot(name)
    links = []
    for link in original.links:
        viscous = link.viscous if friction == "viscous" else sympy.Integer(0)
        if friction == "viscous" and viscous == 0:
            viscous = sympy.Float(0.5)
        links.append(replace(link, viscous=viscous, coulomb=sympy.Integer(0)))
    machine = replace(original, name=f"{name}_{friction}", links=tuple(links))
    folder = Path(symdyn.runtime.cache_root()) / "simulation-tests"
    symdyn.emit(symdyn.derive(machine), "all", folder)
    return folder / machine.name


def dynamics(name, friction="none", backend="c"):
    return symdyn.runtime.load(variant(name, friction), backend=backend)


def pendulum_parameters(model):
    return [PENDULUM[p] for p in model.param_names]


def relative_drift(trajectory):
    """max |E - E0| over the largest kinetic energy reached."""
    energy = trajectory.energy
    return float(np.abs(energy - energy[0]).max() / trajectory.kinetic.max())


def test_puma_energy_is_conserved_and_drift_has_order_four():
    model = dynamics("puma560")
    q0 = np.array([0.3, -0.5, 0.8, 0.2, -0.4, 0.6])
    fine = symdyn.simulate(model, q0, np.zeros(6), 0.0, 5.0, 1e-3)
    assert relative_drift(fine) < 1e-6
    coarse = symdyn.simulate(model, q0, np.zeros(6), 0.0, 5.0, 4e-3)
    half = symdyn.simulate(model, q0, np.zeros(6), 0.0, 5.0, 2e-3)
    ratio = relative_drift(coarse) / relative_drift(half)
    assert 10 < ratio < 26, ratio            # 2^4 = 16 for RK4


def test_two_link_energy_is_conserved():
    model = generated("planar2r", "c")
    params = pendulum_parameters(model)
    trajectory = symdyn.simulate(model, [1.0, -0.5], [0.0, 2.0], 0.0, 5.0, 1e-3,
                                 params=params)
    assert relative_drift(trajectory) < 1e-6
    half = symdyn.simulate(model, [1.0, -0.5], [0.0, 2.0], 0.0, 5.0, 5e-4, params=params)
    coarse = symdyn.simulate(model, [1.0, -0.5], [0.0, 2.0], 0.0, 5.0, 2e-3, params=params)
    assert 10 < relative_drift(coarse) / relative_drift(trajectory) < 26
    assert relative_drift(half) < relative_drift(trajectory)


@pytest.mark.parametrize("backend", ["c", "numba"])
def test_viscous_friction_dissipates_monotonically(backend):
    model = dynamics("puma560", "viscous", backend)
    trajectory = symdyn.simulate(model, [0.3, -0.5, 0.8, 0.2, -0.4, 0.6], np.ones(6), 0.0,
                                 2.0, 1e-3)
    energy = trajectory.energy
    assert np.all(np.diff(energy) <= 1e-12 * np.abs(energy).max())
    assert energy[-1] < energy[0] - 1.0
    # the losses are the friction work: E - E0 - W stays at the integrator's error
    assert np.abs(trajectory.energy_residual).max() < 1e-4 * abs(energy[-1] - energy[0])


def test_double_pendulum_matches_independent_textbook_integration():
    """Spong et al. (2006) section 7.4.1 equations integrated by SciPy, against symdyn's
    RK4 over generated C code, from rest."""
    from scipy.integrate import solve_ivp
    p = PENDULUM

    def textbook(t, state):
        q1, q2, v1, v2 = state
        c2 = math.cos(q2)
        d11 = (p["m1"] * p["lc1"]**2 + p["m2"] * (p["l1"]**2 + p["lc2"]**2
               + 2 * p["l1"] * p["lc2"] * c2) + p["I1"] + p["I2"])
        d12 = p["m2"] * (p["lc2"]**2 + p["l1"] * p["lc2"] * c2) + p["I2"]
        d22 = p["m2"] * p["lc2"]**2 + p["I2"]
        h = -p["m2"] * p["l1"] * p["lc2"] * math.sin(q2)
        phi1 = ((p["m1"] * p["lc1"] + p["m2"] * p["l1"]) * p["g"] * math.cos(q1)
                + p["m2"] * p["lc2"] * p["g"] * math.cos(q1 + q2))
        phi2 = p["m2"] * p["lc2"] * p["g"] * math.cos(q1 + q2)
        mass = np.array([[d11, d12], [d12, d22]])
        bias = np.array([2 * h * v1 * v2 + h * v2**2 + phi1, -h * v1**2 + phi2])
        return [v1, v2, *np.linalg.solve(mass, -bias)]

    times = np.linspace(0.0, 2.0, 201)
    reference = solve_ivp(textbook, (0.0, 2.0), [0.5, -0.3, 0.0, 0.0], method="DOP853",
                          t_eval=times, rtol=1e-13, atol=1e-13)
    model = generated("planar2r", "c")
    ours = symdyn.simulate(model, [0.5, -0.3], [0.0, 0.0], 0.0, 2.0, 2.5e-4,
                           params=pendulum_parameters(model))
    sampled = ours.q[::40]
    assert sampled.shape == (201, 2)
    assert np.abs(sampled - reference.y[:2].T).max() < 1e-9


def test_semi_implicit_and_scipy_methods():
    model = generated("planar2r", "numba")
    params = pendulum_parameters(model)
    rk4 = symdyn.simulate(model, [0.5, -0.3], [0, 0], 0.0, 1.0, 1e-3, params=params)
    scipy_run = symdyn.simulate(model, [0.5, -0.3], [0, 0], 0.0, 1.0, 1e-3, method="scipy",
                                params=params)
    euler = symdyn.simulate(model, [0.5, -0.3], [0, 0], 0.0, 1.0, 1e-4,
                            method="semi-implicit", params=params)
    assert np.abs(rk4.q - scipy_run.q).max() < 1e-8
    assert np.abs(rk4.q[-1] - euler.q[-1]).max() < 1e-2


def test_too_large_a_step_is_reported():
    model = dynamics("puma560")
    with pytest.raises(SimulationError, match="too large"):
        symdyn.simulate(model, [0.3, -0.5, 0.8, 0.2, -0.4, 0.6], np.full(6, 5.0), 0.0, 2.0,
                        0.2)
    # the same motion at a sensible step passes
    symdyn.simulate(model, [0.3, -0.5, 0.8, 0.2, -0.4, 0.6], np.full(6, 5.0), 0.0, 2.0, 1e-3)


def test_constant_torque_and_callable_torque_agree():
    model = dynamics("puma560")
    q0 = np.array([0.1, 0.2, 0.3, 0.0, 0.1, 0.0])
    constant = symdyn.simulate(model, q0, np.zeros(6), np.full(6, 0.5), 0.5, 1e-3)
    called = symdyn.simulate(model, q0, np.zeros(6), lambda t, q, dq: np.full(6, 0.5), 0.5,
                             1e-3)
    np.testing.assert_array_equal(constant.q, called.q)
    assert np.abs(constant.energy_residual).max() < 1e-6 * abs(constant.work[-1]) + 1e-6


def test_energy_function_matches_numeric_kinematics():
    from symdyn.numeric.energy import kinetic_energy, potential_energy
    model = generated("ur5", "c")
    q, dq = np.linspace(-1, 1, 6), np.linspace(0.5, -0.5, 6)
    kinetic, potential = symdyn.energy(model, q, dq)
    machine = robot("ur5")
    assert kinetic == pytest.approx(kinetic_energy(machine, q, dq), rel=1e-12)
    assert potential == pytest.approx(potential_energy(machine, q), rel=1e-12)


def test_computed_torque_in_numba_example():
    result = subprocess.run([sys.executable, str(ROOT / "examples" / "computed_torque.py")],
                            capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stdout + result.stderr
    error = float(result.stdout.split(":")[-1].split()[0])
    assert error < 1e-6


def test_computed_torque_in_c_example(tmp_path):
    compiler = shutil.which("cc") or shutil.which("gcc")
    program = tmp_path / "computed_torque"
    subprocess.run([compiler, "-O2", "-std=c99", "-Wall", "-Werror", "-pedantic",
                    "-I", str(ROOT / "generated" / "puma560"),
                    str(ROOT / "examples" / "computed_torque.c"),
                    str(ROOT / "generated" / "puma560" / "puma560_dynamics.c"), "-lm",
                    "-o", str(program)], check=True, capture_output=True, timeout=300)
    result = subprocess.run([str(program)], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout
    assert float(result.stdout.split(":")[-1].split()[0]) < 1e-6


def test_library_computed_torque_tracks():
    from symdyn.sim.control import computed_torque, quintic_reference
    model = generated("puma560", "c")
    q0 = np.zeros(6)
    target = np.array([0.8, -0.4, 0.6, 0.3, -0.2, 0.5])
    reference = quintic_reference(q0 + 0.02, target, 1.0)
    trajectory = symdyn.simulate(model, q0, np.zeros(6), computed_torque(model, reference),
                                 3.0, 1e-3)
    late = [np.abs(reference(t)[0] - q).max() for t, q in zip(trajectory.t, trajectory.q)
            if t > 1.5]
    assert max(late) < 1e-6


def test_cli_simulate_writes_csv_and_plot(tmp_path):
    from click.testing import CliRunner
    from symdyn.cli import main
    csv, png = tmp_path / "trajectory.csv", tmp_path / "trajectory.png"
    result = CliRunner().invoke(main, ["simulate", "scara", "--q0", "0.1,0.2,0.05", "--t",
                                       "0.5", "--controller", "ctc", "--target",
                                       "0.5,-0.3,0.1", "-o", str(csv), "--plot", str(png)])
    assert result.exit_code == 0, result.output + result.stderr
    header = csv.read_text().splitlines()[0].split(",")
    assert header[:4] == ["t", "q1", "q2", "q3"] and "tau3" in header
    assert len(csv.read_text().splitlines()) == 502
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "tracking error" in result.output


def test_cli_plot_without_matplotlib(monkeypatch, tmp_path):
    import builtins
    from click.testing import CliRunner
    from symdyn.cli import main
    real_import = builtins.__import__

    def fake_import(name, *args, **kwargs):
        if name.startswith("matplotlib"):
            raise ImportError("no matplotlib")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", fake_import)
    result = CliRunner().invoke(main, ["simulate", "scara", "--t", "0.01", "--plot",
                                       str(tmp_path / "x.png")])
    assert result.exit_code == 2 and "needs matplotlib" in result.stderr
    assert not (tmp_path / "x.png").exists()


# ---- many initial states at once (symdyn.sim.batch) --------------------------------------

def batch_states(count, seed=51):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-0.8, 0.8, (count, 6)), rng.uniform(-0.5, 0.5, (count, 6)),
            rng.uniform(-3, 3, (count, 6)))


def assert_same_trajectory(batch, single, tolerance):
    for key in ("q", "dq", "kinetic", "potential", "work"):
        a, b = getattr(batch, key), getattr(single, key)
        scale = max(float(np.abs(b).max()), 1e-12)
        assert float(np.abs(a - b).max()) <= tolerance * scale, key
    np.testing.assert_array_equal(batch.t, single.t)


@pytest.mark.parametrize("method", ["rk4", "semi-implicit"])
@pytest.mark.parametrize("backend", ["c", "numba"])
def test_a_batch_follows_the_single_state_simulations(method, backend):
    """The Puma with its Coulomb and viscous friction: the batch (in generated C for the C
    backend, one batched call per stage for numba) gives each state's single simulation."""
    model = generated("puma560", backend)
    q0, dq0, tau = batch_states(11)
    options = dict(t_end=0.3, dt=1e-3, method=method, drift_tolerance=math.inf)
    batch = symdyn.simulate(model, q0, dq0, tau, **options)
    assert isinstance(batch, symdyn.sim.Trajectories) and len(batch) == 11
    assert batch.q.shape == (11, 301, 6) and batch.kinetic.shape == (11, 301)
    for index in (0, 5, 10):
        single = symdyn.simulate(model, q0[index], dq0[index], tau[index], **options)
        assert_same_trajectory(batch[index], single, 1e-12)
        np.testing.assert_array_equal(batch[index].tau, single.tau)
    assert model.can_integrate == (backend == "c")


def test_batch_threads_subsampling_and_failures():
    model = dynamics("puma560", "viscous")
    q0, dq0, tau = batch_states(70)
    options = dict(t_end=0.2, dt=1e-3, drift_tolerance=1e-6)
    full = symdyn.simulate(model, q0, dq0, tau, **options)
    np.testing.assert_array_equal(symdyn.simulate(model, q0, dq0, tau, threads=2,
                                                  **options).q, full.q)
    every = symdyn.simulate(model, q0, dq0, tau, record_every=10, **options)
    assert every.q.shape == (70, 21, 6)
    np.testing.assert_array_equal(every.q, full.q[:, ::10])
    np.testing.assert_array_equal(every.work, full.work[:, ::10])
    np.testing.assert_allclose(every.t, full.t[::10], rtol=0, atol=1e-15)
    assert np.abs(full.energy_residual).max() < 1e-6 * np.abs(full.energy).max()
    with pytest.raises(symdyn.SymdynError, match="record_every"):
        symdyn.simulate(model, q0, dq0, tau, record_every=7, **options)
    with pytest.raises(symdyn.SymdynError, match="one state at a time"):
        symdyn.simulate(model, q0, dq0, tau, method="scipy", **options)
    # symplectic Euler with a tight tolerance: the states that fail alone fail in the batch
    frictionless = dynamics("puma560")
    strict = dict(t_end=1.0, dt=5e-3, method="semi-implicit", drift_tolerance=2e-2)
    with pytest.raises(SimulationError, match="too large") as caught:
        symdyn.simulate(frictionless, q0[:6], 2 * dq0[:6], 0.0, **strict)
    failed = set(caught.value.failed.tolist())
    assert caught.value.trajectories.q.shape == (6, 201, 6)
    alone = set()
    for index in range(6):
        try:
            symdyn.simulate(frictionless, q0[index], 2 * dq0[index], 0.0, **strict)
        except SimulationError:
            alone.add(index)
    assert failed == alone and 0 < len(failed) < 6
    survivor = min(set(range(6)) - failed)
    assert np.isfinite(caught.value.trajectories.q[survivor]).all()
    assert np.isnan(caught.value.trajectories.q[min(failed), -1]).all()


def test_a_batch_under_a_torque_function():
    """A PD law over the batch (one batched call per stage) gives the single simulations."""
    model = dynamics("puma560", "viscous")
    q0, dq0, _ = batch_states(5)

    def law(t, q, dq):
        return -20.0 * q - 2.0 * dq

    options = dict(t_end=0.2, dt=1e-3, method="rk4")
    batch = symdyn.simulate(model, q0, dq0, law, **options)
    for index in range(5):
        single = symdyn.simulate(model, q0[index], dq0[index], law, **options)
        assert_same_trajectory(batch[index], single, 1e-12)
        np.testing.assert_allclose(batch[index].tau, single.tau, rtol=1e-12, atol=1e-12)
