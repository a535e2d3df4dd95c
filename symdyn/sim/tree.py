"""Simulation of a kinematic tree on a fixed or floating base: the forward dynamics of its
generated module integrated on the configuration space (a floating base's position and
unit quaternion, :mod:`symdyn.runtime.configuration`), with the energy-balance watch of
:mod:`symdyn.sim.simulation` and the momentum a free-floating tree conserves.

The module seen here needs ``nq``, ``nv``, ``fd(q, v, tau)``, ``M(q)``, ``h(q, v)``,
``g(q)``, ``com(q)`` and ``com_jacobian(q)`` (:class:`symdyn.runtime.TreeDynamics`, or
any object with them); a floating base is told by ``nq = nv + 1``.  Its energies are

    T = 1/2 v^T M(q) v,    V(q) = -w . c(q),

with ``c`` the centre of mass and ``w = m g`` the weight (N, world axes), read from the
module itself: the generalised gravity is ``g(q) = -J_c(q)^T w`` (the weight's power is
``w . c'``), solved for ``w`` in least squares at the initial configuration.  Joint friction
is the odd part of ``h`` in ``v`` (``C(q, v) v`` is quadratic in ``v``):
``friction(v) = (h(q, v) - h(q, -v)) / 2``.
"""
from __future__ import annotations

import numpy as np

from ..errors import SymdynError
from ..runtime.configuration import ConfigurationSpace, normalize, rotate
from ..runtime.time_stepping import SECOND_ORDER_STEPS
from .simulation import DRIFT_TOLERANCES, ENERGY_FLOORS, _integrate, step_count
from .trajectory import Trajectory

#: The methods a tree is simulated with (solve_ivp knows no quaternions).
TREE_METHODS = ("rk4", "semi-implicit")


def is_floating(dynamics) -> bool:
    """Whether a tree module's configurations start with a free flyer (nq = nv + 1)."""
    return dynamics.nq == dynamics.nv + 1


def weight(dynamics, q, params=None) -> np.ndarray:
    """The weight ``w = m g`` (3,), N, in world axes, from ``g(q) = -J_c(q)^T w`` (least
    squares; a direction the centre of mass cannot move in is left out, it only adds a
    constant to V)."""
    jacobian = np.asarray(dynamics.com_jacobian(q, params=params))
    gravity = np.asarray(dynamics.g(q, params=params))
    solution, *_ = np.linalg.lstsq(-jacobian.T, gravity, rcond=None)
    return solution


class TreeSystem:
    """A tree module as the simulation sees a manipulator's: ``n`` (= nv), ``fd``, ``M``,
    ``V`` and ``friction`` (the module docstring's energies), and the configuration
    ``space`` its steps move on.

    Parameters
    ----------
    dynamics
        The loaded tree module.
    q_reference : array (nq,)
        Where the weight and the friction's detection are read.
    """

    def __init__(self, dynamics, q_reference, params=None):
        self.dynamics = dynamics
        self.n = dynamics.nv
        self.nq = dynamics.nq
        self.space = ConfigurationSpace(is_floating(dynamics))
        self.q_reference = np.array(q_reference, dtype=float)
        self.weight = weight(dynamics, self.q_reference, params)
        probe = np.linspace(0.5, 1.5, self.n)
        odd = self._odd_part(probe, params)
        scale = float(np.max(np.abs(dynamics.h(self.q_reference, probe, params=params))))
        self.has_friction = bool(np.max(np.abs(odd)) > 1e-12 * max(scale, 1.0))

    def _odd_part(self, v, params):
        h = self.dynamics.h
        return 0.5 * (h(self.q_reference, v, params=params)
                      - h(self.q_reference, -v, params=params))

    def fd(self, q, v, tau, params=None):
        return self.dynamics.fd(q, v, tau, params=params)

    def M(self, q, params=None):
        return self.dynamics.M(q, params=params)

    def V(self, q, params=None):
        """Potential energy ``-w . c(q)`` (J)."""
        return -(np.asarray(self.dynamics.com(q, params=params)) @ self.weight)

    def friction(self, v, params=None):
        """Joint friction forces (nv,), the odd part of ``h`` in ``v``."""
        if not self.has_friction:
            return np.zeros(self.n)
        return self._odd_part(np.asarray(v, dtype=float), params)


