"""Which generated functions a kind's batched simulation integrates with.

The C templates (``templates/c/simulation.jinja``) write ``NAME_simulate``, which integrates
``q̈ = acceleration(q, q̇, τ)`` for a batch of initial states in one call (classic RK4 or
semi-implicit Euler, with the energy balance of :func:`symdyn.sim.simulate` checked at every
step), from the blocked kernels of the functions named here.  A kind without this slot
(the quadrotor) gets no simulation entry point.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SimulationSpec:
    """The functions the batched simulation calls.

    Attributes
    ----------
    acceleration : str
        ``(q, dq, tau) -> ddq``, with a status that counts failed states.
    friction : str
        ``(dq) -> friction torques``, for the power that changes the energy.
    mass : str
        ``(q) -> M``, for the kinetic energy 1/2 dq^T M dq.
    potential : str
        ``(q) -> V``.
    """

    acceleration: str = "fd"
    friction: str = "friction"
    mass: str = "M"
    potential: str = "V"


def manipulator_simulation(eom) -> SimulationSpec:
    """A manipulator integrates q̈ = fd(q, q̇, τ) with friction, M and V."""
    return SimulationSpec()
