"""The configuration space of a tree on a fixed or free-flying base, in Pinocchio's
conventions (numpy only): ``integrate``, ``difference``, ``normalize``, ``neutral``,
``random_configuration`` and the inverse of the exponential's differential that a
Runge–Kutta step on the manifold needs (:mod:`symdyn.runtime.time_stepping`).

Conventions
-----------
* Fixed base: ``q`` (n,) joint positions, ``v`` (n,) joint velocities; the space is R^n and
  ``integrate(q, v, dt) = q + v dt``.
* Floating base (Pinocchio's ``JointModelFreeFlyer`` at the root): ``q = (p, quat,
  joints)`` with ``p`` (3,) the base position in the world (m) and ``quat = (x, y, z, w)``
  the unit quaternion of the base orientation (scalar last, as Pinocchio and Eigen);
  ``v = (nu, omega, joint velocities)`` with ``nu``, ``omega`` the linear velocity of the
  base origin and the angular velocity, both in the base frame.  nq = nv + 1.  The base
  part is SE(3) with the body twist: ``M(integrate(q, v, dt)) = M(q) exp6(v dt)`` and
  ``difference(q0, q1) = log6(M(q0)^-1 M(q1))``, where for a twist ``(nu, omega)`` with
  ``t = |omega|``

      exp6 = (exp3(omega),  V(omega) nu),   V = I + (1 - cos t)/t^2 [omega]x
                                                  + (t - sin t)/t^3 [omega]x^2,
      V^-1 = I - 1/2 [omega]x + (1 - (t/2) cot(t/2))/t^2 [omega]x^2,

  ``exp3(omega)`` the quaternion ``(sin(t/2) omega / t, cos(t/2))``.  Each coefficient is
  written so that it keeps full precision at small angles (``(1 - cos t)/t^2 = 2
  (sin(t/2)/t)^2``) and a Taylor series takes over below :data:`SMALL_ANGLE`; the angle of
  a ``difference`` is in [0, pi] (its quaternion taken with w >= 0).

Every function takes one configuration (nq,) or a batch (N, nq) (and (nv,) / (N, nv)
velocities) and returns new float64 arrays of the same leading shape.
"""
from __future__ import annotations

import numpy as np

from ..errors import SymdynError

#: Configuration and velocity sizes of the free-flyer part.
BASE_NQ, BASE_NV = 7, 6
#: Below this rotation angle (rad) the series of the coefficients are used (their next
#: terms are below 1e-17 relative there).
SMALL_ANGLE = 1e-4


def sizes(nq: int, floating: bool) -> tuple:
    """``(nq, nv)`` of a configuration of ``nq`` entries (nv = nq - 1 when floating)."""
    if floating and nq < BASE_NQ:
        raise SymdynError(f"a floating-base configuration has at least {BASE_NQ} entries "
                          f"(position, quaternion), got {nq}")
    return nq, nq - 1 if floating else nq


def _array(value, what: str, size: int | None = None) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.ndim not in (1, 2) or (size is not None and array.shape[-1] != size):
        expected = f"({size},) or (N, {size})" if size is not None else "(n,) or (N, n)"
        raise SymdynError(f"{what}: expected shape {expected}, got {array.shape}")
    return array


