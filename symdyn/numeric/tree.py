"""The numeric reference for kinematic trees with an optional free-flyer root, in
Pinocchio's conventions (so that results compare and swap with ``pin`` one to one).

Conventions
-----------
* Bodies ``0 .. n-1`` in topological order (every parent before its children,
  :class:`symdyn.model.topology.Topology`); body ``i``'s joint joins ``parents[i]`` (or
  the world, ``-1``) to body ``i``.  The body frame is the joint's child frame.
* Placement of body ``i`` in its parent: ``(R, p) = (R_J, p_J) * X_joint(q_i)`` with
  ``(R_J, p_J)`` the constant joint placement (``x_parent = R_J x + p_J``) and the joint
  motion a rotation ``exp(q_i [a]x)`` (revolute) or a translation ``q_i a`` (prismatic)
  about the unit axis ``a``, or the free flyer's ``(R(quat), position)``.
* Spatial vectors are ``(linear, angular)``: a motion ``(v, w)`` with ``v`` the velocity
  of the point at the frame's origin, a force ``(f, n)`` with ``n`` the moment about the
  origin, both in the body frame (Pinocchio's LOCAL).
* Free flyer (root only): ``q = (position of the base in the world (m), unit quaternion
  x y z w)``, ``v = (linear, angular velocity of the base in the base frame)``, motion
  subspace the 6x6 identity; ``nq = nv + 1`` per free flyer.
* Gravity is the world's acceleration of gravity (m/s^2), ``(0, 0, -9.81)`` by default;
  the recursions start from the base acceleration ``(-gravity, 0)`` as Pinocchio's RNEA.

All functions are plain numpy (float64), one state at a time: this is the reference that
generated code is checked against, not a fast path.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

import numpy as np

from ..errors import SymdynError
from ..model.spatial import (numeric_inverse_motion_transform, numeric_quaternion_rotation,
                             numeric_rotation_about, numeric_skew)
from ..model.topology import WORLD, Topology
from ..model.tree import FLOATING
from .joint_frames import numeric_value, origin_matrix
from ..runtime import configuration

REVOLUTE = "revolute"
PRISMATIC = "prismatic"
FREE_FLYER = "free_flyer"
JOINT_TYPES = (REVOLUTE, PRISMATIC, FREE_FLYER)
LOCAL = "local"
LOCAL_WORLD_ALIGNED = "local_world_aligned"
REFERENCE_FRAMES = (LOCAL, LOCAL_WORLD_ALIGNED)


def _frozen(value, shape, what) -> np.ndarray:
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise SymdynError(f"tree model: {what} must be numbers of shape {shape}") from None
    if array.shape != shape or not np.all(np.isfinite(array)):
        raise SymdynError(f"tree model: {what} must be finite numbers of shape {shape}, "
                          f"got shape {array.shape}")
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class TreeBody:
    """One body of a tree and the joint that carries it.

    Parameters
    ----------
    name : str
    parent : int
        Index of the parent body, ``-1`` for the world.
    joint : {'revolute', 'prismatic', 'free_flyer'}
    rotation, translation : array (3, 3), array (3,)
        The joint placement in the parent frame (m): ``x_parent = R x_joint + p``.
    axis : array (3,)
        Unit joint axis in the joint frame (ignored for a free flyer).
    mass : float
        kg, >= 0.
    com : array (3,)
        Centre of mass in the body frame (m).
    inertia : array (3, 3)
        Rotational inertia about the centre of mass, in body axes (kg m^2), symmetric.
    """

    name: str
    parent: int
    joint: str
    rotation: np.ndarray
    translation: np.ndarray
    axis: np.ndarray
    mass: float
    com: np.ndarray
    inertia: np.ndarray

    def __post_init__(self):
        where = f"body {self.name!r}"
        if self.joint not in JOINT_TYPES:
            raise SymdynError(f"tree model: {where}: joint type {self.joint!r} is not one of "
                              + ", ".join(JOINT_TYPES))
        set_ = object.__setattr__
        set_(self, "rotation", _frozen(self.rotation, (3, 3), f"{where}: rotation"))
        set_(self, "translation", _frozen(self.translation, (3,), f"{where}: translation"))
        set_(self, "axis", _frozen(self.axis, (3,), f"{where}: axis"))
        set_(self, "com", _frozen(self.com, (3,), f"{where}: com"))
        set_(self, "inertia", _frozen(self.inertia, (3, 3), f"{where}: inertia"))
        if not np.allclose(self.rotation.T @ self.rotation, np.eye(3), atol=1e-9) \
                or np.linalg.det(self.rotation) < 0:
            raise SymdynError(f"tree model: {where}: rotation is not a rotation matrix")
        if self.joint != FREE_FLYER and abs(np.linalg.norm(self.axis) - 1.0) > 1e-9:
            raise SymdynError(f"tree model: {where}: axis must be a unit vector")
        try:
            mass = float(self.mass)
        except (TypeError, ValueError):
            mass = float("nan")
        if not np.isfinite(mass) or mass < 0:
            raise SymdynError(f"tree model: {where}: mass must be finite and >= 0")
        set_(self, "mass", mass)
        if not np.allclose(self.inertia, self.inertia.T, atol=1e-12):
            raise SymdynError(f"tree model: {where}: inertia must be symmetric")

    @property
    def nq(self) -> int:
        """Configuration size: 7 for a free flyer, else 1."""
        return 7 if self.joint == FREE_FLYER else 1

    @property
    def nv(self) -> int:
        """Velocity size: 6 for a free flyer, else 1."""
        return 6 if self.joint == FREE_FLYER else 1

    @property
    def spatial_inertia(self) -> np.ndarray:
        """The 6x6 spatial inertia about the body origin, (linear, angular) order:
        ``[[m I, -m [c]x], [m [c]x, I_c - m [c]x [c]x]]``."""
        cross = numeric_skew(self.com)
        return np.block([[self.mass * np.eye(3), -self.mass * cross],
                         [self.mass * cross, self.inertia - self.mass * cross @ cross]])

    @property
    def motion_subspace(self) -> np.ndarray:
        """``S`` (6 x nv) in the body frame: ``(0, a)`` revolute, ``(a, 0)`` prismatic,
        the identity for a free flyer."""
        if self.joint == FREE_FLYER:
            return np.eye(6)
        column = np.zeros(6)
        if self.joint == REVOLUTE:
            column[3:] = self.axis
        else:
            column[:3] = self.axis
        return column.reshape(6, 1)


@dataclass(frozen=True, eq=False)
class TreeFrame:
    """A named frame fixed on a body (a foot, a tool): ``x_body = R x_frame + p``."""

    name: str
    body: int
    rotation: np.ndarray
    translation: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "rotation",
                           _frozen(self.rotation, (3, 3), f"frame {self.name!r}: rotation"))
        object.__setattr__(self, "translation",
                           _frozen(self.translation, (3,), f"frame {self.name!r}: translation"))


@dataclass(frozen=True, eq=False)
class TreeModel:
    """A tree of rigid bodies (optionally on a free-flyer root) with named frames.

    Parameters
    ----------
    bodies : sequence of TreeBody
        In topological order (parent index < own index).  A free flyer may only be the
        joint of body 0, on the world.
    frames : sequence of TreeFrame
        Named frames fixed on bodies.
    gravity : array (3,)
        The world's gravity (m/s^2).

    Notes
    -----
    Any topological numbering works here; Pinocchio's algorithms (its CRBA's column
    blocks) further assume a depth-first numbering (``topology.is_depth_first``), so a
    model meant to be compared with or handed to Pinocchio should be numbered so.
    Attributes computed on construction: ``topology``, ``nq``, ``nv`` and the first
    configuration and velocity index of each body, ``q_index`` and ``v_index``.
    """

    bodies: tuple
    frames: tuple = ()
    gravity: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, -9.81]))

    def __post_init__(self):
        bodies = tuple(self.bodies)
        for item in bodies:
            if not isinstance(item, TreeBody):
                raise SymdynError(f"tree model: bodies must be TreeBody values, not "
                                  f"{type(item).__name__}")
        for item in self.frames:
            if not isinstance(item, TreeFrame):
                raise SymdynError(f"tree model: frames must be TreeFrame values, not "
                                  f"{type(item).__name__}")
        object.__setattr__(self, "bodies", bodies)
        object.__setattr__(self, "frames", tuple(self.frames))
        object.__setattr__(self, "gravity", _frozen(self.gravity, (3,), "gravity"))
        topology = Topology(tuple(b.parent for b in bodies))
        if not topology.is_topological:
            raise SymdynError("tree model: bodies must be in topological order (each "
                              "parent's index below its children's)")
        for index, body in enumerate(bodies):
            if body.joint == FREE_FLYER and (index != 0 or body.parent != WORLD):
                raise SymdynError(f"tree model: body {body.name!r}: a free flyer may only "
                                  f"be the joint of body 0, on the world")
        for frame in self.frames:
            if isinstance(frame.body, bool) or not isinstance(frame.body, (int, np.integer)) \
                    or not 0 <= frame.body < len(bodies):
                raise SymdynError(f"tree model: frame {frame.name!r}: no body {frame.body}")
        object.__setattr__(self, "topology", topology)
        q_index, v_index = [], []
        nq = nv = 0
        for body in bodies:
            q_index.append(nq)
            v_index.append(nv)
            nq += body.nq
            nv += body.nv
        object.__setattr__(self, "q_index", tuple(q_index))
        object.__setattr__(self, "v_index", tuple(v_index))
        object.__setattr__(self, "nq", nq)
        object.__setattr__(self, "nv", nv)

    @property
    def floating(self) -> bool:
        """Whether the root is a free flyer."""
        return bool(self.bodies) and self.bodies[0].joint == FREE_FLYER

    def frame_index(self, frame: Union[int, str]) -> int:
        """The index of a frame given by index or name."""
        if isinstance(frame, str):
            for index, candidate in enumerate(self.frames):
                if candidate.name == frame:
                    return index
            raise SymdynError(f"tree model: no frame named {frame!r}")
        if isinstance(frame, bool) or not isinstance(frame, (int, np.integer)) \
                or not 0 <= frame < len(self.frames):
            raise SymdynError(f"tree model: no frame {frame}")
        return int(frame)

    def neutral(self) -> np.ndarray:
        """The neutral configuration: zero joints, the base at the origin, identity
        quaternion (0, 0, 0, 1)."""
        joints = self.nq - (configuration.BASE_NQ if self.floating else 0)
        return configuration.neutral(joints, self.floating)


# -- spatial algebra on 6-vectors (linear, angular) -------------------------------------
def _cross(left, right):
    """``left x right`` of two 3-vectors (numpy's ``cross`` costs ten times more on
    single vectors)."""
    return np.array([left[1] * right[2] - left[2] * right[1],
                     left[2] * right[0] - left[0] * right[2],
                     left[0] * right[1] - left[1] * right[0]])


def _act(rotation, translation, motion):
    """A motion given in a child frame, in the parent's coordinates."""
    angular = rotation @ motion[3:]
    return np.concatenate([rotation @ motion[:3] + _cross(translation, angular), angular])


