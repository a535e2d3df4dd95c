"""The generated C's batched simulation entry point, ``NAME_simulate``, called through ctypes.

One call integrates a whole batch of trajectories (templates/c/simulation.jinja); ctypes
releases the GIL, so ``threads`` splits the batch over a thread pool.  The semantics (the
steps, the energy balance and its tolerances) are :func:`symdyn.sim.simulate`'s; this
module only moves arrays.
"""
from __future__ import annotations

import ctypes

import numpy as np

from .threads import run_chunks

METHODS = {"rk4": 0, "semi-implicit": 1}
#: ``failure`` codes of NAME_simulate.
FAILURES = {1: "non-finite state", 2: "energy drift", 3: "singular mass matrix"}


def c_integrator(units, symbol: str, has_params: bool):
    """``integrate(...)`` over the entry point ``symbol`` (``NAME_simulate``) of the
    module's units (:class:`~symdyn.runtime.units.CompiledUnits`; its unit is waited for at
    the first call), or None if it has none."""
    if not symbol.endswith("_simulate"):           # the entry point's name, not the robot's
        raise ValueError(f"c_integrator needs the NAME_simulate symbol, not {symbol!r}")
    if not units.has(symbol):
        return None
    found = []

    def entry_point():
        if not found:
            entry = units.function(symbol)
            pointer = ctypes.c_void_p
            entry.argtypes = ([ctypes.c_long, ctypes.c_long, ctypes.c_long, ctypes.c_int,
                               ctypes.c_double, ctypes.c_double, ctypes.c_double]
                              + [pointer] * (3 + (1 if has_params else 0) + 7))
            entry.restype = ctypes.c_int
            found.append(entry)
        return found[0]

    def integrate(q0, dq0, tau, params, steps: int, every: int, method: str, dt: float,
                  drift_tolerance: float, energy_floor: float, threads: int = 1) -> dict:
        """Integrate (N, n) initial states under constant (N, n) torques.

        Returns
        -------
        dict
            ``q``, ``dq``: (N, K, n); ``kinetic``, ``potential``, ``work``: (N, K), with
            K = steps // every + 1 samples; ``failed_step``: (N,) (-1: none) and
            ``failure``: (N,) codes (:data:`FAILURES`).
        """
        count, n = q0.shape
        samples = steps // every + 1
        results = {"q": np.empty((count, samples, n)), "dq": np.empty((count, samples, n)),
                   "kinetic": np.empty((count, samples)),
                   "potential": np.empty((count, samples)),
                   "work": np.empty((count, samples)),
                   "failed_step": np.empty(count, dtype=np.dtype(ctypes.c_long)),
                   "failure": np.empty(count, dtype=np.intc)}
        order = ("q", "dq", "kinetic", "potential", "work", "failed_step", "failure")

        def work(first, last):
            inputs = [a[first:last].ctypes.data for a in (q0, dq0, tau)]
            if has_params:
                inputs.append(params.ctypes.data)
            outputs = [results[key][first:last].ctypes.data for key in order]
            return entry(last - first, steps, every, METHODS[method], dt, drift_tolerance,
                         energy_floor, *inputs, *outputs)

        entry = entry_point()
        if count:
            run_chunks(count, threads, work, minimum=8)
        return results

    return integrate