# -- quaternions and twists on (..., k) arrays -------------------------------------------
def _cross(left, right):
    """``left x right`` over the last axis (..., 3): np.cross's products and differences,
    without its axis handling, which costs more than the arithmetic on one state."""
    a0, a1, a2 = left[..., 0], left[..., 1], left[..., 2]
    b0, b1, b2 = right[..., 0], right[..., 1], right[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _dot(left, right):
    return np.sum(left * right, axis=-1, keepdims=True)


def quaternion_product(left, right) -> np.ndarray:
    """The Hamilton product of quaternions (..., 4), ``(x, y, z, w)``."""
    left_vector, left_scalar = left[..., :3], left[..., 3:]
    right_vector, right_scalar = right[..., :3], right[..., 3:]
    return np.concatenate([left_scalar * right_vector + right_scalar * left_vector
                           + _cross(left_vector, right_vector),
                           left_scalar * right_scalar - _dot(left_vector, right_vector)],
                          axis=-1)


def rotate(quaternion, vector) -> np.ndarray:
    """``R(quat) x`` for unit quaternions (..., 4) and vectors (..., 3):
    ``x + 2 w (u x x) + 2 u x (u x x)`` with ``quat = (u, w)``."""
    axis, scalar = quaternion[..., :3], quaternion[..., 3:]
    turned = _cross(axis, vector)
    return vector + 2.0 * scalar * turned + 2.0 * _cross(axis, turned)


def _conjugate(quaternion):
    return np.concatenate([-quaternion[..., :3], quaternion[..., 3:]], axis=-1)


def _safe(angle):
    """``angle`` with the small ones replaced by 1 (the series serve those)."""
    return np.where(angle < SMALL_ANGLE, 1.0, angle)


def se3_exp(twist) -> tuple:
    """``exp6`` of twists (..., 6) ``(nu, omega)``: ``(unit quaternion (..., 4),
    translation (..., 3))``."""
    linear, angular = twist[..., :3], twist[..., 3:]
    angle = np.linalg.norm(angular, axis=-1, keepdims=True)
    small, safe = angle < SMALL_ANGLE, _safe(angle)
    square = angle * angle
    half_sine = np.where(small, 0.5 - square / 48.0 + square * square / 3840.0,
                         np.sin(0.5 * safe) / safe)                       # sin(t/2)/t
    first = 2.0 * half_sine * half_sine                                  # (1 - cos t)/t^2
    second = np.where(small, 1.0 / 6.0 - square / 120.0 + square * square / 5040.0,
                      (safe - np.sin(safe)) / safe ** 3)                 # (t - sin t)/t^3
    turned = _cross(angular, linear)
    translation = linear + first * turned + second * _cross(angular, turned)
    quaternion = np.concatenate([half_sine * angular, np.cos(0.5 * angle)], axis=-1)
    return quaternion, translation


def se3_log(quaternion, translation) -> np.ndarray:
    """``log6`` of (unit quaternions (..., 4), translations (..., 3)): twists (..., 6)
    ``(nu, omega)`` with ``|omega|`` in [0, pi]."""
    quaternion = np.where(quaternion[..., 3:] < 0, -quaternion, quaternion)
    vector, scalar = quaternion[..., :3], quaternion[..., 3:]
    sine = np.linalg.norm(vector, axis=-1, keepdims=True)          # sin(t/2)
    angle = 2.0 * np.arctan2(sine, scalar)
    tiny = sine < SMALL_ANGLE
    safe_sine = np.where(tiny, 1.0, sine)
    # t / sin(t/2) = 2 atan2(s, w) / s, by its series in s/w where s is small
    safe_scalar = np.where(tiny, scalar, 1.0)                     # w ~ 1 where s is small
    ratio = np.where(tiny, 2.0 / safe_scalar * (1.0 - sine * sine / (3.0 * safe_scalar ** 2)),
                     angle / safe_sine)
    angular = ratio * vector
    small, safe = angle < SMALL_ANGLE, _safe(angle)
    half = 0.5 * safe
    coefficient = np.where(small, 1.0 / 12.0 + angle * angle / 720.0,
                           (1.0 - half * np.cos(half) / np.sin(half)) / (safe * safe))
    turned = _cross(angular, translation)
    linear = translation - 0.5 * turned + coefficient * _cross(angular, turned)
    return np.concatenate([linear, angular], axis=-1)


def motion_cross(left, right) -> np.ndarray:
    """The Lie bracket of se(3), ``[left, right] = left x right`` for twists (..., 6)
    ``(nu, omega)``: ``(omega_l x nu_r + nu_l x omega_r, omega_l x omega_r)``."""
    linear = (_cross(left[..., 3:], right[..., :3])
              + _cross(left[..., :3], right[..., 3:]))
    return np.concatenate([linear, _cross(left[..., 3:], right[..., 3:])], axis=-1)


# -- the configuration space -----------------------------------------------------------
def _joined(*parts) -> np.ndarray:
    """``parts`` (..., k_i) broadcast over their leading axes and joined along the last."""
    leading = np.broadcast_shapes(*(part.shape[:-1] for part in parts))
    return np.concatenate([np.broadcast_to(part, leading + part.shape[-1:]) for part in parts],
                          axis=-1)


def integrate(q, v, dt: float = 1.0, floating: bool = False) -> np.ndarray:
    """The configuration reached from ``q`` moving at ``v`` for ``dt`` (as
    ``pinocchio.integrate(model, q, v * dt)``).

    Parameters
    ----------
    q : array (nq,) or (N, nq)
    v : array (nv,) or (N, nv)
        Velocities (m/s, rad/s); the base twist in the base frame.
    dt : float
        Time (s).
    floating : bool
        Whether ``q`` starts with a free flyer.

    Returns
    -------
    ndarray (nq,) or (N, nq)
        Joints ``q + v dt``; the base ``M(q) exp6(v dt)``, its quaternion in ``q``'s
        hemisphere and of unit norm.
    """
    q = _array(q, "q")
    _, nv = sizes(q.shape[-1], floating)
    v = _array(v, "v", nv) * dt
    if not floating:
        return q + v
    base_quaternion = q[..., 3:7]
    step_quaternion, step_translation = se3_exp(v[..., :BASE_NV])
    quaternion = quaternion_product(base_quaternion, step_quaternion)
    quaternion = np.where(_dot(quaternion, base_quaternion) < 0, -quaternion, quaternion)
    quaternion = quaternion / np.linalg.norm(quaternion, axis=-1, keepdims=True)
    position = q[..., :3] + rotate(base_quaternion, step_translation)
    return _joined(position, quaternion, q[..., BASE_NQ:] + v[..., BASE_NV:])


def difference(q0, q1, floating: bool = False) -> np.ndarray:
    """The velocity (nv,) or (N, nv) that :func:`integrate` turns ``q0`` into ``q1`` over
    unit time (as ``pinocchio.difference``): joints ``q1 - q0``; the base
    ``log6(M(q0)^-1 M(q1))``, its rotation angle in [0, pi] (the quaternions are
    normalised first)."""
    q0, q1 = _array(q0, "q0"), _array(q1, "q1")
    if q0.shape[-1] != q1.shape[-1]:
        raise SymdynError(f"q0 and q1 differ in size: {q0.shape[-1]} and {q1.shape[-1]}")
    sizes(q0.shape[-1], floating)
    if not floating:
        return q1 - q0
    inverse = _conjugate(normalize(q0, True)[..., 3:7])
    relative = quaternion_product(inverse, normalize(q1, True)[..., 3:7])
    translation = rotate(inverse, q1[..., :3] - q0[..., :3])
    return _joined(se3_log(relative, translation), q1[..., BASE_NQ:] - q0[..., BASE_NQ:])


def normalize(q, floating: bool = False) -> np.ndarray:
    """``q`` with its quaternion of unit norm (a copy; unchanged for a fixed base)."""
    q = np.array(_array(q, "q"), dtype=float)
    sizes(q.shape[-1], floating)
    if floating:
        norm = np.linalg.norm(q[..., 3:7], axis=-1, keepdims=True)
        if np.any(norm == 0) or not np.all(np.isfinite(norm)):
            raise SymdynError("q: the base quaternion must be finite and non-zero")
        q[..., 3:7] /= norm
    return q


def neutral(joints: int, floating: bool = False) -> np.ndarray:
    """The neutral configuration (nq,) of a tree of ``joints`` joints: zero joints and,
    floating, the base at the origin with the identity quaternion (0, 0, 0, 1)."""
    q = np.zeros(joints + (BASE_NQ if floating else 0))
    if floating:
        q[6] = 1.0
    return q


def random_quaternions(rng, count: int | None = None) -> np.ndarray:
    """Unit quaternions (4,) or (count, 4), uniform on SO(3) (normalised Gaussians), with
    w >= 0."""
    shape = (4,) if count is None else (count, 4)
    quaternion = rng.standard_normal(shape)
    quaternion /= np.linalg.norm(quaternion, axis=-1, keepdims=True)
    return np.where(quaternion[..., 3:] < 0, -quaternion, quaternion)


def random_configuration(lower, upper, floating: bool = False, rng=None,
                         count: int | None = None, position_range: float = 1.0) -> np.ndarray:
    """Random configurations: joints uniform within ``[lower, upper]`` and, floating, a
    base position uniform in ``[-position_range, position_range]^3`` (m) and a uniform
    random unit quaternion.

    Parameters
    ----------
    lower, upper : array (n,)
        Joint limits (finite, lower <= upper).
    floating : bool
    rng : numpy.random.Generator or int, optional
        The generator or a seed.
    count : int, optional
        A batch of ``count`` configurations (count, nq) instead of one (nq,).
    position_range : float
        Half-width of the base position's box (m).
    """
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    if lower.ndim != 1 or lower.shape != upper.shape or not (
            np.all(np.isfinite(lower)) and np.all(np.isfinite(upper)) and np.all(lower <= upper)):
        raise SymdynError("random_configuration: joint limits must be finite (n,) vectors "
                          "with lower <= upper")
    rng = np.random.default_rng(rng)
    leading = () if count is None else (count,)
    joints = rng.uniform(lower, upper, leading + lower.shape)
    if not floating:
        return joints
    position = rng.uniform(-position_range, position_range, leading + (3,))
    return np.concatenate([position, random_quaternions(rng, count), joints], axis=-1)


def dexp_inverse(u, xi, floating: bool = False) -> np.ndarray:
    """The rate of ``u`` (nv,) or (N, nv) for which ``q(t) = integrate(q0, u(t))`` moves at
    the velocity ``xi``: ``u' = dexp_{-u}^-1(xi) = xi + 1/2 [u, xi] + 1/12 [u, [u, xi]]``
    on the base (the series to the order a fourth-order Runge–Kutta step needs, the
    Runge–Kutta–Munthe-Kaas methods), ``xi`` itself on the joints."""
    u, xi = _array(u, "u"), _array(xi, "xi")
    if not floating:
        return np.broadcast_to(xi, np.broadcast_shapes(u.shape, xi.shape)).copy()
    base_u, base_xi = u[..., :BASE_NV], xi[..., :BASE_NV]
    bracket = motion_cross(base_u, base_xi)
    base = base_xi + 0.5 * bracket + motion_cross(base_u, bracket) / 12.0
    return _joined(base, xi[..., BASE_NV:] + 0.0 * u[..., BASE_NV:])



class ConfigurationSpace:
    """The configuration space of a tree as the time steps move on it
    (:mod:`symdyn.runtime.time_stepping`): ``integrate(q, u)`` and ``dexp_inverse(u, xi)``.

    Parameters
    ----------
    floating : bool
        Whether configurations start with a free flyer.
    """

    def __init__(self, floating: bool):
        self.floating = bool(floating)

    def integrate(self, q, u) -> np.ndarray:
        """:func:`integrate` over unit time."""
        return integrate(q, u, 1.0, self.floating)

    def dexp_inverse(self, u, xi) -> np.ndarray:
        """:func:`dexp_inverse`."""
        return dexp_inverse(u, xi, self.floating)

    def __repr__(self):
        return f"ConfigurationSpace(floating={self.floating})"


__all__ = ["BASE_NQ", "BASE_NV", "ConfigurationSpace", "dexp_inverse", "difference", "integrate", "motion_cross",
           "neutral", "normalize", "quaternion_product", "random_configuration",
           "random_quaternions", "rotate", "se3_exp", "se3_log", "sizes"]