def _act_inverse(rotation, translation, motion):
    """A motion given in the parent frame, in the child's coordinates."""
    return np.concatenate([rotation.T @ (motion[:3] - _cross(translation, motion[3:])),
                           rotation.T @ motion[3:]])


def _act_force(rotation, translation, force):
    """A force given in a child frame, in the parent's coordinates."""
    linear = rotation @ force[:3]
    return np.concatenate([linear, _cross(translation, linear) + rotation @ force[3:]])


def _cross_motion(velocity, motion):
    """``v x m`` for motions."""
    return np.concatenate([_cross(velocity[3:], motion[:3]) + _cross(velocity[:3], motion[3:]),
                           _cross(velocity[3:], motion[3:])])


def _cross_force(velocity, force):
    """``v x* f`` for a force."""
    return np.concatenate([_cross(velocity[3:], force[:3]),
                           _cross(velocity[3:], force[3:]) + _cross(velocity[:3], force[:3])])


# -- kinematics ------------------------------------------------------------------------
def _check_vector(vector, size, what):
    array = np.asarray(vector, dtype=float)
    if array.shape != (size,):
        raise SymdynError(f"tree model: {what} must have shape ({size},), got {array.shape}")
    return array


def joint_placements(model: TreeModel, q) -> list:
    """The placement ``(R, p)`` of each body in its parent (or the world) at ``q``."""
    q = _check_vector(q, model.nq, "q")
    placements = []
    for body, start in zip(model.bodies, model.q_index):
        if body.joint == FREE_FLYER:
            rotation = numeric_quaternion_rotation(q[start + 3:start + 7])
            translation = q[start:start + 3]
        elif body.joint == REVOLUTE:
            rotation = numeric_rotation_about(body.axis, q[start])
            translation = np.zeros(3)
        else:
            rotation = np.eye(3)
            translation = body.axis * q[start]
        placements.append((body.rotation @ rotation,
                           body.translation + body.rotation @ translation))
    return placements


