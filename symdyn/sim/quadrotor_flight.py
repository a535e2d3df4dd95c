"""Flying a quadrotor with its generated model: RK4 on dx/dt = f(x, u) and an LQR on the
hover linearisation.

The scenario of ``symdyn simulate QUADROTOR``: hover at the origin, a step of ``climb`` m
in altitude at t = 0.5 s and a step of ``yaw`` rad in heading at t = t_end / 2, tracked by
u = u* - K (x - x_ref), K the LQR gain of (A, B) with Q = diag(10, 10, 10, 1, 1, 1,
1, 1, 1, 0.1, 0.1, 0.1) and R = 1e-7 I (rotor speeds are large numbers); commands that
need negative squared speeds are clamped by the generated ``rotor_speeds``-style
saturation at zero.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SymdynError
from ..files import write_atomic
from ..model.quadrotor import STATE_NAMES
from ..runtime.time_stepping import rk4_step
from .simulation import step_count


@dataclass(frozen=True)
class Flight:
    """``t`` (K,), ``x`` (K, 12), ``u`` (K, 4) rad/s, ``reference`` (K, 12)."""

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    reference: np.ndarray

    def to_csv(self, path) -> None:
        header = ["t", *STATE_NAMES, "w1", "w2", "w3", "w4"]
        table = np.column_stack([self.t, self.x, self.u])
        lines = [",".join(header)] + [",".join(f"{v:.17g}" for v in row) for row in table]
        write_atomic(path, "\n".join(lines) + "\n")


def lqr_gain(A, B, state_weights, input_weight):
    """K = R^-1 B^T P with P from the continuous algebraic Riccati equation."""
    try:
        from scipy.linalg import solve_continuous_are
    except ImportError:
        raise SymdynError("the quadrotor controller needs SciPy (pip install scipy)") from None
    Q = np.diag(state_weights)
    R = np.eye(B.shape[1]) * input_weight
    P = solve_continuous_are(A, B, Q, R)
    return np.linalg.solve(R, B.T @ P)


def fly(dynamics, x0, control, t_end: float, dt: float, params=None) -> Flight:
    """Integrate dx/dt = f(x, control(t, x)) by RK4 (control held over each step)."""
    steps = step_count(t_end, dt)
    x = np.array(x0, dtype=float)
    times = np.arange(steps + 1) * dt
    states = np.empty((steps + 1, 12))
    inputs = np.empty((steps + 1, 4))
    references = np.empty((steps + 1, 12))
    states[0] = x
    for k in range(steps):
        u, reference = control(times[k], x)
        inputs[k], references[k] = u, reference
        (x,) = rk4_step(lambda t, state: (dynamics.f(state[0], u, params=params),),
                        times[k], (x,), dt)
        if not np.all(np.isfinite(x)):
            raise SymdynError(f"the flight diverged at t = {times[k + 1]:.4g} s")
        states[k + 1] = x
    inputs[-1], references[-1] = control(times[-1], x)
    return Flight(times, states, inputs, references)


def step_scenario(dynamics, t_end: float = 6.0, dt: float = 1e-3, climb: float = 1.0,
                  yaw: float = 0.5, params=None) -> Flight:
    """Hover, then an altitude step and a yaw step under LQR (see the module docstring)."""
    hover = dynamics.hover(params=params)
    A, B = dynamics.A_hover(params=params), dynamics.B_hover(params=params)
    gain = lqr_gain(A, B, [10, 10, 10, 1, 1, 1, 1, 1, 1, 0.1, 0.1, 0.1], 1e-7)

    def reference(t):
        target = np.zeros(12)
        target[2] = climb if t >= 0.5 else 0.0
        target[5] = yaw if t >= t_end / 2 else 0.0
        return target

    def control(t, x):
        target = reference(t)
        u = hover - gain @ (x - target)
        return np.maximum(u, 0.0), target

    return fly(dynamics, np.zeros(12), control, t_end, dt, params)
