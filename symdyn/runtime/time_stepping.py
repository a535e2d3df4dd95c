"""Time stepping in Python: the one home of the classic RK4 step, the explicit and the
semi-implicit Euler steps, and the energy-balance watch that the simulations run after
each step (numpy only).

A state is a tuple of arrays (or floats) and ``rate(t, state)`` returns its time
derivative as a tuple of the same length; the steps are, with h = dt,

- ``rk4_step``: k1 = r(t, x), k2 = r(t + h/2, x + h/2 k1), k3 = r(t + h/2, x + h/2 k2),
  k4 = r(t + h, x + h k3),  x+ = x + h/6 (k1 + 2 k2 + 2 k3 + k4);
- ``euler_step``: x+ = x + h r(t, x);
- ``semi_implicit_step`` of a second-order system q̈ = a(q, q̇) with extra states w
  (integrated alongside, e.g. work): q̇+ = q̇ + h a,  q+ = q + h q̇+,  w+ = w + h ẇ.

Every arithmetic operation broadcasts, so one step serves one state (n,), a batch (N, n)
and tangent states (the Jacobians of a step, :mod:`symdyn.runtime.linearization`).  The
generated C's batched simulation (templates/c/simulation.jinja) runs the same schemes.

On a configuration manifold (a floating base: the position and unit quaternion of
:mod:`symdyn.runtime.configuration`) the first state is a configuration ``q`` whose rate is
a velocity ``xi`` (nv) and ``space`` says how to move on it (``space.integrate(q, u)``, the
configuration reached along ``u``, and ``space.dexp_inverse(u, xi)``).  The steps then go
through ``integrate``: Euler ``q+ = integrate(q, h xi)``, the semi-implicit step ``q+ =
integrate(q, h v+)``, and RK4 as the Runge–Kutta–Munthe-Kaas method of order 4 (Munthe-Kaas
1999): with ``u_1 = 0``, ``u_2 = u_3 = h/2 K_(i-1)``, ``u_4 = h K_3`` the stages are at
``q_i = integrate(q, u_i)``, ``K_i = dexp_inverse(u_i, xi(q_i))`` and
``q+ = integrate(q, h/6 (K_1 + 2 K_2 + 2 K_3 + K_4))``; the quaternion is of unit norm after
every stage and step, so its norm does not drift.  The default ``space`` is the vector
space (``integrate(q, u) = q + u``, ``dexp_inverse(u, xi) = xi``), where this is the
classic RK4 above, operation for operation.
"""
from __future__ import annotations

import numpy as np


class VectorSpace:
    """The configuration space R^n: ``integrate(q, u) = q + u``, ``dexp_inverse(u, xi) =
    xi`` (the default of the steps)."""

    @staticmethod
    def integrate(q, u):
        return q + u

    @staticmethod
    def dexp_inverse(u, xi):
        return xi


VECTOR_SPACE = VectorSpace()


def _shifted(state, step, rates):
    return tuple(value + step * rate for value, rate in zip(state, rates))


def _moved(space, origin, u, state, step, rates):
    """The stage state: the configuration ``integrate(origin, u)``, the others shifted."""
    return (space.integrate(origin, u), *_shifted(state[1:], step, rates[1:]))


def rk4_step(rate, t: float, state: tuple, dt: float, space=VECTOR_SPACE) -> tuple:
    """One classic Runge–Kutta step of d(state)/dt = rate(t, state), or on ``space`` the
    Runge–Kutta–Munthe-Kaas step of order 4 (see the module docstring); returns the new
    state."""
    half = 0.5 * dt
    origin = state[0]
    k1 = rate(t, state)
    u2 = half * k1[0]
    k2 = rate(t + half, _moved(space, origin, u2, state, half, k1))
    d2 = space.dexp_inverse(u2, k2[0])
    u3 = half * d2
    k3 = rate(t + half, _moved(space, origin, u3, state, half, k2))
    d3 = space.dexp_inverse(u3, k3[0])
    u4 = dt * d3
    k4 = rate(t + dt, _moved(space, origin, u4, state, dt, k3))
    d4 = space.dexp_inverse(u4, k4[0])
    sixth = dt / 6.0
    rates = ((k1[0], d2, d3, d4), *zip(k1[1:], k2[1:], k3[1:], k4[1:]))
    combined = tuple(sixth * (a + 2 * b + 2 * c + d) for a, b, c, d in rates)
    return (space.integrate(origin, combined[0]),
            *(value + step for value, step in zip(state[1:], combined[1:])))


