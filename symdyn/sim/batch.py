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
from ..runtime.time_stepping import SECOND_ORDER_STEPS, EnergyWatch
from .trajectory import Samples, SimulationError, Trajectory

FAILURES = {1: "the state is no longer finite", 2: "the energy balance drifted past the "
            "tolerance", 3: "the mass matrix is not positive definite"}


@dataclass(frozen=True)
class Trajectories(Samples):
    """N simulated trajectories; arrays over N initial states and K time samples.

    Attributes
    ----------
    t : (K,) s
    q, dq : (N, K, n)
    tau : (N, K, n) applied joint torques
    kinetic, potential, work : (N, K) J
    """

    def __len__(self) -> int:
        return self.q.shape[0]

    def __getitem__(self, index) -> Trajectory:
        """Trajectory ``index`` as a :class:`Trajectory`."""
        return Trajectory(self.t, self.q[index], self.dq[index], self.tau[index],
                          self.kinetic[index], self.potential[index], self.work[index])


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
    singular mass matrix raises from ``fd`` as in the single-state simulation.  The steps
    and the energy watch are :mod:`symdyn.runtime.time_stepping`'s, as for one state."""
    count, n = q0.shape
    step = SECOND_ORDER_STEPS[method]

    def torque_at(t, q, dq):
        if torques is not None:
            return torques
        value = np.asarray(torque(t, q, dq), dtype=float)
        return np.ascontiguousarray(np.broadcast_to(value, (count, n)))

    def rate(t, state):
        """(q̇, q̈, (τ - friction)ᵀ q̇, |τᵀq̇| + |frictionᵀq̇|) of every state at one stage."""
        q, dq = state[0], state[1]
        tau = torque_at(t, q, dq)
        friction = dynamics.friction(dq, params=params, threads=threads)
        power = np.einsum("ij,ij->i", tau - friction, dq)
        flow = np.abs(np.einsum("ij,ij->i", tau, dq)) + np.abs(np.einsum("ij,ij->i",
                                                                          friction, dq))
        return dq, dynamics.fd(q, dq, tau, params=params, threads=threads), power, flow

    def energies(q, dq):
        mass = dynamics.M(q, params=params, threads=threads)
        return (0.5 * np.einsum("ki,kij,kj->k", dq, mass, dq),
                dynamics.V(q, params=params, threads=threads))

    record = _Recorder(count, n, steps // every + 1)
    state = (q0.copy(), dq0.copy(), np.zeros(count), np.zeros(count))
    kinetic, potential = energies(state[0], state[1])
    watch = EnergyWatch(kinetic, potential, drift_tolerance, energy_floor)
    record(0, state, kinetic, potential, torque_at(0.0, state[0], state[1]))
    for index in range(steps):
        state = step(rate, index * dt, state, dt)
        q, dq, work, flow = state
        finite = np.isfinite(q).all(axis=1) & np.isfinite(dq).all(axis=1)
        record.fail(~finite, index + 1, 1)
        kinetic, potential = energies(q, dq)
        record.fail(watch.drifted(kinetic, potential, work, flow), index + 1, 2)
        if (index + 1) % every == 0:
            record((index + 1) // every, state, kinetic, potential,
                   torque_at((index + 1) * dt, q, dq))
        if not record.any_alive:
            break
    return record.results()


class _Recorder:
    """The samples of a batch of ``count`` trajectories and the first failure of each: a
    trajectory is recorded until it fails (NaN after)."""

    def __init__(self, count: int, n: int, samples: int):
        shape = (count, samples)
        self.arrays = {"q": np.full(shape + (n,), np.nan), "dq": np.full(shape + (n,), np.nan),
                       "tau": np.full(shape + (n,), np.nan), "kinetic": np.full(shape, np.nan),
                       "potential": np.full(shape, np.nan), "work": np.full(shape, np.nan)}
        self.failed_step = np.full(count, -1)
        self.failure = np.zeros(count, dtype=int)

    @property
    def any_alive(self) -> bool:
        return bool((self.failed_step < 0).any())

    def fail(self, failed, step: int, code: int) -> None:
        """Mark the trajectories ``failed`` (a mask) that were still alive at ``step``."""
        newly = (self.failed_step < 0) & failed
        self.failed_step[newly] = step
        self.failure[newly] = code

    def __call__(self, sample: int, state, kinetic, potential, tau) -> None:
        alive = self.failed_step < 0
        q, dq, work, _ = state
        for key, value in (("q", q), ("dq", dq), ("tau", tau), ("kinetic", kinetic),
                           ("potential", potential), ("work", work)):
            self.arrays[key][alive, sample] = value[alive]

    def results(self) -> dict:
        return {**self.arrays, "failed_step": self.failed_step, "failure": self.failure}