def body_placements(model: TreeModel, q) -> list:
    """The placement ``(R, p)`` of each body frame in the world at ``q``."""
    world = []
    for body, (rotation, translation) in zip(model.bodies, joint_placements(model, q)):
        if body.parent == WORLD:
            world.append((rotation, translation))
        else:
            parent_rotation, parent_translation = world[body.parent]
            world.append((parent_rotation @ rotation,
                          parent_translation + parent_rotation @ translation))
    return world


def frame_placements(model: TreeModel, q) -> list:
    """The placement ``(R, p)`` of each named frame in the world at ``q`` (Pinocchio's
    ``data.oMf``)."""
    bodies = body_placements(model, q)
    placements = []
    for frame in model.frames:
        rotation, translation = bodies[frame.body]
        placements.append((rotation @ frame.rotation,
                           translation + rotation @ frame.translation))
    return placements


def _velocities(model, q, v, a, gravity):
    """Body velocities and accelerations (body frame), forward pass."""
    v = _check_vector(v, model.nv, "v")
    a = _check_vector(a, model.nv, "a")
    placements = joint_placements(model, q)
    base = np.concatenate([-model.gravity, np.zeros(3)]) if gravity else np.zeros(6)
    velocities, accelerations = [], []
    for index, body in enumerate(model.bodies):
        subspace = body.motion_subspace
        columns = slice(model.v_index[index], model.v_index[index] + body.nv)
        rotation, translation = placements[index]
        if body.parent == WORLD:
            parent_velocity, parent_acceleration = np.zeros(6), base
        else:
            parent_velocity = velocities[body.parent]
            parent_acceleration = accelerations[body.parent]
        joint_velocity = subspace @ v[columns]
        velocity = _act_inverse(rotation, translation, parent_velocity) + joint_velocity
        acceleration = (_act_inverse(rotation, translation, parent_acceleration)
                        + subspace @ a[columns] + _cross_motion(velocity, joint_velocity))
        velocities.append(velocity)
        accelerations.append(acceleration)
    return placements, velocities, accelerations


