"""Forward-dynamics simulation with generated code, and energy accounting.

q̈ = fd(q, q̇, τ) is integrated by classic RK4, by semi-implicit (symplectic) Euler, or by
SciPy's ``solve_ivp`` (DOP853).  After every step the energy balance

    E(t) - E(0) - W(t),    E = 1/2 q̇ᵀ M q̇ + V(q),    W = ∫ (τ - friction(q̇))ᵀ q̇ dt

is checked (W integrated as an extra state by the same scheme); when it drifts past ``drift_tolerance`` relative to
the energy scale, or the state stops being finite, a :class:`SimulationError` says that the
step is too large instead of returning garbage.
"""
from __future__ import annotations

import logging
import math

import numpy as np

from ..errors import SymdynError
from ..progress import progress
from ..runtime.time_stepping import SECOND_ORDER_STEPS, VECTOR_SPACE, EnergyWatch
from .batch import simulate_batch
from .trajectory import SimulationError, Trajectory

log = logging.getLogger(__name__)

METHODS = ("rk4", "semi-implicit", "scipy")
# Default largest relative energy-balance error per method: RK4's is O(dt^4) (more where
# Coulomb friction switches inside a step); symplectic Euler's energy oscillates at O(dt).
DRIFT_TOLERANCES = {"rk4": 1e-3, "semi-implicit": 5e-2, "scipy": 1e-6}
# Absolute slack (J) per method: symplectic Euler's energy error is O(dt) of the energy
# scale of the motion from its very first step, when the kinetic energy is still tiny.
ENERGY_FLOORS = {"rk4": 1e-6, "semi-implicit": 1e-3, "scipy": 1e-6}


#: Most steps one simulation may take (t_end / dt): each step stores the state, so a
#: million steps of a 12-joint arm hold about 300 MB.
MAX_STEPS = 1_000_000


def step_count(t_end: float, dt: float) -> int:
    """round(t_end / dt): both must be finite and positive, and the count from 1 to
    :data:`MAX_STEPS` (a clear error rather than a terabyte allocation)."""
    if not (isinstance(t_end, (int, float)) and isinstance(dt, (int, float))
            and math.isfinite(t_end) and math.isfinite(dt) and dt > 0 and t_end > 0):
        raise SymdynError(f"dt and t_end must be finite and positive, got dt = {dt!r}, "
                          f"t_end = {t_end!r}")
    steps = round(t_end / dt)
    if steps < 1:
        raise SymdynError("t_end must be at least one step long")
    if steps > MAX_STEPS:
        raise SymdynError(f"t_end / dt = {t_end:g} / {dt:g} is {steps:.3g} steps; at most "
                          f"{MAX_STEPS} are allowed (use a larger dt or a shorter t_end)")
    return steps


def energy(dynamics, q, dq, params=None) -> tuple[float, float]:
    """Kinetic 1/2 q̇ᵀ M(q) q̇ and potential V(q) energy (J) from generated code."""
    q, dq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
    mass = dynamics.M(q, params=params)
    kinetic = 0.5 * np.einsum("...i,...ij,...j->...", dq, mass, dq)
    return kinetic, dynamics.V(q, params=params)


def _torque_function(torque, n):
    if callable(torque):
        return torque
    constant = np.broadcast_to(np.asarray(torque, dtype=float), (n,)).copy()
    return lambda t, q, dq: constant


