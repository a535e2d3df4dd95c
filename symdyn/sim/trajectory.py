"""What a simulation returns: :class:`Trajectory` (one initial state), and the error it
raises when the integration becomes unreliable."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SymdynError
from ..files import write_atomic


class SimulationError(SymdynError):
    """The integration became unreliable (energy drift or a non-finite state)."""


@dataclass(frozen=True)
class Samples:
    """The arrays a simulation records at K time samples, with its energy balance: the
    fields of :class:`Trajectory` (one initial state) and of
    :class:`~symdyn.sim.batch.Trajectories` (a leading axis of N initial states)."""

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    tau: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    work: np.ndarray

    @property
    def energy(self) -> np.ndarray:
        """Total mechanical energy E = T + V, (K,) or (N, K)."""
        return self.kinetic + self.potential

    @property
    def energy_residual(self) -> np.ndarray:
        """E(t) - E(0) - W(t): zero for an exact integration, (K,) or (N, K)."""
        return self.energy - self.energy[..., :1] - self.work


@dataclass(frozen=True)
class Trajectory(Samples):
    """A simulated trajectory; arrays over K time samples.

    Attributes
    ----------
    t : (K,) s
    q, dq : (K, nq), (K, nv) positions and velocities (nq = nv = n but on a floating
        base: :mod:`symdyn.runtime.configuration`)
    tau : (K, nv) applied joint torques (and base wrench)
    kinetic, potential : (K,) J
    work : (K,) J, work of the applied torques minus friction losses since t = 0
    """

    def to_csv(self, path) -> None:
        """Write t, q_i, dq_i, tau_i, kinetic, potential columns (atomically)."""
        nq, nv = self.q.shape[1], self.dq.shape[1]     # nq = nv + 1 on a floating base
        header = (["t"] + [f"q{i + 1}" for i in range(nq)] + [f"dq{i + 1}" for i in range(nv)]
                  + [f"tau{i + 1}" for i in range(nv)] + ["kinetic", "potential"])
        table = np.column_stack([self.t, self.q, self.dq, self.tau, self.kinetic,
                                 self.potential])
        lines = [",".join(header)] + [",".join(f"{x:.17g}" for x in row) for row in table]
        write_atomic(path, "\n".join(lines) + "\n")