def body_motions(model: TreeModel, q, v, a=None, with_gravity: bool = False) -> tuple:
    """The spatial velocity and acceleration (6,) of each body in its own frame (LOCAL,
    (linear, angular)), ``(velocities, accelerations)``: the RNEA's forward pass at ``a``
    (zero by default), from the base acceleration ``(-gravity, 0)`` if ``with_gravity``
    else from rest."""
    a = np.zeros(model.nv) if a is None else a
    _, velocities, accelerations = _velocities(model, q, v, a, gravity=with_gravity)
    return velocities, accelerations


# -- dynamics --------------------------------------------------------------------------
def rnea(model: TreeModel, q, v, a) -> np.ndarray:
    """Inverse dynamics ``tau = M(q) a + C(q, v) v + g(q)`` by the recursive
    Newton-Euler algorithm (nv,).  For a free flyer, the first six entries are the wrench
    (force, moment; N, N m) on the base, in the base frame."""
    placements, velocities, accelerations = _velocities(model, q, v, a, gravity=True)
    forces = []
    for body, velocity, acceleration in zip(model.bodies, velocities, accelerations):
        inertia = body.spatial_inertia
        forces.append(inertia @ acceleration + _cross_force(velocity, inertia @ velocity))
    tau = np.zeros(model.nv)
    for index in range(len(model.bodies) - 1, -1, -1):
        body = model.bodies[index]
        start = model.v_index[index]
        tau[start:start + body.nv] = body.motion_subspace.T @ forces[index]
        if body.parent != WORLD:
            forces[body.parent] = forces[body.parent] + _act_force(*placements[index], forces[index])
    return tau


