"""Computed-torque control of the Puma 560 in numba, using the generated numba module only.

    tau = M(q) (q̈_d + K_d ė + K_p e) + h(q, q̇)

The generated file generated/puma560/puma560_numba.py is imported directly (no symdyn in
the loop, nor anywhere in this file); the closed loop is integrated with RK4 inside one
njit function.  Run:  python examples/computed_torque.py   (prints the tracking error).
"""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numba
import numpy as np

MODULE = Path(__file__).resolve().parent.parent / "generated" / "puma560" / "puma560_numba.py"
_specification = importlib.util.spec_from_file_location("puma560_numba", MODULE)
puma = importlib.util.module_from_spec(_specification)
sys.modules["puma560_numba"] = puma     # numba's cache re-imports the module by this name
_specification.loader.exec_module(puma)

KP = 400.0          # (20 rad/s)^2
KD = 40.0           # critically damped
AMPLITUDE = np.array([0.6, -0.5, 0.4, 0.8, -0.7, 1.0])
FREQUENCY = np.array([0.5, 0.4, 0.6, 0.7, 0.5, 0.8]) * 2 * np.pi
OFFSET = np.array([0.0, -0.3, 0.5, 0.0, 0.4, 0.0])


@numba.njit
def reference(t):
    """A smooth reference: q_d = OFFSET + A sin(w t), with its derivatives."""
    q_d = OFFSET + AMPLITUDE * np.sin(FREQUENCY * t)
    dq_d = AMPLITUDE * FREQUENCY * np.cos(FREQUENCY * t)
    ddq_d = -AMPLITUDE * FREQUENCY * FREQUENCY * np.sin(FREQUENCY * t)
    return q_d, dq_d, ddq_d


@numba.njit
def control(t, q, dq):
    q_d, dq_d, ddq_d = reference(t)
    command = ddq_d + KD * (dq_d - dq) + KP * (q_d - q)
    return puma.M(q) @ command + puma.h(q, dq)


@numba.njit
def closed_loop(q, dq, t):
    return dq, puma.fd(q, dq, control(t, q, dq))


@numba.njit
def simulate(t_end, dt, initial_error):
    steps = int(round(t_end / dt))
    q, dq, _ = reference(0.0)
    q = q + initial_error
    errors = np.empty(steps + 1)
    errors[0] = np.max(np.abs(q - reference(0.0)[0]))
    for k in range(steps):
        t = k * dt
        a_q, a_v = closed_loop(q, dq, t)
        b_q, b_v = closed_loop(q + 0.5 * dt * a_q, dq + 0.5 * dt * a_v, t + 0.5 * dt)
        c_q, c_v = closed_loop(q + 0.5 * dt * b_q, dq + 0.5 * dt * b_v, t + 0.5 * dt)
        d_q, d_v = closed_loop(q + dt * c_q, dq + dt * c_v, t + dt)
        q = q + dt / 6.0 * (a_q + 2.0 * b_q + 2.0 * c_q + d_q)
        dq = dq + dt / 6.0 * (a_v + 2.0 * b_v + 2.0 * c_v + d_v)
        errors[k + 1] = np.max(np.abs(q - reference((k + 1) * dt)[0]))
    return errors


def main() -> int:
    t_end, dt, transient = 4.0, 1e-3, 1.5
    errors = simulate(t_end, dt, 0.05)
    after = errors[int(round(transient / dt)):]
    print(f"initial error {errors[0]:.3e} rad; max error after {transient} s: "
          f"{after.max():.3e} rad")
    return 0 if after.max() < 1e-6 else 1


if __name__ == "__main__":
    sys.exit(main())
