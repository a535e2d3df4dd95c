"""PNG plots of simulations (matplotlib, the ``plot`` extra), written atomically."""
from __future__ import annotations

import io

from ..errors import SymdynError
from ..files import write_atomic


def require_matplotlib() -> None:
    """A clear error, before any work, when matplotlib is missing."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise SymdynError("--plot needs matplotlib: pip install 'symdyn[plot]'") from None


def plot_panels(t, panels, path, title: str) -> None:
    """Stacked panels against time ``t``: ``panels`` is ``[(y label, [(values, label)])]``."""
    require_matplotlib()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figure, axes = plt.subplots(len(panels), 1, figsize=(8, 8), sharex=True)
    for axis, (label, series) in zip(axes, panels):
        for values, name in series:
            axis.plot(t, values, label=name)
        axis.set_ylabel(label)
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right", fontsize="small", ncol=min(len(series), 6))
    axes[-1].set_xlabel("t (s)")
    axes[0].set_title(title)
    figure.tight_layout()
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    plt.close(figure)
    write_atomic(path, buffer.getvalue())


def plot_trajectory(trajectory, path, title: str) -> None:
    """q, dq and tau of a manipulator's :class:`~symdyn.sim.Trajectory`."""
    nq, nv = trajectory.q.shape[1], trajectory.dq.shape[1]      # a tree's nq = nv + 1
    plot_panels(trajectory.t, [
        ("q (rad | m)", [(trajectory.q[:, i], f"q{i + 1}") for i in range(nq)]),
        ("dq (rad/s | m/s)", [(trajectory.dq[:, i], f"dq{i + 1}") for i in range(nv)]),
        ("tau (N m | N)", [(trajectory.tau[:, i], f"tau{i + 1}") for i in range(nv)]),
    ], path, title)


def plot_contact_trajectory(trajectory, path, title: str) -> None:
    """A tree held at a contact set (:class:`~symdyn.sim.contacts.ContactTrajectory`):
    q, dq, the contact forces in world axes and the drift of the contact frames."""
    nq, nv = trajectory.q.shape[1], trajectory.dq.shape[1]
    world, forces, start = trajectory.world_forces, [], 0
    for frame, kind in trajectory.contacts:
        forces += [(world[:, start + axis], f"{frame} {'xyz'[axis]}") for axis in range(3)]
        start += 6 if kind == "6d" else 3
    drift = trajectory.position_drift
    plot_panels(trajectory.t, [
        ("q (rad | m)", [(trajectory.q[:, i], f"q{i + 1}") for i in range(nq)]),
        ("dq (rad/s | m/s)", [(trajectory.dq[:, i], f"dq{i + 1}") for i in range(nv)]),
        ("contact force (N)", forces),
        ("contact drift (m)", [(drift[:, index], frame)
                               for index, (frame, _) in enumerate(trajectory.contacts)]),
    ], path, title)


def plot_flight(flight, path, title: str) -> None:
    """Position, attitude and rotor speeds of a quadrotor's :class:`~symdyn.sim.Flight`."""
    plot_panels(flight.t, [
        ("position (m)", [(flight.x[:, i], label) for i, label in enumerate("xyz")]),
        ("attitude (rad)", [(flight.x[:, 3 + i], label)
                            for i, label in enumerate(("phi", "theta", "psi"))]),
        ("rotor speed (rad/s)", [(flight.u[:, i], f"w{i + 1}") for i in range(4)]),
    ], path, title)