def crba(model: TreeModel, q) -> np.ndarray:
    """The joint-space inertia matrix ``M(q)`` (nv, nv) by the composite-rigid-body
    algorithm: ``I^c_parent += X^T I^c X``, ``M_ij = S_i^T X^T ... I^c_j S_j``."""
    placements = joint_placements(model, q)
    transforms = [numeric_inverse_motion_transform(*placement) for placement in placements]
    composite = [body.spatial_inertia for body in model.bodies]
    for index in range(len(model.bodies) - 1, -1, -1):
        parent = model.bodies[index].parent
        if parent != WORLD:
            composite[parent] = composite[parent] + transforms[index].T @ composite[index] @ transforms[index]
    mass_matrix = np.zeros((model.nv, model.nv))
    for index, body in enumerate(model.bodies):
        rows = slice(model.v_index[index], model.v_index[index] + body.nv)
        force = composite[index] @ body.motion_subspace
        diagonal = body.motion_subspace.T @ force
        mass_matrix[rows, rows] = 0.5 * (diagonal + diagonal.T)   # exactly symmetric
        current = index
        while model.bodies[current].parent != WORLD:
            force = transforms[current].T @ force
            current = model.bodies[current].parent
            other = model.bodies[current]
            columns = slice(model.v_index[current], model.v_index[current] + other.nv)
            block = other.motion_subspace.T @ force
            mass_matrix[columns, rows] = block
            mass_matrix[rows, columns] = block.T
    return mass_matrix


def nonlinear_effects(model: TreeModel, q, v) -> np.ndarray:
    """``h(q, v) = C(q, v) v + g(q)`` (nv,), the RNEA at zero acceleration."""
    return rnea(model, q, v, np.zeros(model.nv))


def gravity(model: TreeModel, q) -> np.ndarray:
    """``g(q)`` (nv,), the RNEA at zero velocity and acceleration."""
    zero = np.zeros(model.nv)
    return rnea(model, q, zero, zero)


def forward_dynamics(model: TreeModel, q, v, tau) -> np.ndarray:
    """``a = M(q)^-1 (tau - h(q, v))`` (nv,), by a Cholesky factorisation of M."""
    tau = _check_vector(tau, model.nv, "tau")
    factor = np.linalg.cholesky(crba(model, q))
    rhs = tau - nonlinear_effects(model, q, v)
    return np.linalg.solve(factor.T, np.linalg.solve(factor, rhs))