def simulate(dynamics, q0, dq0, torque=0.0, t_end: float = 5.0, dt: float = 1e-3,
             method: str = "rk4", params=None, drift_tolerance: float | None = None,
             energy_floor: float | None = None, show_progress: bool = False,
             record_every: int = 1, threads=None):
    """Integrate q̈ = fd(q, q̇, τ) from (q0, dq0) over [0, t_end] with step ``dt``.

    Given (N, n) initial states, all N trajectories are integrated at once
    (:mod:`symdyn.sim.batch`): with constant torques and the C backend in one call of the
    generated C (``NAME_simulate``, vectorised across states), else with one batched call
    per stage; the result is a :class:`~symdyn.sim.batch.Trajectories`.

    Parameters
    ----------
    dynamics : symdyn.runtime.dynamics.Dynamics
        Loaded generated code (C or numba).
    q0, dq0 : array_like, (n,) or (N, n)
    torque : float, array_like (n,) or (N, n), or callable ``torque(t, q, dq) -> (n,)``
        Applied joint torques (N m / N); held constant over each RK4 stage evaluation.
        For a batch, a callable gets (N, n) arrays and returns (N, n).
    t_end, dt : float
        Duration and step (s).
    method : {"rk4", "semi-implicit", "scipy"}
    params : optional
        Free parameter values, as for the generated functions.
    drift_tolerance : float or None
        Largest allowed |E - E0 - W| relative to the energy scale (the largest of the
        kinetic energy, |V - V0|, |W| and the energy that flowed in or out, ∫|P| dt, so far).
        ``None``: the method's default in ``DRIFT_TOLERANCES``; ``math.inf`` turns the
        check off.
    energy_floor : float or None
        Absolute slack (J) added to the allowed drift, so that the first steps from rest,
        when every energy is tiny, are not judged on round-off and friction switching
        (``None``: the method's default in ``ENERGY_FLOORS``).
    show_progress : bool
        (single state only)
    record_every : int
        Batches: keep every ``record_every``-th step (it must divide the steps).
    threads : int, optional
        Batches: threads to split the states over.

    Returns
    -------
    Trajectory, or Trajectories for (N, n) initial states

    Raises
    ------
    SimulationError
        If the state becomes non-finite or the energy balance drifts past the tolerance
        (for a batch: of any trajectory; the error's ``failed`` lists them and its
        ``trajectories`` holds the result, NaN after each failure).
    """
    if method not in METHODS:
        raise SymdynError(f"unknown method {method!r}; expected one of {', '.join(METHODS)}")
    steps = step_count(t_end, dt)
    if drift_tolerance is None:
        drift_tolerance = DRIFT_TOLERANCES[method]
    if energy_floor is None:
        energy_floor = ENERGY_FLOORS[method]
    if np.ndim(q0) == 2:
        _check_records(np.shape(q0)[0], steps, record_every)
        return simulate_batch(dynamics, q0, dq0, torque, steps, dt, method, params,
                              drift_tolerance, energy_floor, record_every, threads)
    n = dynamics.n
    q = np.array(q0, dtype=float).reshape(n)
    dq = np.array(dq0, dtype=float).reshape(n)
    torque_of = _torque_function(torque, n)
    times = np.arange(steps + 1) * dt
    if method == "scipy":
        return _simulate_scipy(dynamics, q, dq, torque_of, times, params, drift_tolerance,
                               energy_floor)
    return _integrate(dynamics, q, dq, torque_of, times, dt, SECOND_ORDER_STEPS[method],
                      params, drift_tolerance, energy_floor, show_progress)


