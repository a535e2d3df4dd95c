"""Simulation of many initial states at once.

:func:`symdyn.sim.simulate` given (N, n) initial states comes here.  With constant torques
and a module that has the generated C's batched simulation (``NAME_simulate``: RK4 or
semi-implicit Euler over blocks of states, vectorised across them), the whole batch is one
call, optionally over several threads; otherwise (numba backend, torques given as a
function ``torque(t, Q, dQ) -> (N, n)``) the same scheme runs with one batched call per
stage.  Either way each trajectory follows the steps of the single-state simulation and
its energy balance is checked after every step with the same tolerances.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SymdynError
from .trajectory import SimulationError, Trajectory

FAILURES = {1: "the state is no longer finite", 2: "the energy balance drifted past the "
            "tolerance", 3: "the mass matrix is not positive definite"}


@dataclass(frozen=True)
class Trajectories:
    """N simulated trajectories; arrays over N initial states and K time samples.

    Attributes
    ----------
    t : (K,) s
    q, dq : (N, K, n)
    tau : (N, K, n) applied joint torques
    kinetic, potential, work : (N, K) J
    """

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    tau: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    work: np.ndarray

    def __len__(self) -> int:
        return self.q.shape[0]

    def __getitem__(self, index) -> Trajectory:
        """Trajectory ``index`` as a :class:`Trajectory`."""
        return Trajectory(self.t, self.q[index], self.dq[index], self.tau[index],
                          self.kinetic[index], self.potential[index], self.work[index])

    @property
    def energy(self) -> np.ndarray:
        """Total mechanical energy E = T + V, (N, K)."""
        return self.kinetic + self.potential

    @property
    def energy_residual(self) -> np.ndarray:
        """E(t) - E(0) - W(t) of each trajectory, (N, K)."""
        return self.energy - self.energy[:, :1] - self.work


def _constant_torques(torque, count: int, n: int):
    if callable(torque):
        return None
    array = np.asarray(torque, dtype=float)
    if array.ndim == 2 and array.shape != (count, n):
        raise SymdynError(f"torque: expected a constant (n,) or (N, n) = ({count}, {n}) "
                          f"array, got shape {array.shape}")
    return np.ascontiguousarray(np.broadcast_to(array, (count, n)))


def simulate_batch(dynamics, q0, dq0, torque, steps: int, dt: float, method: str, params,
                   drift_tolerance: float, energy_floor: float, record_every: int,
                   threads) -> Trajectories:
    """The batched form of :func:`symdyn.sim.simulate` (it checks the common arguments)."""
    n = dynamics.n
    q0 = np.array(q0, dtype=float)
    dq0 = np.array(dq0, dtype=float)
    if q0.ndim != 2 or q0.shape[1] != n or dq0.shape != q0.shape:
        raise SymdynError(f"q0 and dq0: expected two (N, {n}) arrays, got {q0.shape} and "
                          f"{dq0.shape}")
    if method == "scipy":
        raise SymdynError("method 'scipy' integrates one state at a time; use 'rk4' or "
                          "'semi-implicit' for a batch")
    if not (isinstance(record_every, int) and record_every >= 1 and steps % record_every == 0):
        raise SymdynError(f"record_every={record_every!r} must be a positive integer that "
                          f"divides the {steps} steps")
    count = q0.shape[0]
    torques = _constant_torques(torque, count, n)
    if torques is not None and dynamics.can_integrate:
        result = dynamics.integrate(q0, dq0, torques, dt, steps, method, record_every,
                                    drift_tolerance, energy_floor, params, threads)
    else:
        result = _integrate_in_python(dynamics, q0, dq0, torque, torques, dt, steps, method,
                                      record_every, drift_tolerance, energy_floor, params,
                                      threads)
    times = np.arange(steps // record_every + 1) * (record_every * dt)
    tau = result.get("tau")
    if tau is None:
        tau = np.broadcast_to(torques[:, None, :], result["q"].shape)
    trajectories = Trajectories(times, result["q"], result["dq"], tau, result["kinetic"],
                                result["potential"], result["work"])
    _raise_for_failures(result["failed_step"], result["failure"], dt, trajectories)
    return trajectories


def _raise_for_failures(failed_step, failure, dt: float, trajectories) -> None:
    failed = np.flatnonzero(np.asarray(failed_step) >= 0)
    if not len(failed):
        return
    first = int(failed[0])
    code = int(failure[first])
    when = f"t = {failed_step[first] * dt:.6g} s"
    message = (f"{len(failed)} of {len(trajectories)} trajectories failed; the first, "
               f"state {first}: {FAILURES.get(code, 'failed')} at {when}")
    if code != 3:
        message += f"; the step dt = {dt:g} s is too large (try dt = {dt / 4:g})"
    error = SimulationError(message)
    error.failed = failed
    error.trajectories = trajectories
    raise error


def _integrate_in_python(dynamics, q0, dq0, torque, torques, dt, steps, method, every,
                         drift_tolerance, energy_floor, params, threads) -> dict:
    """The batched scheme with one batched call per stage (numba, or torque functions); a
    singular mass matrix raises from ``fd`` as in the single-state simulation."""
    count, n = q0.shape
    samples = steps // every + 1

    def torque_at(t, q, dq):
        if torques is not None:
            return torques
        value = np.asarray(torque(t, q, dq), dtype=float)
        return np.ascontiguousarray(np.broadcast_to(value, (count, n)))

    def rates(t, q, dq):
        tau = torque_at(t, q, dq)
        friction = dynamics.friction(dq, params=params, threads=threads)
        power = np.einsum("ij,ij->i", tau - friction, dq)
        flow = np.abs(np.einsum("ij,ij->i", tau, dq)) + np.abs(np.einsum("ij,ij->i",
                                                                          friction, dq))
        acceleration = dynamics.fd(q, dq, tau, params=params, threads=threads)
        return acceleration, power, flow, tau

    def energies(q, dq):
        mass = dynamics.M(q, params=params, threads=threads)
        return (0.5 * np.einsum("ki,kij,kj->k", dq, mass, dq),
                dynamics.V(q, params=params, threads=threads))

    shape = (count, samples)
    results = {"q": np.full(shape + (n,), np.nan), "dq": np.full(shape + (n,), np.nan),
               "tau": np.full(shape + (n,), np.nan), "kinetic": np.full(shape, np.nan),
               "potential": np.full(shape, np.nan), "work": np.full(shape, np.nan)}
    q, dq = q0.copy(), dq0.copy()
    kinetic0, potential0 = energies(q, dq)
    work, flow = np.zeros(count), np.zeros(count)
    scale = np.abs(kinetic0)
    failed_step = np.full(count, -1)
    failure = np.zeros(count, dtype=int)

    def record(sample, kinetic, potential, tau):
        alive = failed_step < 0
        for key, value in (("q", q), ("dq", dq), ("tau", tau), ("kinetic", kinetic),
                           ("potential", potential), ("work", work)):
            results[key][alive, sample] = value[alive]

    record(0, kinetic0, potential0, torque_at(0.0, q, dq))
    for step in range(steps):
        t = step * dt
        if method == "rk4":
            a1, p1, f1, _ = rates(t, q, dq)
            q2, v2 = q + 0.5 * dt * dq, dq + 0.5 * dt * a1
            a2, p2, f2, _ = rates(t + 0.5 * dt, q2, v2)
            q3, v3 = q + 0.5 * dt * v2, dq + 0.5 * dt * a2
            a3, p3, f3, _ = rates(t + 0.5 * dt, q3, v3)
            q4, v4 = q + dt * v3, dq + dt * a3
            a4, p4, f4, _ = rates(t + dt, q4, v4)
            q = q + dt / 6.0 * (dq + 2 * v2 + 2 * v3 + v4)
            dq = dq + dt / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
            work = work + dt / 6.0 * (p1 + 2 * p2 + 2 * p3 + p4)
            flow = flow + dt / 6.0 * (f1 + 2 * f2 + 2 * f3 + f4)
        else:
            acceleration, power, rate, _ = rates(t, q, dq)
            dq = dq + dt * acceleration
            q = q + dt * dq
            work = work + dt * power
            flow = flow + dt * rate
        alive = failed_step < 0
        finite = np.isfinite(q).all(axis=1) & np.isfinite(dq).all(axis=1)
        newly = alive & ~finite
        failed_step[newly] = step + 1
        failure[newly] = 1
        kinetic, potential = energies(q, dq)
        alive = failed_step < 0
        scale = np.maximum.reduce([scale, np.abs(kinetic), np.abs(potential - potential0),
                                   np.abs(work), flow])
        if np.isfinite(drift_tolerance):
            residual = kinetic + potential - kinetic0 - potential0 - work
            drifted = alive & (np.abs(residual) > drift_tolerance * scale + energy_floor)
            failed_step[drifted] = step + 1
            failure[drifted] = 2
        if (step + 1) % every == 0:
            record((step + 1) // every, kinetic, potential, torque_at((step + 1) * dt, q, dq))
        if not (failed_step < 0).any():
            break
    results["failed_step"] = failed_step
    results["failure"] = failure
    return results