def aba(model: TreeModel, q, v, tau) -> np.ndarray:
    """Forward dynamics ``a`` (nv,) by Featherstone's articulated-body algorithm, an
    independent route to :func:`forward_dynamics` (Pinocchio's ``aba``).

    With ``X_i`` the motion transform from the parent to body ``i``: articulated inertias
    ``I^A_i = I_i + sum_children X^T (I^A - U D^-1 U^T) X``, bias forces
    ``p^A_i = v_i x* I_i v_i + sum_children X^T (p^A + I^a c + U D^-1 u)`` with
    ``U = I^A S``, ``D = S^T U``, ``u = tau_i - S^T p^A`` and ``c = v_i x S qd_i``; then
    outward ``a'_i = X_i a_parent + c_i``, ``qdd_i = D^-1 (u - U^T a'_i)``,
    ``a_i = a'_i + S qdd_i`` from ``a_world = (-gravity, 0)``."""
    tau = _check_vector(tau, model.nv, "tau")
    zero = np.zeros(model.nv)
    placements, velocities, _ = _velocities(model, q, v, zero, gravity=False)
    v = np.asarray(v, dtype=float)
    transforms = [numeric_inverse_motion_transform(*placement) for placement in placements]
    count = len(model.bodies)
    articulated, bias, biases = [], [], []
    for index, body in enumerate(model.bodies):
        start = model.v_index[index]
        inertia = body.spatial_inertia
        velocity = velocities[index]
        articulated.append(inertia.copy())
        bias.append(_cross_force(velocity, inertia @ velocity))
        biases.append(_cross_motion(velocity, body.motion_subspace @ v[start:start + body.nv]))
    gains, pivots, residuals = [None] * count, [None] * count, [None] * count
    for index in range(count - 1, -1, -1):
        body = model.bodies[index]
        start = model.v_index[index]
        subspace = body.motion_subspace
        gain = articulated[index] @ subspace
        pivot = subspace.T @ gain
        residual = tau[start:start + body.nv] - subspace.T @ bias[index]
        gains[index], pivots[index], residuals[index] = gain, pivot, residual
        if body.parent != WORLD:
            solved_gain = np.linalg.solve(pivot, gain.T)             # D^-1 U^T
            reduced = articulated[index] - gain @ solved_gain
            reduced_bias = (bias[index] + reduced @ biases[index]
                            + gain @ np.linalg.solve(pivot, residual))
            transform = transforms[index]
            articulated[body.parent] = articulated[body.parent] + transform.T @ reduced @ transform
            bias[body.parent] = bias[body.parent] + transform.T @ reduced_bias
    acceleration = np.zeros(model.nv)
    base = np.concatenate([-model.gravity, np.zeros(3)])
    body_accelerations = []
    for index, body in enumerate(model.bodies):
        start = model.v_index[index]
        parent = base if body.parent == WORLD else body_accelerations[body.parent]
        prime = transforms[index] @ parent + biases[index]
        joint = np.linalg.solve(pivots[index], residuals[index] - gains[index].T @ prime)
        acceleration[start:start + body.nv] = joint
        body_accelerations.append(prime + body.motion_subspace @ joint)
    return acceleration


def kinetic_energy(model: TreeModel, q, v) -> float:
    """``T = 1/2 sum_i v_i^T I_i v_i`` (J) from the body velocities."""
    _, velocities, _ = _velocities(model, q, v, np.zeros(model.nv), gravity=False)
    return 0.5 * sum(float(vel @ body.spatial_inertia @ vel)
                     for body, vel in zip(model.bodies, velocities))


# -- Jacobians, drift, centre of mass -------------------------------------------------
def _world_columns(model, world):
    """Each joint's motion subspace in world coordinates (spatial, about the world
    origin): 6 x nv."""
    columns = np.zeros((6, model.nv))
    for index, body in enumerate(model.bodies):
        rotation, translation = world[index]
        subspace = body.motion_subspace
        start = model.v_index[index]
        for k in range(body.nv):
            columns[:, start + k] = _act(rotation, translation, subspace[:, k])
    return columns


def _support_mask(model, body):
    mask = np.zeros(model.nv, dtype=bool)
    for index in model.topology.support(body):
        mask[model.v_index[index]:model.v_index[index] + model.bodies[index].nv] = True
    return mask


def _point_jacobian(model, columns, body, point):
    """Linear velocity (world axes) of a world point fixed on ``body``: 3 x nv."""
    jacobian = columns[:3] - numeric_skew(point) @ columns[3:]
    jacobian[:, ~_support_mask(model, body)] = 0.0
    return jacobian


