"""The loaded module of a kinematic tree (model kind ``tree``): :class:`TreeDynamics`.

Inputs in Pinocchio's conventions: ``q`` (nq: base position and unit quaternion x y z w
for a floating base, then the joints), ``v``, ``a``, ``tau`` (nv: base linear and angular
velocity in the base frame, then the joints).  One state is ``(nq,)`` / ``(nv,)``, a batch
``(N, nq)`` / ``(N, nv)``.  The per-frame functions (``fk``, the Jacobians, the drifts)
return ``{frame name: array}`` in the manifest's order.  A tree with rotors also has
``rotor_forces(q, u)`` and ``fd_rotors(q, v, tau, u)``, ``u`` the rotor speeds (rad/s).
The derivatives ``dtau(q, v, a)`` and ``dfd(q, v, tau)`` return Pinocchio's parts, the
derivative with respect to q in the tangent space of
:func:`symdyn.runtime.configuration.integrate` (nv columns).  What a manipulator's module
has and a tree's does not (``C``, ``friction``, ``V``, ``linearize``, ``discretize``)
raises one :class:`~symdyn.errors.SymdynError` naming what to use instead.
"""
from __future__ import annotations

import keyword
import re

import numpy as np

from ..errors import SymdynError
from .dynamics import Dynamics

CONTACT_KINDS = ("3d", "6d")
_NOT_IN_IDENTIFIER = re.compile(r"[^A-Za-z0-9_]")


def frame_identifier(name: str) -> str:
    """The identifier that stands for a frame in generated names (the parts of ``fk``, the
    Jacobians and drifts; contact and task-space function names): the frame's name with
    every character other than a letter, digit or ``_`` replaced by ``_``, and ``frame_``
    before a name that would start with a digit or be a Python keyword (Allegro's
    ``link_0.0`` -> ``link_0_0``).  The loaded module's per-frame functions are keyed by
    the frames' own names again."""
    text = _NOT_IN_IDENTIFIER.sub("_", str(name))
    if not text or text[0].isdigit() or keyword.iskeyword(text):
        text = "frame_" + text
    return text


def contact_set(text: str, default_kind: str = "3d") -> tuple:
    """The contacts of a set written ``"FL_FOOT,FR_FOOT,HL_FOOT:6d"``: ((frame, kind), ...),
    kind ``'3d'`` (a point contact, ``default_kind``) or ``'6d'``."""
    contacts = []
    for item in str(text).split(","):
        name, _, kind = item.strip().partition(":")
        kind = kind.strip().lower() or default_kind
        if not name or kind not in CONTACT_KINDS:
            raise SymdynError(f"contact set {text!r}: {item.strip()!r} is not a frame name "
                              "or NAME:3d / NAME:6d")
        contacts.append((name.strip(), kind))
    return tuple(contacts)


def contact_function_name(text: str) -> str:
    """The generated function of a contact set: ``contact_dynamics_`` and its frames
    (``_6d`` after a 6-D contact's), joined by ``_``."""
    return "contact_dynamics_" + _set_suffix(text)


def _set_suffix(text: str) -> str:
    return "_".join(frame_identifier(name) + ("_6d" if kind == "6d" else "")
                    for name, kind in contact_set(text))


def impulse_function_name(text: str) -> str:
    """The generated impulse dynamics of a contact set: ``impulse_dynamics_`` and the
    suffix of :func:`contact_function_name`."""
    return "impulse_dynamics_" + _set_suffix(text)


def contact_derivatives_function_name(text: str) -> str:
    """The generated derivatives of a contact set's dynamics:
    ``contact_dynamics_derivatives_`` and the suffix of :func:`contact_function_name`."""
    return "contact_dynamics_derivatives_" + _set_suffix(text)


def task_frame(text: str) -> tuple:
    """(frame, kind) of a task frame written ``"FL_FOOT"`` (all six rows, ``'6d'``, the
    default) or ``"FL_FOOT:3d"`` (the linear rows: a point)."""
    frames = contact_set(text, default_kind="6d")
    if len(frames) != 1:
        raise SymdynError(f"task frame {text!r}: one frame name (NAME or NAME:3d) expected")
    return frames[0]


def task_space_function_name(text: str) -> str:
    """The generated task-space inertia of a frame: ``task_space_inertia_<frame>``, with
    ``_3d`` after it for the linear rows only."""
    name, kind = task_frame(text)
    return "task_space_inertia_" + frame_identifier(name) + ("_3d" if kind == "3d" else "")


