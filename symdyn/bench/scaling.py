"""Benchmarks of large batches: threads, and the batched simulation, side by side.

``threads``: each batched function on N states (2·10⁵ by default) with one thread and with
two, and the speed-up; the results are compared bit for bit (threads must not change
them).  ``simulation``: steps per second of the single-state simulation
(:func:`symdyn.simulate`, one Python call per stage) against the batched simulation in the
generated C (one call for all states, RK4 and semi-implicit, one and two threads).
"""
from __future__ import annotations

import math
import time

import numpy as np

from ..sim.simulation import simulate

THREAD_FUNCTIONS = ("tau", "M", "fd")


def _best(function, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def thread_scaling(dynamics, states: int, repeats: int, seed: int = 1) -> dict:
    """Seconds per state of batched calls with one and two threads into preallocated
    outputs (``out=``: a fresh output array of 10⁵ states costs page faults that no thread
    count changes), and whether the results are identical."""
    n = dynamics.n
    rng = np.random.default_rng(seed)
    q, dq, ddq = rng.uniform(-1, 1, (3, states, n))
    tau = dynamics.tau(q, dq, ddq)
    inputs = {"tau": (q, dq, ddq), "M": (q,), "fd": (q, dq, tau)}
    rows = {}
    for function in THREAD_FUNCTIONS:
        method = getattr(dynamics, function)
        arguments = inputs[function]
        single = method(*arguments, threads=1)
        double = method(*arguments, threads=2)
        out = np.empty_like(single)
        one = two = float("inf")
        for _ in range(repeats):                # alternate, so both see the same machine
            one = min(one, _best(lambda: method(*arguments, out=out, threads=1), 1))
            two = min(two, _best(lambda: method(*arguments, out=out, threads=2), 1))
        one, two = one / states, two / states
        rows[function] = {"1 thread": one, "2 threads": two, "speedup": one / two,
                          "identical": bool(np.array_equal(single, double))}
    return {"states": states, "functions": rows}


def simulation_rates(dynamics, states: int, seconds: float, repeats: int,
                     seed: int = 2) -> dict:
    """Steps per second (per trajectory step) of the single-state simulation and of the
    batched C simulation, without the energy check's early exit (the drift tolerance is
    off; the energy balance is still computed every step)."""
    n = dynamics.n
    rng = np.random.default_rng(seed)
    q0 = rng.uniform(-0.5, 0.5, (states, n))
    dq0 = rng.uniform(-0.5, 0.5, (states, n))
    dt = 1e-3
    steps = int(round(seconds / dt))
    options = {"t_end": seconds, "dt": dt, "drift_tolerance": math.inf}
    rates = {"states": states, "steps": steps}
    single_steps = max(10, steps // 10)
    single = _best(lambda: simulate(dynamics, q0[0], dq0[0], 0.0, t_end=single_steps * dt,
                                    dt=dt, drift_tolerance=math.inf), max(repeats, 3))
    rates["rk4, single state (Python loop)"] = single_steps / single
    if not dynamics.can_integrate:
        return rates
    for method in ("rk4", "semi-implicit"):
        for threads in (1, 2):
            elapsed = _best(lambda: simulate(dynamics, q0, dq0, 0.0, method=method,
                                             threads=threads, **options), repeats)
            rates[f"{method}, batch in C, {threads} thread{'s' if threads > 1 else ''}"] = \
                states * steps / elapsed
    return rates