def _check_records(count: int, steps: int, record_every) -> None:
    """At most 10 * MAX_STEPS states kept by a batch of ``count`` trajectories."""
    records = count * (steps // max(int(record_every), 1) + 1)
    if records > 10 * MAX_STEPS:
        raise SymdynError(f"{count} trajectories of {steps} steps keep {records:.3g} "
                          f"states; at most {10 * MAX_STEPS} are kept (record fewer with "
                          "record_every, or simulate fewer or shorter trajectories)")


def _integrate(dynamics, q, dq, torque_of, times, dt: float, step, params,
               drift_tolerance: float, energy_floor: float, show_progress: bool,
               space=VECTOR_SPACE) -> Trajectory:
    """One state through the steps of ``step`` (:mod:`symdyn.runtime.time_stepping`), its
    energy balance watched after each; the work W and the energy flow are integrated as two
    more states, with the same stages, so that E - E0 - W measures the integration error
    alone.  ``space``: the configuration space the steps move ``q`` on (a floating base's
    :class:`symdyn.runtime.configuration.ConfigurationSpace`; ``q`` (nq,), ``dq`` (nv,))."""
    steps = len(times) - 1

    def rate(t, state):
        """(q̇, q̈, (τ - friction)ᵀ q̇, |τᵀq̇| + |frictionᵀq̇|) at one stage."""
        position, velocity = state[0], state[1]
        tau = torque_of(t, position, velocity)
        power, flow = _power(dynamics, position, velocity, tau, params)
        return velocity, dynamics.fd(position, velocity, tau, params=params), power, flow

    qs = np.empty((steps + 1, len(q)))
    dqs, taus = np.empty((steps + 1, len(dq))), np.empty((steps + 1, len(dq)))
    kinetic, potential, work = np.empty(steps + 1), np.empty(steps + 1), np.zeros(steps + 1)
    qs[0], dqs[0] = q, dq
    taus[0] = torque_of(0.0, q, dq)
    kinetic[0], potential[0] = energy(dynamics, q, dq, params)
    watch = EnergyWatch(kinetic[0], potential[0], drift_tolerance, energy_floor)
    state = (q, dq, work[0], 0.0)
    for k in progress(range(steps), "simulate", show_progress, total=steps):
        state = step(rate, times[k], state, dt, space)
        q, dq, work[k + 1], _ = state
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(dq))):
            raise SimulationError(f"the state is no longer finite at t = {times[k + 1]:.6g} s;"
                                  f" the step dt = {dt:g} s is too large for this motion")
        qs[k + 1], dqs[k + 1] = q, dq
        taus[k + 1] = torque_of(times[k + 1], q, dq)
        kinetic[k + 1], potential[k + 1] = energy(dynamics, q, dq, params)
        if watch.drifted(kinetic[k + 1], potential[k + 1], work[k + 1], state[3]):
            residual = watch.residual(kinetic[k + 1], potential[k + 1], work[k + 1])
            raise SimulationError(
                f"energy drift {abs(residual):.3g} J at t = {times[k + 1]:.6g} s exceeds "
                f"{drift_tolerance:g} of the energy scale {watch.scale:.3g} J; the step "
                f"dt = {dt:g} s is too large (try dt = {dt / 4:g})")
    return Trajectory(times, qs, dqs, taus, kinetic, potential, work)


def _power(dynamics, q, dq, tau, params) -> tuple[float, float]:
    """(τ - friction)ᵀ q̇, the power that changes the mechanical energy, and |τᵀq̇| +
    |frictionᵀq̇|, the rate at which energy flows in and out."""
    friction = dynamics.friction(dq, params=params)
    return float((tau - friction) @ dq), abs(float(tau @ dq)) + abs(float(friction @ dq))


def _simulate_scipy(dynamics, q, dq, torque_of, times, params, drift_tolerance, energy_floor):
    try:
        from scipy.integrate import solve_ivp
    except ImportError:
        raise SymdynError("method 'scipy' needs SciPy (pip install scipy)") from None
    n = dynamics.n

    def derivative(t, state):
        position, velocity = state[:n], state[n:2 * n]
        tau = torque_of(t, position, velocity)
        accel = dynamics.fd(position, velocity, tau, params=params)
        power, _ = _power(dynamics, position, velocity, tau, params)
        return np.concatenate([velocity, accel, [power]])

    solution = solve_ivp(derivative, (times[0], times[-1]), np.concatenate([q, dq, [0.0]]),
                         method="DOP853", t_eval=times, rtol=1e-11, atol=1e-12)
    if not solution.success:
        raise SimulationError(f"solve_ivp failed: {solution.message}")
    qs, dqs, work = solution.y[:n].T, solution.y[n:2 * n].T, solution.y[2 * n]
    taus = np.array([torque_of(t, a, b) for t, a, b in zip(times, qs, dqs)])
    kinetic, potential = energy(dynamics, qs, dqs, params)
    trajectory = Trajectory(times, qs, dqs, taus, np.asarray(kinetic), np.asarray(potential),
                            work)
    if np.isfinite(drift_tolerance):
        scale = max(float(np.max(np.abs(trajectory.kinetic))),
                    float(np.max(np.abs(trajectory.potential - trajectory.potential[0]))),
                    float(np.max(np.abs(work))), 1e-9)
        if np.max(np.abs(trajectory.energy_residual)) > drift_tolerance * scale + energy_floor:
            raise SimulationError("energy drift past the tolerance with solve_ivp")
    return trajectory
