"""A quadrotor flies from hover to a waypoint in fixed time with bounded rotor speeds,
solved by IPOPT on symdyn's CasADi model, and checked by simulating the optimal rotor
speeds with the generated C module.

Direct multiple shooting over N intervals of h = T / N, the rotor speeds held over each:

    minimise    sum_k h |w_k - 1|^2,   w = u / u_hover  (rotor speeds relative to hover)
    subject to  x_{k+1} = RK4(x_k, u_k, h)   (substeps per interval), dx/dt = f(x, u)
                x_0 = hover at the origin,  x_N = hover at the waypoint (at rest, level)
                0 <= u_k <= u_max

x (12,) is position, ZYX Euler angles, world velocity and body rates; u (4,) the rotor
speeds in rad/s.  f is ``dyn.casadi_function("f")`` (``backend="casadi"``).  u_max is set
by a thrust-to-weight ratio of 2.25 (the Crazyflie 2.x model of gym-pybullet-drones):
4 k_F u_max^2 = 2.25 m g, that is u_max = 1.5 u_hover.

Run:  python examples/trajopt_quadrotor.py [--robot crazyflie_x] [--intervals 40]
      [--duration 0.7] [--plot trajopt_quadrotor.png]
"""
from __future__ import annotations

import numpy as np

import symdyn
from trajopt_common import plot_three, run, shooting_step, simulate, solve_with_ipopt

THRUST_TO_WEIGHT = 2.25
WAYPOINT = np.array([1.0, 0.5, 0.5])          # m


def solve(robot: str = "crazyflie_x", intervals: int = 40, duration: float = 0.7,
          substeps: int = 2, waypoint=WAYPOINT, verbose: bool = False) -> dict:
    """Solve the flight to ``waypoint``; returns the trajectory, IPOPT's statistics and
    the check against the C module."""
    import casadi

    dynamics = symdyn.runtime.load(robot, backend="casadi")
    f = dynamics.casadi_function("f")
    hover = np.asarray(dynamics.hover(), dtype=float)
    maximum = np.sqrt(THRUST_TO_WEIGHT) * hover
    h = duration / intervals
    x, w = casadi.SX.sym("x", 12), casadi.SX.sym("w", 4)
    step = shooting_step(lambda y, v: f(y, v * hover), x, w, h, substeps)
    opti = casadi.Opti()
    X = opti.variable(12, intervals + 1)
    W = opti.variable(4, intervals)
    opti.minimize(h * casadi.sumsqr(W - 1))
    opti.subject_to(X[:, 1:] == step.map(intervals)(X[:, :-1], W))
    start, goal = np.zeros(12), np.concatenate([waypoint, np.zeros(9)])
    opti.subject_to(X[:, 0] == start)
    opti.subject_to(X[:, -1] == goal)
    opti.subject_to(opti.bounded(0, W, maximum / hover))
    opti.set_initial(X[:3, :], np.outer(waypoint, np.linspace(0, 1, intervals + 1)))
    opti.set_initial(W, 1.0)
    solution, statistics = solve_with_ipopt(opti, verbose=verbose)
    states = np.array(solution.value(X))
    speeds = np.array(solution.value(W)).reshape(4, -1).T * hover
    return {"robot": robot, "h": h, "times": np.linspace(0, duration, intervals + 1),
            "x": states.T, "u": speeds, "hover": hover, "maximum": maximum,
            "waypoint": np.asarray(waypoint), **statistics,
            **check(robot, start, goal, speeds, h, 8 * substeps)}


def check(robot, start, goal, speeds, h, substeps: int) -> dict:
    """Integrate the rotor speeds (held over each interval) with the C module's f by RK4
    with ``substeps`` steps per interval; the end state's distance from the goal."""
    c_module = symdyn.runtime.load(robot, backend="c")
    x = simulate(lambda y, v: c_module.f(y, v), start.copy(), speeds, h, substeps)
    return {"end_position_error": float(np.abs(x[:3] - goal[:3]).max()),
            "end_state_error": float(np.abs(x - goal).max())}


def plot(result: dict, path: str) -> None:
    """Position, Euler angles and rotor speeds (bound dotted, hover dashed)."""
    def draw(axes, times):
        for index, label in enumerate(("x", "y", "z")):
            axes[0].plot(times, result["x"][:, index], label=label)
        for index, label in enumerate(("roll phi", "pitch theta", "yaw psi")):
            axes[1].plot(times, result["x"][:, 3 + index], label=label)
        for rotor in range(4):
            axes[2].step(times[:-1], result["u"][:, rotor], where="post",
                         label=f"rotor {rotor + 1}")
        axes[2].axhline(result["maximum"][0], color="k", ls=":", lw=0.8)
        axes[2].axhline(result["hover"][0], color="k", ls="--", lw=0.8)
        for axis in axes:
            axis.legend(fontsize=8, ncol=4)

    waypoint = ", ".join(f"{v:g}" for v in result["waypoint"])
    plot_three(result, path, draw, ("position (m)", "angle (rad)", "rotor speed (rad/s)"),
               f"{result['robot']} to ({waypoint}) m; rotor bound dotted, hover dashed")


def summary(result: dict) -> str:
    return (f"end position error {result['end_position_error']:.2e} m, end state "
            f"{result['end_state_error']:.2e}")


def main(argv=None) -> dict:
    return run(solve, plot, summary, __doc__.splitlines()[0], "crazyflie_x", 40, 0.7, argv)


if __name__ == "__main__":
    main()
