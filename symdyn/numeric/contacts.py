"""Contact-constrained forward dynamics and impulse dynamics on kinematic trees, the numeric
reference in Pinocchio's conventions (``constraintDynamics``, ``impulseDynamics`` with
``RigidConstraintModel`` s), on top of :mod:`symdyn.numeric.tree`.

A contact holds a named frame of the tree still: a point contact (``'3d'``) its origin
(3 constraint rows: the linear velocity), a ``'6d'`` contact (a flat foot, a welded hand)
the whole frame (6 rows: linear, angular).  Rows and forces are expressed in the contact
frame (``'local'``) or in world-aligned axes at the frame's origin
(``'local_world_aligned'``), as the contact model's ``reference_frame`` in Pinocchio.

Contact dynamics
----------------
With ``J`` (m x nv) the stacked contact Jacobians and ``gamma`` (m) their drifts, the
accelerations ``a`` and contact forces ``lambda`` solve the KKT system::

    [ M   J^T ] [  a      ]   [ tau - h(q, v)            ]
    [ J   0   ] [ -lambda ] = [ -(gamma + Baumgarte terms) ]

that is ``M a = tau - h + J^T lambda`` (``lambda`` is the force the ground exerts on
the robot, in the contact's rows) and ``J a + gamma + e = 0``.  The drift ``gamma`` is the
contact frame's acceleration at ``a = 0`` without gravity, ``J'(q, v) v``:

* ``'3d'``: the classical acceleration of the frame's origin (``a + w x v``, the linear
  part of :func:`symdyn.numeric.tree.frame_drift`), local or world-aligned;
* ``'6d'``: the frame's spatial acceleration (linear part ``a``, *without* ``w x v``:
  the derivative of the frame's LOCAL spatial velocity), local, or that 6-vector's two
  halves rotated into world axes for ``'local_world_aligned'``.

The Baumgarte terms ``e = Kp e_p + Kd e_v`` (Pinocchio's ``m_baumgarte_parameters``) drive
the frame to its anchor (the world placement Pinocchio calls ``joint2_placement``,
identity by default): ``e_p = R^T (p - p_anchor)`` for a point, ``log6(M_anchor^-1 M)`` for
a 6-D contact, and ``e_v`` the frame's LOCAL velocity (linear for a point); for
``'local_world_aligned'`` both halves are rotated into world axes by the frame's ``R``.

Pinocchio's proximal regularisation (``ProximalSettings(absolute_accuracy,
relative_accuracy, mu, max_iter)``) solves the damped system repeatedly: with the Delassus
matrix ``G = J M^-1 J^T`` and ``b = -(gamma + e) - J M^-1 (tau - h)``, starting from
``lambda_0 = 0``::

    (G + mu I) lambda_k = b + mu lambda_(k-1),         k = 1 .. max_iter

stopping after the first ``k`` at which ``||G y + gamma + e||_inf <= absolute_accuracy``
(with ``y = -lambda_k``, Pinocchio's residual as it computes it) or
``||lambda_k - lambda_(k-1)||_inf <= relative_accuracy``.  With ``mu = 0`` one step is the
exact KKT solution; ``max_iter = 1`` is a single damped solve.  Then
``a = M^-1 (tau - h + J^T lambda)``.

Impulse dynamics
----------------
The velocity just after an impact that brings the contacts to rest (restitution ``r``,
0 by default) with the impulses ``Lambda``: ``M (v+ - v) = J^T Lambda`` and
``J v+ + mu Lambda = -r J v`` (one damped solve, no iterations, as ``impulseDynamics``).

Everything is plain numpy, one state at a time: the reference for emitted code.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple, Union

import numpy as np

from ..errors import SymdynError
from ..model.spatial import numeric_rotation_quaternion
from ..runtime import configuration
from . import tree
from .tree import LOCAL, LOCAL_WORLD_ALIGNED, REFERENCE_FRAMES, TreeModel

POINT = "3d"
SIX_D = "6d"
CONTACT_KINDS = (POINT, SIX_D)


def _non_negative(value, what) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = float("nan")
    if not np.isfinite(number) or number < 0:
        raise SymdynError(f"{what} must be a finite number >= 0")
    return number


def _placement(value, what):
    if value is None:
        return np.eye(3), np.zeros(3)
    try:
        rotation, translation = value
        rotation = np.array(rotation, dtype=float)
        translation = np.array(translation, dtype=float)
    except (TypeError, ValueError):
        raise SymdynError(f"contact: {what} must be a pair (rotation 3x3, translation 3)") \
            from None
    if rotation.shape != (3, 3) or translation.shape != (3,) \
            or not np.all(np.isfinite(rotation)) or not np.all(np.isfinite(translation)):
        raise SymdynError(f"contact: {what} must be a pair (rotation 3x3, translation 3)")
    if not np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-9) \
            or np.linalg.det(rotation) < 0:
        raise SymdynError(f"contact: {what}: not a rotation matrix")
    rotation.setflags(write=False)
    translation.setflags(write=False)
    return rotation, translation


@dataclass(frozen=True, eq=False)
class Contact:
    """One contact on a named frame.

    Parameters
    ----------
    frame : str or int
        A frame of the tree (name or index).
    kind : {'3d', '6d'}
        A point contact (the frame's origin held) or a 6-D one (the whole frame held).
    reference : {'local', 'local_world_aligned'}
        The axes of the contact's rows and forces.
    position_gain, velocity_gain : float
        Baumgarte gains ``Kp`` (1/s^2) and ``Kd`` (1/s), >= 0.
    anchor : (rotation (3, 3), translation (3,)), optional
        The world placement the Baumgarte terms drive the frame to (identity by default,
        as Pinocchio's ``joint2_placement``).
    """

    frame: Union[str, int]
    kind: str = POINT
    reference: str = LOCAL
    position_gain: float = 0.0
    velocity_gain: float = 0.0
    anchor: tuple = None

    def __post_init__(self):
        where = f"contact on {self.frame!r}"
        if self.kind not in CONTACT_KINDS:
            raise SymdynError(f"{where}: kind {self.kind!r} is not one of "
                              + ", ".join(CONTACT_KINDS))
        if self.reference not in REFERENCE_FRAMES:
            raise SymdynError(f"{where}: reference frame {self.reference!r} is not one of "
                              + ", ".join(REFERENCE_FRAMES))
        for name in ("position_gain", "velocity_gain"):
            object.__setattr__(self, name, _non_negative(getattr(self, name), f"{where}: {name}"))
        object.__setattr__(self, "anchor", _placement(self.anchor, f"{where}: anchor"))

    @property
    def size(self) -> int:
        """The number of constraint rows: 3 or 6."""
        return 3 if self.kind == POINT else 6


@dataclass(frozen=True)
class ProximalSettings:
    """Pinocchio's ``ProximalSettings(absolute_accuracy, relative_accuracy, mu, max_iter)``;
    the defaults are Pinocchio's (``mu = 0``, one iteration: the exact KKT solve)."""

    absolute_accuracy: float = 1e-12
    relative_accuracy: float = 1e-12
    mu: float = 0.0
    max_iterations: int = 1

    def __post_init__(self):
        for name in ("absolute_accuracy", "relative_accuracy", "mu"):
            object.__setattr__(self, name, _non_negative(getattr(self, name),
                                                         f"proximal settings: {name}"))
        if isinstance(self.max_iterations, bool) or not isinstance(self.max_iterations, int) \
                or self.max_iterations < 1:
            raise SymdynError("proximal settings: max_iterations must be an integer >= 1")


class ContactSolution(NamedTuple):
    """``acceleration`` (nv,), ``forces`` (m,) stacked in the order of the contacts (each
    3 or 6: force, then moment about the frame's origin), ``iterations`` of the proximal
    loop."""

    acceleration: np.ndarray
    forces: np.ndarray
    iterations: int


class ImpulseSolution(NamedTuple):
    """``velocity`` (nv,) after the impact and the ``impulses`` (m,) (N s, N m s)."""

    velocity: np.ndarray
    impulses: np.ndarray


def contacts_of(model: TreeModel, contacts) -> tuple:
    """The contacts as :class:`Contact` values: ``Contact``, a frame name (a point
    contact) or ``'NAME:6d'`` / ``'NAME:3d'``; a comma-separated string is split."""
    if isinstance(contacts, str):
        contacts = [item.strip() for item in contacts.split(",") if item.strip()]
    result = []
    for item in contacts:
        if isinstance(item, str):
            name, _, kind = item.partition(":")
            item = Contact(name, kind.lower() or POINT)
        if not isinstance(item, Contact):
            raise SymdynError(f"contact: {item!r} is neither a Contact nor a frame name")
        model.frame_index(item.frame)                   # an unknown frame: one clear error
        result.append(item)
    if not result:
        raise SymdynError("contact: the contact set is empty")
    return tuple(result)


def _rows(contact, six):
    """The contact's rows of a (linear, angular) 6-vector or 6 x nv block."""
    return six[:3] if contact.kind == POINT else six


def contact_jacobian(model: TreeModel, q, contacts) -> np.ndarray:
    """The stacked contact Jacobians ``J`` (m x nv): each contact's frame Jacobian in its
    reference axes, linear rows only for a point contact (Pinocchio's
    ``getConstraintsJacobian``)."""
    contacts = contacts_of(model, contacts)
    return np.vstack([_rows(c, tree.frame_jacobian(model, q, c.frame, c.reference))
                      for c in contacts])


def _local_velocity(model, q, v, contact):
    return tree.frame_jacobian(model, q, contact.frame, LOCAL) @ np.asarray(v, dtype=float)


def _world_aligned(model, q, contact, six):
    rotation = tree.frame_placements(model, q)[model.frame_index(contact.frame)][0]
    return np.concatenate([rotation @ six[:3], rotation @ six[3:]])


def contact_drift(model: TreeModel, q, v, contacts) -> np.ndarray:
    """The stacked drifts ``gamma = J'(q, v) v`` (m,) the contacts' rows see: a point's
    classical acceleration, a 6-D frame's spatial acceleration (module docstring)."""
    contacts = contacts_of(model, contacts)
    parts = []
    for contact in contacts:
        if contact.kind == POINT:
            parts.append(tree.frame_drift(model, q, v, contact.frame, contact.reference)[:3])
            continue
        classical = tree.frame_drift(model, q, v, contact.frame, LOCAL)
        velocity = _local_velocity(model, q, v, contact)
        spatial = np.concatenate([classical[:3] - np.cross(velocity[3:], velocity[:3]),
                                  classical[3:]])
        if contact.reference == LOCAL_WORLD_ALIGNED:
            spatial = _world_aligned(model, q, contact, spatial)
        parts.append(spatial)
    return np.concatenate(parts)


def se3_log(rotation, translation) -> np.ndarray:
    """``log6`` of a placement (R (3, 3), p (3,)): the twist (linear, angular) (6,) with
    ``exp6`` of it the placement, as Pinocchio's ``log6``; the one log6 is the runtime's
    :func:`~symdyn.runtime.configuration.se3_log` of R's quaternion."""
    return configuration.se3_log(numeric_rotation_quaternion(rotation),
                                 np.asarray(translation, dtype=float))


def baumgarte_terms(model: TreeModel, q, v, contacts) -> np.ndarray:
    """The stacked ``e = Kp e_p + Kd e_v`` (m,) (module docstring); zero without gains."""
    contacts = contacts_of(model, contacts)
    placements = tree.frame_placements(model, q)
    parts = []
    for contact in contacts:
        if contact.position_gain == 0.0 and contact.velocity_gain == 0.0:
            parts.append(np.zeros(contact.size))
            continue
        rotation, origin = placements[model.frame_index(contact.frame)]
        anchor_rotation, anchor_origin = contact.anchor
        if contact.kind == POINT:
            position_error = np.concatenate([rotation.T @ (origin - anchor_origin), np.zeros(3)])
        else:                                           # log6(M_anchor^-1 M) = -log6(M^-1 M_a)
            relative = rotation.T @ anchor_rotation
            position_error = -se3_log(relative, rotation.T @ (anchor_origin - origin))
        velocity_error = _local_velocity(model, q, v, contact)
        if contact.kind == POINT:
            velocity_error[3:] = 0.0
        terms = contact.position_gain * position_error + contact.velocity_gain * velocity_error
        if contact.reference == LOCAL_WORLD_ALIGNED:
            terms = _world_aligned(model, q, contact, terms)
        parts.append(_rows(contact, terms))
    return np.concatenate(parts)


def _damped_factor(delassus, mu, contacts):
    """The Cholesky factor of ``G + mu I``, or one clear error where the contacts hold
    the robot in dependent ways (``G`` singular: the same frame twice, a 6-D contact on a
    leg with fewer joints) and ``mu = 0``."""
    try:
        return np.linalg.cholesky(delassus + mu * np.eye(len(delassus)))
    except np.linalg.LinAlgError:
        names = ", ".join(f"{c.frame}:{c.kind}" for c in contacts)
        raise SymdynError(f"contact dynamics: the contacts {names} are not independent "
                          f"(J M^-1 J^T is singular); give a proximal mu > 0") from None


def _solve(factor, rhs):
    return np.linalg.solve(factor.T, np.linalg.solve(factor, rhs))


def contact_dynamics(model: TreeModel, q, v, tau, contacts,
                     settings: ProximalSettings = ProximalSettings()) -> ContactSolution:
    """Forward dynamics under the contacts: ``(a, lambda, iterations)`` of the KKT system
    with Pinocchio's proximal iterations (module docstring), as
    ``pinocchio.constraintDynamics(model, data, q, v, tau, contact_models, contact_datas,
    settings)`` returns ``a`` with ``data.lambda_c`` the forces."""
    contacts = contacts_of(model, contacts)
    tau = np.asarray(tau, dtype=float)
    if tau.shape != (model.nv,):
        raise SymdynError(f"tree model: tau must have shape ({model.nv},), got {tau.shape}")
    factor = np.linalg.cholesky(tree.crba(model, q))
    jacobian = contact_jacobian(model, q, contacts)
    bias = contact_drift(model, q, v, contacts) + baumgarte_terms(model, q, v, contacts)
    free = _solve(factor, tau - tree.nonlinear_effects(model, q, v))
    solved = _solve(factor, jacobian.T)                            # M^-1 J^T
    delassus = jacobian @ solved
    delassus = 0.5 * (delassus + delassus.T)
    damped = _damped_factor(delassus, settings.mu, contacts)
    target = -bias - jacobian @ free
    previous = np.zeros(len(bias))
    iterations = 0
    for iterations in range(1, settings.max_iterations + 1):
        forces = _solve(damped, target + settings.mu * previous)
        absolute = float(np.max(np.abs(bias - delassus @ forces)))
        relative = float(np.max(np.abs(forces - previous)))
        previous = forces
        if absolute <= settings.absolute_accuracy or relative <= settings.relative_accuracy:
            break
    return ContactSolution(free + solved @ previous, previous, iterations)


def impulse_dynamics(model: TreeModel, q, v, contacts, restitution: float = 0.0,
                     mu: float = 0.0) -> ImpulseSolution:
    """The velocity after an impact and the impulses (module docstring), as
    ``pinocchio.impulseDynamics(model, data, q, v, contact_models, contact_datas, r_coeff,
    ProximalSettings(..., mu, ...))`` returns ``v+`` with ``data.impulse_c``."""
    contacts = contacts_of(model, contacts)
    if not 0.0 <= restitution <= 1.0:
        raise SymdynError("impulse dynamics: the restitution must be in [0, 1]")
    if not (np.isfinite(mu) and mu >= 0):
        raise SymdynError("impulse dynamics: mu must be a finite number >= 0")
    v = np.asarray(v, dtype=float)
    factor = np.linalg.cholesky(tree.crba(model, q))
    jacobian = contact_jacobian(model, q, contacts)
    solved = _solve(factor, jacobian.T)
    delassus = jacobian @ solved
    damped = _damped_factor(0.5 * (delassus + delassus.T), mu, contacts)
    impulses = _solve(damped, -(1.0 + restitution) * (jacobian @ v))
    return ImpulseSolution(v + solved @ impulses, impulses)