def frame_jacobian(model: TreeModel, q, frame, reference: str = LOCAL) -> np.ndarray:
    """The Jacobian (6 x nv) of a named frame: ``(v, w) = J v``, in the frame itself
    (``'local'``) or in world-aligned axes at the frame's origin
    (``'local_world_aligned'``), as Pinocchio's ``getFrameJacobian``."""
    if reference not in REFERENCE_FRAMES:
        raise SymdynError(f"tree model: reference frame {reference!r} is not one of "
                          + ", ".join(REFERENCE_FRAMES))
    index = model.frame_index(frame)
    body = model.frames[index].body
    world = body_placements(model, q)
    rotation, origin = frame_placements(model, q)[index]
    columns = _world_columns(model, world)
    jacobian = np.vstack([_point_jacobian(model, columns, body, origin), columns[3:]])
    jacobian[3:, ~_support_mask(model, body)] = 0.0
    if reference == LOCAL:
        jacobian = np.vstack([rotation.T @ jacobian[:3], rotation.T @ jacobian[3:]])
    return jacobian


def frame_drift(model: TreeModel, q, v, frame, reference: str = LOCAL) -> np.ndarray:
    """The classical acceleration (6,) of a named frame at zero joint acceleration and
    without gravity, ``J'(q, v) v``: linear ``a + w x v`` of the frame's origin and
    angular ``w'``, in the frame (``'local'``) or world-aligned axes, as Pinocchio's
    ``getFrameClassicalAcceleration`` after ``forwardKinematics(q, v, 0)``."""
    if reference not in REFERENCE_FRAMES:
        raise SymdynError(f"tree model: reference frame {reference!r} is not one of "
                          + ", ".join(REFERENCE_FRAMES))
    index = model.frame_index(frame)
    spec = model.frames[index]
    _, velocities, accelerations = _velocities(model, q, v, np.zeros(model.nv), gravity=False)
    velocity = _act_inverse(spec.rotation, spec.translation, velocities[spec.body])
    acceleration = _act_inverse(spec.rotation, spec.translation, accelerations[spec.body])
    drift = np.concatenate([acceleration[:3] + _cross(velocity[3:], velocity[:3]),
                            acceleration[3:]])
    if reference == LOCAL_WORLD_ALIGNED:
        rotation = frame_placements(model, q)[index][0]
        drift = np.concatenate([rotation @ drift[:3], rotation @ drift[3:]])
    return drift


def center_of_mass(model: TreeModel, q) -> np.ndarray:
    """The centre of mass of the whole tree in the world (m), (3,)."""
    world = body_placements(model, q)
    total = sum(body.mass for body in model.bodies)
    if total <= 0:
        raise SymdynError("tree model: the centre of mass needs a positive total mass")
    weighted = sum(body.mass * (rotation @ body.com + translation)
                   for body, (rotation, translation) in zip(model.bodies, world))
    return weighted / total


def center_of_mass_jacobian(model: TreeModel, q) -> np.ndarray:
    """The Jacobian (3 x nv) of the centre of mass in world axes:
    ``sum_i m_i J_i(c_i) / sum_i m_i``, as Pinocchio's ``jacobianCenterOfMass``."""
    world = body_placements(model, q)
    columns = _world_columns(model, world)
    total = sum(body.mass for body in model.bodies)
    if total <= 0:
        raise SymdynError("tree model: the centre of mass needs a positive total mass")
    jacobian = np.zeros((3, model.nv))
    for index, body in enumerate(model.bodies):
        rotation, translation = world[index]
        point = rotation @ body.com + translation
        jacobian += body.mass * _point_jacobian(model, columns, index, point)
    return jacobian / total


# -- configuration space ---------------------------------------------------------------
def integrate(model: TreeModel, q, v, dt: float = 1.0) -> np.ndarray:
    """The configuration reached from ``q`` moving at ``v`` for ``dt`` (nq,), as
    Pinocchio's ``integrate(model, q, v * dt)``: joints ``q + v dt``; a free flyer
    ``M(q) exp6(v dt)`` on SE(3) (the base twist in the base frame).  The one
    implementation is the runtime's (:func:`symdyn.runtime.configuration.integrate`)."""
    q = _check_vector(q, model.nq, "q")
    v = _check_vector(v, model.nv, "v")
    return configuration.integrate(q, v, dt, model.floating)