def _anchor_input(anchor, q, size: int):
    """``anchor`` ((k, 3) or (3 k,) per state, ``size`` = 3 k) shaped as q's batch plus
    (3 k,); one anchor for a batch of states is repeated for each (the call checks the
    shapes and names what does not fit)."""
    anchor = np.asarray(anchor, dtype=float)
    batch = np.shape(q)[:-1]
    if anchor.size == size and batch:
        return np.broadcast_to(anchor.reshape(size), batch + (size,))
    if anchor.size == size * int(np.prod(batch)) and anchor.shape[-1:] in ((size,), (3,)):
        return anchor.reshape(batch + (size,))
    return anchor


def _not_emitted(name: str, instead: str):
    """A method of :class:`Dynamics` that a tree's module has no function for: it raises
    one SymdynError saying what to use instead."""
    def method(self, *inputs, **options):
        raise SymdynError(f"{self.name}: {name} is not emitted for a tree: {instead}")
    method.__name__ = method.__qualname__ = name
    method.__doc__ = f"Not emitted for a tree ({instead}): raises SymdynError."
    return method


class TreeDynamics(Dynamics):
    """Functions ``M, h, g, tau, fd, fk, jacobian_local, jacobian_world, drift_local,
    drift_world, com, com_jacobian`` and, on a floating base, ``centroidal_map,
    centroidal_drift, centroidal_inertia`` of a generated tree module (``M(q)`` and ``g(q)``
    as :class:`Dynamics`', with n = nv); ``dtau`` and ``dfd`` where the module was emitted
    with its derivatives.

    Attributes
    ----------
    n, nv : int
        Velocity size (joints, plus 6 for a floating base).
    nq : int
        Configuration size (joints, plus 7 for a floating base).
    baumgarte : (float, float)
        The contacts' Baumgarte gains (Kp, Kd), read-only (a constructor argument).
    """

    DIRECT = ("M", "g", "tau", "h", "fd", "com", "com_jacobian", "centroidal_map",
              "centroidal_drift", "centroidal_inertia", "rotor_forces", "fd_rotors")
    RETURNING_PARTS = ("dtau", "dfd")

    def __init__(self, *args, baumgarte=(0.0, 0.0), **keywords):
        self._baumgarte = (float(baumgarte[0]), float(baumgarte[1]))
        super().__init__(*args, **keywords)

    @classmethod
    def manifest_options(cls, manifest: dict) -> dict:
        """The manifest's Baumgarte gains (``baumgarte``: ``Kp``, ``Kd``), where it has
        them, for the constructor."""
        gains = manifest.get("baumgarte")     # checked by manifest.validate_manifest
        return {} if gains is None else {"baumgarte": (gains["Kp"], gains["Kd"])}

    @property
    def nv(self) -> int:
        return self.n

    @property
    def nq(self) -> int:
        return self._functions["M"]["sizes_tuple"][0]

    def __repr__(self):
        return (f"TreeDynamics({self.name!r}, nq={self.nq}, nv={self.nv}, "
                f"backend={self.backend!r}, functions={sorted(self._functions)})")

    def _frames(self, function: str, *inputs, params=None, threads=None) -> dict:
        """``{frame name: array}``: the parts of ``function``, keyed by the frames' own
        names (the manifest's ``labels`` where a name is not an identifier)."""
        parts = self.parts(function, *inputs, params=params, threads=threads)
        labels = self._functions[function].get("labels")
        return dict(zip(labels, parts.values())) if labels else dict(parts)

    def h(self, q, v, params=None, *, out=None, threads=None):
        """Bias forces h = C(q, v) v + g(q) + friction: (nv,) or (N, nv)."""
        return self.call("h", q, v, params=params, out=out, threads=threads)

    def tau(self, q, v, a, params=None, *, out=None, threads=None):
        """Inverse dynamics (RNEA): (nv,) or (N, nv); a floating base's first six entries
        are its wrench (force, moment) in the base frame."""
        return self.call("tau", q, v, a, params=params, out=out, threads=threads)

    def fd(self, q, v, tau, params=None, *, out=None, threads=None):
        """Forward dynamics a = M^-1 (tau - h): (nv,) or (N, nv)."""
        return self.call("fd", q, v, tau, params=params, out=out, threads=threads)

    def fk(self, q, params=None, *, threads=None) -> dict:
        """World placement of each named frame: {frame: (4, 4) or (N, 4, 4)}."""
        return self._frames("fk", q, params=params, threads=threads)

    def jacobian_local(self, q, params=None, *, threads=None) -> dict:
        """Frame Jacobians in the frame's axes (Pinocchio's LOCAL), rows (linear,
        angular): {frame: (6, nv) or (N, 6, nv)}."""
        return self._frames("jacobian_local", q, params=params, threads=threads)

    def jacobian_world(self, q, params=None, *, threads=None) -> dict:
        """Frame Jacobians in world axes at the frame's origin (LOCAL_WORLD_ALIGNED):
        {frame: (6, nv) or (N, 6, nv)}."""
        return self._frames("jacobian_world", q, params=params, threads=threads)

    def drift_local(self, q, v, params=None, *, threads=None) -> dict:
        """Classical acceleration (linear, angular) of each Jacobian frame at a = 0, in
        the frame's axes: {frame: (6,) or (N, 6)}."""
        return self._frames("drift_local", q, v, params=params, threads=threads)

    def drift_world(self, q, v, params=None, *, threads=None) -> dict:
        """The drift in world-aligned axes: {frame: (6,) or (N, 6)}."""
        return self._frames("drift_world", q, v, params=params, threads=threads)

    def rotor_forces(self, q, u, params=None, *, out=None, threads=None):
        """Generalised force of the rotors at speeds u (rad/s), sum_i J_i^T w_i: (nv,) or
        (N, nv) (only a tree with rotors has it)."""
        return self.call("rotor_forces", q, u, params=params, out=out, threads=threads)

    def fd_rotors(self, q, v, tau, u, params=None, *, out=None, threads=None):
        """Forward dynamics with the rotors at speeds u (rad/s):
        M^-1 (tau + rotor_forces(q, u) - h), (nv,) or (N, nv)."""
        return self.call("fd_rotors", q, v, tau, u, params=params, out=out,
                         threads=threads)

    def com(self, q, params=None, *, out=None, threads=None):
        """Centre of mass in the world (m): (3,) or (N, 3)."""
        return self.call("com", q, params=params, out=out, threads=threads)

    def com_jacobian(self, q, params=None, *, out=None, threads=None):
        """Jacobian of the centre of mass, world axes: (3, nv) or (N, 3, nv)."""
        return self.call("com_jacobian", q, params=params, out=out, threads=threads)

    def centroidal_map(self, q, params=None, *, out=None, threads=None):
        """The centroidal momentum matrix A_G (Pinocchio's ``computeCentroidalMap``):
        h_G = A_G v, rows (linear momentum, angular momentum about the centre of mass),
        world axes: (6, nv) or (N, 6, nv)."""
        return self.call("centroidal_map", q, params=params, out=out, threads=threads)

    def centroidal_drift(self, q, v, params=None, *, out=None, threads=None):
        """A'_G v, the rate of the centroidal momentum at a = 0 without gravity
        (``computeCentroidalMapTimeVariation``'s dAg times v): (6,) or (N, 6)."""
        return self.call("centroidal_drift", q, v, params=params, out=out, threads=threads)

    def centroidal_inertia(self, q, params=None, *, out=None, threads=None):
        """The centroidal inertia I_G = [[m 1, 0], [0, I_G]] in world axes about the
        centre of mass (Pinocchio's ``data.Ig`` after ``ccrba``): (6, 6) or (N, 6, 6)."""
        return self.call("centroidal_inertia", q, params=params, out=out, threads=threads)

    def dtau(self, q, v, a, params=None, *, threads=None):
        """Derivatives of the inverse dynamics tau(q, v, a) (Pinocchio's
        ``computeRNEADerivatives`` and names).

        Returns
        -------
        dtau_dq : ndarray (nv, nv) or (N, nv, nv)
            Column j: d/de tau(integrate(q, e e_j), v, a) at e = 0, the tangent space of
            the configuration (a free flyer's columns are its twist in the base frame).
        dtau_dv : ndarray (nv, nv) or (N, nv, nv)
            dtau_i/dv_j; viscous friction adds its coefficient on the diagonal and Coulomb
            friction's sign(v) has zero derivative (as in ``tau``).  dtau/da is M(q).
        """
        self._require_derivatives("dtau")
        return super().dtau(q, v, a, params=params, threads=threads)

    def dfd(self, q, v, tau, params=None, *, threads=None):
        """Derivatives of the forward dynamics a = fd(q, v, tau) (Pinocchio's
        ``computeABADerivatives`` and names): ddq_dx = -M^-1 dtau_dx at a = fd(q, v, tau),
        ddq_dtau = M^-1 (the tree-sparse L^T D L factor of M).

        Returns
        -------
        ddq_dq, ddq_dv, ddq_dtau : ndarray (nv, nv) or (N, nv, nv)
            With respect to q in the tangent space (as :meth:`dtau`), v and tau.
            ``parts("dfd", ...)`` also gives ``ddq`` itself.
        """
        self._require_derivatives("dfd")
        return super().dfd(q, v, tau, params=params, threads=threads)

    def _require_derivatives(self, function: str) -> None:
        if function not in self._functions:
            raise SymdynError(f"{self.name}: {function} was not emitted in this module; emit "
                              "it with derive_tree(robot, derivatives=True) or symdyn emit "
                              "--derivatives")

    C = _not_emitted("C", "use h(q, v) = C(q, v) v + g(q) + friction")
    friction = _not_emitted("friction", "joint friction is part of h and tau")
    V = _not_emitted("V", "the potential energy is -m g . com(q)")
    linearize = _not_emitted("linearize", "use dfd(q, v, tau), in the tangent space of "
                             "symdyn.runtime.configuration.integrate")
    discretize = _not_emitted("discretize", "use dfd(q, v, tau) and symdyn.sim for a step "
                              "on the configuration space")

    @property
    def baumgarte(self) -> tuple:
        """(Kp, Kd), the Baumgarte gains of every contact of the module's contact sets (the
        manifest's ``baumgarte``, given by :func:`symdyn.runtime.load`; (0, 0) without)."""
        return self._baumgarte

    def contact_dynamics(self, contacts: str, q, v, tau, params=None, *, anchor=None,
                         threads=None):
        """Contact-constrained forward dynamics for a contact set emitted with the module
        (``derive_tree(robot, contacts=...)``): (a (nv,), forces (m,)), or batches
        (N, nv), (N, m).  ``forces`` are the ground's on the robot, 3 per point contact
        and 6 (force, moment) per 6-D one, in the contact frame's axes (Pinocchio's
        ``constraintDynamics`` with LOCAL contacts and its default proximal settings,
        ``data.lambda_c``), with the module's Baumgarte gains (:attr:`baumgarte`).

        ``anchor``: where the module was emitted with Baumgarte Kp > 0 (and only there),
        the world positions (m) the k contact points are driven to, (k, 3) or (3 k,), or
        batches (N, k, 3) / (N, 3 k): Pinocchio's ``joint2_placement`` translations."""
        function = contact_function_name(contacts)
        inputs = (q, v, tau)
        takes_anchor = "anchor" in self._functions.get(function, {}).get("inputs", ())
        if function in self._functions and takes_anchor != (anchor is not None):
            gains = self.baumgarte
            raise SymdynError(
                f"{self.name}: contact dynamics {contacts!r} "
                + ("takes anchor=, the world positions (k, 3) of the contact points, as "
                   f"emitted with Baumgarte Kp = {gains[0]:g} > 0" if takes_anchor else
                   f"takes no anchor: emitted with Baumgarte Kp = {gains[0]:g}"))
        if takes_anchor:
            size = self._functions[function]["sizes_tuple"][3]
            inputs += (_anchor_input(anchor, q, size),)
        return self._two_parts(function, ("acceleration", "forces"), inputs, params,
                               threads, f"no contact dynamics emitted for {contacts!r}",
                               "contact_dynamics_")

    def _two_parts(self, function, names, inputs, params, threads, missing, prefix):
        """The parts ``names`` of ``function`` at ``inputs``: the compiled extension's
        views where there is one and neither params nor threads are given."""
        solver = self._contact_solvers().get(function)
        if solver is None:
            solver = self._contact_solver(function, names, missing, prefix)
        if params is None and threads is None:
            return solver(*inputs)
        parts = self.parts(function, *inputs, params=params, threads=threads)
        return tuple(parts[name] for name in names)

    def _contact_solvers(self) -> dict:
        solvers = self.__dict__.get("_solvers_by_set")
        if solvers is None:
            solvers = self.__dict__["_solvers_by_set"] = {}
        return solvers

    def _contact_solver(self, function: str, names, missing: str, prefix: str):
        """The callable inputs -> parts ``names`` of ``function`` (a contact set's, a task
        frame's): the compiled extension's function returning the parts as views where
        there is one (as ``dfd``'s); ``missing`` and the emitted names starting with
        ``prefix`` make the error where the module has no such function."""
        if function not in self._functions:
            emitted = sorted(name for name in self._functions if name.startswith(prefix))
            raise SymdynError(f"{self.name}: {missing}; emitted: "
                              + (", ".join(emitted) or "none"))

        def fallback(*inputs, params=None, threads=None):
            parts = self.parts(function, *inputs, params=params, threads=threads)
            return tuple(parts[name] for name in names)

        compiled = self._caller.direct(function, fallback, self._part_places(function, names))
        solver = compiled if compiled is not None else fallback
        self._contact_solvers()[function] = solver
        return solver

    def impulse_dynamics(self, contacts: str, q, v, params=None, *, threads=None):
        """The velocity just after an impact that brings a contact set emitted with the
        module to rest (restitution 0) and the impulses: (v+ (nv,), impulses (m,)), or
        batches (N, nv), (N, m).  ``v`` is the velocity just before; the impulses are the
        ground's on the robot (N s; a 6-D contact's moment in N m s), in the contact
        frame's axes (Pinocchio's ``impulseDynamics`` with LOCAL contacts, r_coeff = 0,
        mu = 0, ``data.impulse_c``)."""
        return self._two_parts(impulse_function_name(contacts), ("velocity", "impulses"),
                               (q, v), params, threads,
                               f"no impulse dynamics emitted for {contacts!r}",
                               "impulse_dynamics_")

    def contact_dynamics_derivatives(self, contacts: str, q, v, tau, params=None, *,
                                     threads=None):
        """Derivatives of :meth:`contact_dynamics` for a contact set emitted with the module
        and its derivatives (``derive_tree(robot, contacts=..., derivatives=True)``):
        Pinocchio's ``computeConstraintDynamicsDerivatives`` (LOCAL contacts, mu = 0).

        Returns
        -------
        ddq_dq, ddq_dv, ddq_dtau : ndarray (nv, nv) or (N, nv, nv)
            Of the accelerations, with respect to q in the tangent space of
            :func:`symdyn.runtime.configuration.integrate` (as :meth:`dtau`), v and tau.
        dlambda_dq, dlambda_dv, dlambda_dtau : ndarray (m, nv) or (N, m, nv)
            Of the contact forces (as :meth:`contact_dynamics`'s, in the contact frames).
            ``parts(...)`` also gives ``acceleration`` and ``forces`` themselves.
        """
        return self._two_parts(contact_derivatives_function_name(contacts),
                               ("ddq_dq", "ddq_dv", "ddq_dtau", "dlambda_dq", "dlambda_dv",
                                "dlambda_dtau"), (q, v, tau), params, threads,
                               f"no contact dynamics derivatives emitted for {contacts!r} "
                               "(emit the set with --derivatives)",
                               "contact_dynamics_derivatives_")

    def task_space_inertia(self, frame: str, q, params=None, *, threads=None):
        """The task-space inertia of a frame emitted with the module (``task_frames``)
        and its dynamically consistent inverse: (Lambda (m, m), J_bar (nv, m)), or
        batches, with m = 6 for ``"NAME"`` (the frame's LOCAL Jacobian, rows (linear,
        angular) in the frame's axes) and 3 for ``"NAME:3d"`` (its linear rows):
        Lambda = (J M^-1 J^T)^-1, J_bar = M^-1 J^T Lambda (Khatib; the inverse of
        Pinocchio's ``computeDelassusMatrix`` for one LOCAL contact on the frame)."""
        return self._two_parts(task_space_function_name(frame), ("inertia", "inverse"),
                               (q,), params, threads,
                               f"no task-space inertia emitted for {frame!r}",
                               "task_space_inertia_")

__all__ = ["TreeDynamics", "contact_derivatives_function_name", "contact_function_name",
           "contact_set", "impulse_function_name", "task_frame", "task_space_function_name"]
