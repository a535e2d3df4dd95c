"""Jacobians of one integrator step of dx/dt = f(x, u) with u held over the step (numpy).

With A = df/dx and B = df/du at each stage, the exact Jacobians of

- ``euler`` (explicit):  x+ = x + dt f(x, u):  A_d = I + dt A,  B_d = dt B;
- ``rk4`` (classic):  k1 = f(x, u), k2 = f(x + dt/2 k1, u), k3 = f(x + dt/2 k2, u),
  k4 = f(x + dt k3, u),  x+ = x + dt/6 (k1 + 2 k2 + 2 k3 + k4):  by the chain rule through
  the stages, dk2/dx = A2 (I + dt/2 dk1/dx), dk2/du = A2 dt/2 dk1/du + B2, and so on.

Both are the steps of :mod:`symdyn.runtime.time_stepping` run on the tangent system
(x, X, U) -> (f, A X, A U + B) from (x, I, 0).

Everything broadcasts over leading batch axes.
"""
from __future__ import annotations

import numpy as np

from ..errors import SymdynError
from .time_stepping import euler_step, rk4_step

METHODS = ("rk4", "euler")
#: The methods of a manipulator's ``discretize`` (semi-implicit Euler needs x = (q, dq)).
SECOND_ORDER_METHODS = (*METHODS, "semi-implicit")


def step_jacobians(evaluate, x, u, dt: float, method: str = "rk4"):
    """(A_d, B_d) = d x+/dx, d x+/du of one step of ``method``.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(x, u) -> (f, A, B)`` with shapes (..., N), (..., N, N), (..., N, m).
    x : ndarray (..., N)
    u : ndarray (..., m)
    dt : float
        Step, s.
    method : {"rk4", "euler"}

    Returns
    -------
    A_d : ndarray (..., N, N)
    B_d : ndarray (..., N, m)
    """
    if method not in METHODS:
        raise SymdynError(f"unknown method {method!r}; expected one of {', '.join(METHODS)}")
    dt = float(dt)
    if not (dt > 0 and np.isfinite(dt)):
        raise SymdynError(f"dt must be a positive number of seconds, got {dt}")
    x = np.asarray(x, dtype=float)

    def tangent_rate(t, state):
        """(f, A X, A U + B): the rate of x and of its Jacobians X = dx/dx0, U = dx/du."""
        position, along_x, along_u = state
        f, A, B = evaluate(position, u)
        return f, A @ along_x, A @ along_u + B

    start_u = np.zeros(np.shape(x)[:-1] + (x.shape[-1], np.shape(u)[-1]))
    step = rk4_step if method == "rk4" else euler_step
    _, A_d, B_d = step(tangent_rate, 0.0, (x, np.eye(x.shape[-1]), start_u), dt)
    return A_d, B_d


def semi_implicit_jacobians(evaluate, q, dq, u, dt: float):
    """(A_d, B_d) of one semi-implicit (symplectic) Euler step of a second-order system,
    dq+ = dq + dt a(q, dq, u), q+ = q + dt dq+, for the state x = (q, dq).

    ``evaluate(q, dq, u) -> (a_q, a_dq, a_u)``, the derivatives of the acceleration,
    each (..., n, n) (``a_u`` (..., n, m)).
    """
    dt = float(dt)
    if not (dt > 0 and np.isfinite(dt)):
        raise SymdynError(f"dt must be a positive number of seconds, got {dt}")
    a_q, a_dq, a_u = evaluate(q, dq, u)
    n = a_q.shape[-1]
    identity = np.eye(n)
    velocity_q, velocity_dq, velocity_u = dt * a_q, identity + dt * a_dq, dt * a_u
    A = np.concatenate([np.concatenate([identity + dt * velocity_q, dt * velocity_dq], -1),
                        np.concatenate([velocity_q, velocity_dq], -1)], -2)
    B = np.concatenate([dt * velocity_u, velocity_u], -2)
    return A, B


def state_space(a_q, a_dq, a_u):
    """Continuous A (..., 2n, 2n) and B (..., 2n, m) of dq/dt = dq, d(dq)/dt = a(q, dq, u)
    for x = (q, dq): A = [[0, I], [a_q, a_dq]], B = [[0], [a_u]]."""
    n = a_q.shape[-1]
    batch = a_q.shape[:-2]
    A = np.zeros(batch + (2 * n, 2 * n))
    A[..., :n, n:] = np.eye(n)
    A[..., n:, :n] = a_q
    A[..., n:, n:] = a_dq
    B = np.zeros(batch + (2 * n, a_u.shape[-1]))
    B[..., n:, :] = a_u
    return A, B