def momentum(dynamics, q, v, params=None) -> tuple:
    """The momentum of a free-floating tree: ``(linear (3,) N s, angular (3,) N m s about
    the centre of mass)``, both in world axes.

    The first six rows of ``M(q) v`` are the whole tree's spatial momentum at the base
    origin in base axes, ``(f_b, n_b)``; with the base at ``(p, R)`` and the centre of mass
    at ``c``: ``f = R f_b``, ``L_c = R n_b + (p - c) x f``.  Without external forces both
    are constant; under gravity ``L_c`` is, and ``f`` grows as ``w t``.
    """
    if not is_floating(dynamics):
        raise SymdynError("momentum: the tree has a fixed base (its momentum is not conserved)")
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    base = np.asarray(dynamics.M(q, params=params))[:6] @ v
    linear = rotate(q[3:7], base[:3])
    lever = q[:3] - np.asarray(dynamics.com(q, params=params))
    return linear, rotate(q[3:7], base[3:]) + np.cross(lever, linear)


def simulate_tree(dynamics, q0, v0, torque=0.0, t_end: float = 1.0, dt: float = 1e-3,
                  method: str = "rk4", params=None, drift_tolerance: float | None = None,
                  energy_floor: float | None = None, show_progress: bool = False) -> Trajectory:
    """Integrate a tree's forward dynamics from ``(q0, v0)`` over [0, t_end].

    Parameters
    ----------
    dynamics
        The loaded tree module (see the module docstring).
    q0 : array (nq,)
        Initial configuration; a floating base's quaternion is normalised first.
    v0 : array (nv,)
    torque : float, array (nv,), or callable ``torque(t, q, v) -> (nv,)``
        Joint torques (N m / N) and, floating, the wrench on the base in the base frame
        (its first six entries; zero for a free-floating tree).
    t_end, dt : float
        Duration and step (s).
    method : {"rk4", "semi-implicit"}
        RK4 on the manifold (Runge–Kutta–Munthe-Kaas, :mod:`symdyn.runtime.time_stepping`)
        or the semi-implicit Euler step through ``integrate``.
    drift_tolerance, energy_floor : float, optional
        The energy watch's tolerances, as :func:`symdyn.sim.simulate`.

    Returns
    -------
    Trajectory
        ``q`` (K, nq), ``dq`` (K, nv), ``tau`` (K, nv), the energies and the work.

    Raises
    ------
    SimulationError
        If the state becomes non-finite or the energy balance drifts.
    """
    q, v = checked_start(dynamics, q0, v0, t_end, dt, method)
    return integrate_system(TreeSystem(dynamics, q, params), q, v, torque, t_end, dt, method,
                            params, drift_tolerance, energy_floor, show_progress)


def checked_start(dynamics, q0, v0, t_end: float, dt: float, method: str) -> tuple:
    """``(q0, v0)`` of a tree's simulation as float arrays, a floating base's quaternion
    normalised, after checking the method, the step count and the shapes."""
    if method not in TREE_METHODS:
        raise SymdynError(f"unknown method {method!r} for a tree; expected one of "
                          + ", ".join(TREE_METHODS))
    step_count(t_end, dt)
    q = np.asarray(q0, dtype=float)
    v = np.array(v0, dtype=float)
    if q.shape != (dynamics.nq,) or v.shape != (dynamics.nv,):
        raise SymdynError(f"q0 and v0: expected shapes ({dynamics.nq},) and "
                          f"({dynamics.nv},), got {q.shape} and {v.shape}")
    return normalize(q, is_floating(dynamics)), v


def integrate_system(system, q, v, torque, t_end: float, dt: float, method: str, params,
                     drift_tolerance, energy_floor, show_progress: bool) -> Trajectory:
    """``system`` (a :class:`TreeSystem`) integrated from the checked ``(q, v)``
    (:func:`checked_start`) under ``torque`` (constant or ``torque(t, q, v)``), with the
    method's default tolerances where None."""
    if callable(torque):
        torque_of = torque
    else:
        constant = np.broadcast_to(np.asarray(torque, dtype=float), (system.n,)).copy()
        torque_of = lambda t, position, velocity: constant   # noqa: E731
    times = np.arange(step_count(t_end, dt) + 1) * dt
    return _integrate(system, q, v, torque_of, times, dt, SECOND_ORDER_STEPS[method], params,
                      DRIFT_TOLERANCES[method] if drift_tolerance is None else drift_tolerance,
                      ENERGY_FLOORS[method] if energy_floor is None else energy_floor,
                      show_progress, system.space)


__all__ = ["TREE_METHODS", "TreeSystem", "checked_start", "integrate_system", "is_floating",
           "momentum", "simulate_tree", "weight"]