def euler_step(rate, t: float, state: tuple, dt: float, space=VECTOR_SPACE) -> tuple:
    """One explicit Euler step, x+ = x + dt rate(t, x) (the configuration through
    ``space.integrate``)."""
    rates = rate(t, state)
    return _moved(space, state[0], dt * rates[0], state, dt, rates)


def semi_implicit_step(rate, t: float, state: tuple, dt: float,
                       space=VECTOR_SPACE) -> tuple:
    """One semi-implicit (symplectic) Euler step of a second-order system.

    ``state`` is (q, q̇, w...) and ``rate(t, state)`` returns (q̇, q̈, ẇ...); the velocity
    is updated first and the position moves with the new velocity, the other states by
    explicit Euler: q̇+ = q̇ + dt q̈, q+ = integrate(q, dt q̇+), w+ = w + dt ẇ.
    """
    q, dq, *rest = state
    _, acceleration, *rest_rates = rate(t, state)
    dq = dq + dt * acceleration
    return (space.integrate(q, dt * dq), dq, *_shifted(rest, dt, rest_rates))


#: the steps of a second-order simulation, by method name
SECOND_ORDER_STEPS = {"rk4": rk4_step, "semi-implicit": semi_implicit_step}


class EnergyWatch:
    """The energy balance E(t) - E(0) - W(t) of a simulation, checked after every step.

    E = T + V is the mechanical energy, W the work of the applied torques net of friction
    (integrated as a state by the same scheme, so that the balance measures the
    integration error alone).  A step drifts when

        |T + V - T0 - V0 - W| > tolerance * scale + floor,

    with scale the largest so far of |T|, |V - V0|, |W| and the energy that has flowed in
    or out (∫ |τᵀq̇| + |frictionᵀq̇| dt).  Works on floats (one state) and on (N,) arrays
    (a batch) alike.

    Parameters
    ----------
    kinetic, potential : float or ndarray (N,)
        T0 and V0, J.
    tolerance : float
        Relative tolerance (``math.inf``: never drifts).
    floor : float
        Absolute slack, J.
    """

    def __init__(self, kinetic, potential, tolerance: float, floor: float):
        self.kinetic0, self.potential0 = kinetic, potential
        self.tolerance, self.floor = tolerance, floor
        self.scale = np.abs(kinetic)

    def drifted(self, kinetic, potential, work, flow):
        """Update the scale with one step's energies (J) and return whether (for a batch:
        which) the balance drifted past the tolerance (never, for an infinite one)."""
        if np.ndim(kinetic) == 0:            # one state: plain floats, no array overhead
            self.scale = max(self.scale, abs(kinetic), abs(potential - self.potential0),
                             abs(work), flow)
        else:
            self.scale = np.maximum.reduce([self.scale, np.abs(kinetic),
                                            np.abs(potential - self.potential0), np.abs(work),
                                            flow])
        if not np.isfinite(self.tolerance):
            return np.zeros(np.shape(kinetic), dtype=bool)
        return abs(self.residual(kinetic, potential, work)) > (
            self.tolerance * self.scale + self.floor)

    def residual(self, kinetic, potential, work):
        """T + V - T0 - V0 - W, J."""
        return kinetic + potential - self.kinetic0 - self.potential0 - work
