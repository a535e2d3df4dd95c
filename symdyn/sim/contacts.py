"""Simulation of a tree held at a fixed contact set: the contact-constrained forward dynamics
of its generated module (``contact_dynamics_<set>``, :meth:`symdyn.runtime.TreeDynamics.
contact_dynamics`) integrated on the configuration space as :mod:`symdyn.sim.tree`
integrates ``fd``, with the contact forces and the contact frames' placements recorded at
every sample.

The contacts are held by their acceleration: the KKT system of the module,

    M a = tau - h + J^T lambda,        J a + gamma + e = 0,

keeps the contact velocity J v where it starts (zero: a v0 that moves a contact is
refused) but, without Baumgarte terms (e = 0), not the position, so the integration error
makes the contact points drift.  A module emitted with Baumgarte gains (``symdyn emit
--contacts SET --baumgarte KP,KD``) corrects it: e = Kp R^T (p - p_anchor) + Kd J v, the
anchors (a module with Kp > 0 takes them) the contact points' positions at t = 0 unless
given.  The trajectory measures the drift, ``position_drift`` (m) and
``orientation_drift`` (rad) of every contact frame against its placement at t = 0.  Ideal
contacts do no work (lambda^T J v = 0; with gains, J v stays at the integration error's
size), so the energy balance of :mod:`symdyn.sim.simulation` still watches the step.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SymdynError
from ..files import write_atomic
from ..model.spatial import numeric_vee
from ..runtime.tree_dynamics import contact_set
from .trajectory import Trajectory
from .tree import TreeSystem, checked_start, integrate_system

#: Largest contact velocity |J v0| (m/s, rad/s) of the initial state, relative to max(1, |v0|).
VELOCITY_TOLERANCE = 1e-9


@dataclass(frozen=True)
class ContactTrajectory(Trajectory):
    """A :class:`~symdyn.sim.Trajectory` at a fixed contact set, with its contacts.

    Attributes
    ----------
    contacts : tuple of (frame, kind)
        The contact set, kind ``'3d'`` (point) or ``'6d'``.
    forces : (K, m)
        The ground's forces on the robot at each sample, in the contact frames' axes (3 per
        point contact, 6 (force, moment) per 6-D one: the module's ``lambda``), N and N m.
    placements : (K, k, 4, 4)
        World placement of each contact frame.
    """

    contacts: tuple
    forces: np.ndarray
    placements: np.ndarray

    @property
    def world_forces(self) -> np.ndarray:
        """The forces in world axes, (K, m): each contact's force (and moment) rotated by
        its frame's orientation; for a flat ground the third entry of a contact is its
        normal force."""
        rotations = self.placements[:, :, :3, :3]
        parts, start = [], 0
        for index, (_, kind) in enumerate(self.contacts):
            for _ in range(2 if kind == "6d" else 1):
                local = self.forces[:, start:start + 3]
                parts.append(np.einsum("kij,kj->ki", rotations[:, index], local))
                start += 3
        return np.concatenate(parts, axis=1)

    @property
    def normal_forces(self) -> np.ndarray:
        """World z of each contact's force, (K, k), N (the normal force on flat ground)."""
        world, columns, start = self.world_forces, [], 0
        for _, kind in self.contacts:
            columns.append(world[:, start + 2])
            start += 6 if kind == "6d" else 3
        return np.stack(columns, axis=1)

    @property
    def position_drift(self) -> np.ndarray:
        """|p(t) - p(0)| of each contact frame's origin, (K, k), m."""
        positions = self.placements[:, :, :3, 3]
        return np.linalg.norm(positions - positions[:1], axis=2)

    @property
    def orientation_drift(self) -> np.ndarray:
        """Angle of R(0)^T R(t) of each contact frame, (K, k), rad (a point contact's
        orientation is free: only a 6-D contact holds it)."""
        rotations = self.placements[:, :, :3, :3]
        relative = np.einsum("kji,tkjl->tkil", rotations[0], rotations)
        cosine = (np.trace(relative, axis1=2, axis2=3) - 1.0) / 2.0
        sine = np.linalg.norm(numeric_vee(relative), axis=-1)
        return np.arctan2(sine, cosine)          # accurate near 0, where arccos is not

    def to_csv(self, path) -> None:
        """The columns of :meth:`Trajectory.to_csv`, then each contact's force in world
        axes (``<frame>_fx ... _fz`` and, 6-D, ``_mx ... _mz``)."""
        nq, nv = self.q.shape[1], self.dq.shape[1]
        header = (["t"] + [f"q{i + 1}" for i in range(nq)] + [f"dq{i + 1}" for i in range(nv)]
                  + [f"tau{i + 1}" for i in range(nv)] + ["kinetic", "potential"])
        for frame, kind in self.contacts:
            names = ("fx", "fy", "fz", "mx", "my", "mz")[:6 if kind == "6d" else 3]
            header += [f"{frame}_{name}" for name in names]
        table = np.column_stack([self.t, self.q, self.dq, self.tau, self.kinetic,
                                 self.potential, self.world_forces])
        lines = [",".join(header)] + [",".join(f"{x:.17g}" for x in row) for row in table]
        write_atomic(path, "\n".join(lines) + "\n")


class ContactSystem(TreeSystem):
    """A :class:`~symdyn.sim.tree.TreeSystem` whose ``fd`` is the acceleration of the
    contact-constrained dynamics of one contact set."""

    def __init__(self, dynamics, contacts: str, q_reference, params=None, anchor=None):
        super().__init__(dynamics, q_reference, params)
        self.contacts = contacts
        self.anchor = anchor

    def fd(self, q, v, tau, params=None):
        return self.dynamics.contact_dynamics(self.contacts, q, v, tau, params=params,
                                              anchor=self.anchor)[0]


def contact_velocity(dynamics, contacts: str, q, v, params=None):
    """J v (m,) of the contact set at (q, v), from the module's LOCAL Jacobians (the linear
    rows of a point contact, all six of a 6-D one); ``None`` where a contact frame is not
    one of the module's Jacobian frames."""
    jacobians = dynamics.jacobian_local(q, params=params)
    rows = []
    for frame, kind in contact_set(contacts):
        if frame not in jacobians:
            return None
        rows.append(jacobians[frame][:6 if kind == "6d" else 3])
    return np.concatenate(rows) @ np.asarray(v, dtype=float)


def simulate_contacts(dynamics, contacts: str, q0, v0, torque=0.0, t_end: float = 1.0,
                      dt: float = 1e-3, method: str = "rk4", params=None,
                      drift_tolerance: float | None = None,
                      energy_floor: float | None = None,
                      show_progress: bool = False, anchor=None) -> ContactTrajectory:
    """Integrate a tree's dynamics with the contacts of ``contacts`` held, from ``(q0, v0)``
    over [0, t_end].

    Parameters
    ----------
    dynamics : symdyn.runtime.TreeDynamics
        A tree module emitted with this contact set (``symdyn emit --contacts``,
        ``derive_tree(robot, contacts=...)``).
    contacts : str
        The set, ``"FL_FOOT,FR_FOOT,HL_FOOT,HR_FOOT"`` (``NAME:6d`` for a 6-D contact), as
        emitted.
    q0 : array (nq,)
        Initial configuration (a floating base's quaternion is normalised first); the
        contacts are held where it places them.
    v0 : array (nv,)
        Initial velocity; it must not move the contacts (J v0 = 0, checked where the
        contact frames are Jacobian frames of the module).
    torque : float, array (nv,), or callable ``torque(t, q, v) -> (nv,)``
        Joint torques and, floating, the wrench on the base in the base frame (its first six
        entries: an external push), as :func:`symdyn.sim.tree.simulate_tree`; a callable is
        evaluated at every Runge–Kutta stage.
    t_end, dt, method, params, drift_tolerance, energy_floor, show_progress
        As :func:`symdyn.sim.tree.simulate_tree`.
    anchor : array (k, 3), optional
        Where a module emitted with Baumgarte Kp > 0 drives the k contact points (world,
        m); by default their positions at q0.  Refused for a module without Kp.

    Returns
    -------
    ContactTrajectory
        The states, torques and energies, and the contact forces and placements at every
        sample.

    Raises
    ------
    SymdynError
        If the module has no contact dynamics for ``contacts`` (the message lists the sets
        it has), or ``v0`` moves a contact.
    SimulationError
        If the state becomes non-finite or the energy balance drifts.
    """
    q, v = checked_start(dynamics, q0, v0, t_end, dt, method)
    held = contact_set(contacts)
    if anchor is None and dynamics.baumgarte[0] > 0:      # its functions take anchors
        frames = dynamics.fk(q, params=params)
        anchor = np.array([frames[frame][:3, 3] for frame, _ in held])
    dynamics.contact_dynamics(contacts, q, v, np.zeros(dynamics.nv), params=params,
                              anchor=anchor)
    velocity = contact_velocity(dynamics, contacts, q, v, params)
    if velocity is not None and np.max(np.abs(velocity)) > VELOCITY_TOLERANCE * max(
            1.0, float(np.max(np.abs(v)))):
        raise SymdynError(f"v0 moves the contacts {contacts} (|J v0| = "
                          f"{np.max(np.abs(velocity)):.3g}): a contact held by its "
                          "acceleration keeps that velocity; give a v0 with J v0 = 0")
    trajectory = integrate_system(ContactSystem(dynamics, contacts, q, params, anchor), q, v,
                                  torque, t_end, dt, method, params, drift_tolerance,
                                  energy_floor, show_progress)
    _, forces = dynamics.contact_dynamics(contacts, trajectory.q, trajectory.dq,
                                          trajectory.tau, params=params, anchor=anchor)
    frames = dynamics.fk(trajectory.q, params=params)
    placements = np.stack([frames[frame] for frame, _ in held], axis=1)
    fields = {name: getattr(trajectory, name) for name in
              ("t", "q", "dq", "tau", "kinetic", "potential", "work")}
    return ContactTrajectory(**fields, contacts=held, forces=np.array(forces),
                             placements=placements)


__all__ = ["ContactSystem", "ContactTrajectory", "contact_velocity", "simulate_contacts"]