def difference(model: TreeModel, q0, q1) -> np.ndarray:
    """The velocity (nv,) that :func:`integrate` turns ``q0`` into ``q1`` over unit
    time, as Pinocchio's ``difference``: joints ``q1 - q0``; a free flyer
    ``log6(M(q0)^-1 M(q1))`` (:func:`symdyn.runtime.configuration.difference`)."""
    q0 = _check_vector(q0, model.nq, "q0")
    q1 = _check_vector(q1, model.nq, "q1")
    return configuration.difference(q0, q1, model.floating)


# -- from the symbolic tree ------------------------------------------------------------
def tree_model_of(robot, motor_inertia: str = "refuse") -> TreeModel:
    """The numeric :class:`TreeModel` of a symbolic :class:`symdyn.model.tree.TreeRobot`.

    Every exact value becomes a double (``float`` of the SymPy number; a free parameter is
    an error naming it: substitute values first, ``robot.substitute``).  Bodies: for a
    floating base the free-flyer body 0 (named ``root_joint`` as Pinocchio's, carrying
    ``robot.base_body``), then link k as body k; for a fixed base link k as body k-1.  A
    link's placement is its origin ``Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll)``, its axis and
    inertial data as given (com and inertia about it in the link's frame).  Frames are
    carried over by name on their bodies; on a fixed base the frames on the base body (the
    world: constant placements) are left out.

    Joint friction (``viscous``, ``coulomb``) is not carried: it is no part of the
    rigid-body algorithms, as in Pinocchio, whose ``rnea``, ``crba`` and ``aba`` ignore the
    URDF's ``<dynamics damping friction>`` (read into ``model.damping`` and
    ``model.friction`` only).  Reflected motor inertia (Pinocchio's ``model.armature``,
    added by its ``crba`` and ``aba`` to the diagonal of M; a URDF gives none) is not
    modelled here: a robot with any is refused, unless ``motor_inertia="leave out"`` (the
    caller then adds ``diag(armature)`` to M and ``armature * a`` to tau itself).

    Raises
    ------
    SymdynError
        For a free parameter, or a link with motor inertia.
    """
    def floats(values, what):
        return np.array([numeric_value(value, what) for value in values], dtype=float)

    def inertia_matrix(six, what):
        xx, yy, zz, xy, xz, yz = floats(six, what)
        return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])

    floating = robot.base == FLOATING
    bodies = []
    if floating:
        base = robot.base_body
        bodies.append(TreeBody("root_joint", WORLD, FREE_FLYER, np.eye(3), np.zeros(3),
                               (0.0, 0.0, 1.0), numeric_value(base.mass, "base mass"),
                               floats(base.com, "base com"),
                               inertia_matrix(base.inertia, "base inertia")))
    shift = 1 if floating else 0
    for index, (link, parent) in enumerate(zip(robot.links, robot.parents)):
        name = robot.joint_names[index]
        where = f"link {index + 1} ({name})"
        if motor_inertia != "leave out" and \
                numeric_value(link.reflected_motor_inertia, f"{where} motor inertia") != 0:
            raise SymdynError(f"tree model: {where}: motor inertia (armature) is not "
                              "modelled by the numeric tree")
        matrix = origin_matrix(link.origin)
        bodies.append(TreeBody(
            name, WORLD if parent == WORLD and not floating else parent + shift,
            REVOLUTE if link.is_revolute else PRISMATIC, matrix[:3, :3], matrix[:3, 3],
            floats(link.axis, f"{where} axis"), numeric_value(link.mass, f"{where} mass"),
            floats(link.com, f"{where} com"), inertia_matrix(link.inertia, f"{where} inertia")))
    frames = []
    for frame in robot.frames:
        body = frame.link - 1 + shift
        if body < 0:
            continue
        matrix = origin_matrix(frame.origin)
        frames.append(TreeFrame(frame.name, body, matrix[:3, :3], matrix[:3, 3]))
    return TreeModel(tuple(bodies), tuple(frames),
                     gravity=floats(robot.gravity, "gravity"))
