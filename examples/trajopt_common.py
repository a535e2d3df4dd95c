"""What the trajectory-optimisation examples share (``trajopt_arm.py``,
``trajopt_quadrotor.py``): the RK4 step, the shooting constraint's step, the
re-simulation of the optimal inputs, IPOPT's solve with its statistics, the three-panel
plot and the command line.

Not an example of its own: the examples import it from their folder.
"""
from __future__ import annotations

import argparse
import time

import numpy as np


def rk4(derivative, x, u, h):
    """One classic Runge-Kutta step of dx/dt = derivative(x, u), u held."""
    k1 = derivative(x, u)
    k2 = derivative(x + h / 2 * k1, u)
    k3 = derivative(x + h / 2 * k2, u)
    k4 = derivative(x + h * k3, u)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def shooting_step(derivative, x, u, h: float, substeps: int):
    """``casadi.Function("step", [x, u], [x after h])``: ``substeps`` RK4 steps of
    dx/dt = derivative(x, u) with the SX symbols ``x`` and ``u``, u held."""
    import casadi
    state = x
    for _ in range(substeps):
        state = rk4(derivative, state, u, h / substeps)
    return casadi.Function("step", [x, u], [state])


def simulate(derivative, x, inputs, h: float, substeps: int) -> np.ndarray:
    """The state after holding each row of ``inputs`` for ``h`` seconds from ``x``, by
    ``substeps`` RK4 steps of h / substeps each."""
    for u in inputs:
        for _ in range(substeps):
            x = rk4(derivative, x, u, h / substeps)
    return x


def solve_with_ipopt(opti, tolerance: float = 1e-9, verbose: bool = False,
                     options: dict | None = None, ipopt: dict | None = None):
    """Solve ``opti`` (a ``casadi.Opti``) with IPOPT to ``tolerance``; returns the solution
    and ``{"seconds", "iterations", "status", "ipopt_seconds"}`` (wall time from Python,
    IPOPT's iteration count, return status and its own wall time)."""
    opti.solver("ipopt", {"print_time": False, "record_time": True, **(options or {})},
                {"print_level": 5 if verbose else 0, "sb": "yes", "tol": tolerance,
                 "constr_viol_tol": tolerance, **(ipopt or {})})
    begin = time.perf_counter()
    solution = opti.solve()
    seconds = time.perf_counter() - begin
    stats = solution.stats()
    return solution, {"seconds": seconds, "iterations": stats["iter_count"],
                      "status": stats["return_status"],
                      "ipopt_seconds": float(stats.get("t_wall_total", seconds))}


def plot_three(result: dict, path: str, draw, labels, title: str) -> None:
    """A PNG of three panels sharing the time axis: ``draw(axes, times)`` plots into them,
    ``labels`` are their y labels; the title ends with IPOPT's time."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    draw(axes, result["times"])
    for axis, label in zip(axes, labels):
        axis.set_ylabel(label)
    axes[2].set_xlabel("t (s)")
    axes[0].set_title(f"{title}; IPOPT {result['seconds']:.2f} s")
    figure.tight_layout()
    figure.savefig(path, dpi=120)


def command_line(description: str, robot: str, intervals: int, duration: float,
                 argv=None) -> argparse.Namespace:
    """The examples' options: --robot, --intervals, --duration, --substeps, --plot,
    --verbose."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--robot", default=robot)
    parser.add_argument("--intervals", type=int, default=intervals)
    parser.add_argument("--duration", type=float, default=duration)
    parser.add_argument("--substeps", type=int, default=2)
    parser.add_argument("--plot", default=None, help="PNG file of the solution")
    parser.add_argument("--verbose", action="store_true", help="IPOPT's iteration log")
    arguments = parser.parse_args(argv)
    if arguments.plot:
        try:                            # said before the solve, not after it
            import matplotlib  # noqa: F401
        except ImportError:
            parser.error("--plot needs matplotlib: pip install 'symdyn[plot]'")
    return arguments


def run(solve, plot, summary, description: str, robot: str, intervals: int,
        duration: float, argv=None) -> dict:
    """Parse the command line, ``solve(robot, intervals, duration, substeps,
    verbose=...)``, print IPOPT's outcome and ``summary(result)``, the check's end errors
    (the C module's RK4 on 8 substeps per problem substep), and plot where --plot names
    a file."""
    arguments = command_line(description, robot, intervals, duration, argv)
    result = solve(arguments.robot, arguments.intervals, arguments.duration,
                   arguments.substeps, verbose=arguments.verbose)
    print(f"{result['robot']}: {result['status']} in {result['iterations']} iterations, "
          f"{result['seconds']:.3f} s")
    print(f"C module, RK4 with {8 * arguments.substeps} substeps per interval: "
          f"{summary(result)}")
    if arguments.plot:
        plot(result, arguments.plot)
        print(f"wrote {arguments.plot}")
    return result
