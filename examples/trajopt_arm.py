"""Point-to-point motion of an arm in fixed time with minimum torque², solved by IPOPT on
symdyn's CasADi forward dynamics, and checked by simulating the optimal torques with the
generated C module.

Direct multiple shooting over N intervals of h = T / N, the torque held over each:

    minimise    sum_k h tau_k^T tau_k
    subject to  x_{k+1} = RK4(x_k, tau_k, h)   with x = (q, dq), dx/dt = (dq, fd(q, dq, tau))
                x_0 = (q_start, 0),  x_N = (q_goal, 0)
                |tau_k| <= effort limits,  |dq_k| <= velocity limits,  q within position limits

``fd`` is ``dyn.casadi_function("fd")`` of a module loaded with ``backend="casadi"``; IPOPT
comes with the casadi wheel.  The limits are the robot's (its URDF ``<limit>`` elements, in
the manifest): the default robot is the bundled UR5 made from its URDF (``ur5_urdf``:
effort 150 / 28 N m, velocity 3.15 / 3.2 rad/s, the same URDF the benchmarks give adam).
The bundled Panda's file (DH and Gaz et al.'s identified inertias) has no limits, so for
``--robot panda`` the Franka Emika datasheet's are used ("Robot and interface
specifications": effort 87 N m for joints 1-4 and 12 N m for 5-7; velocity 2.175 rad/s for
1-4 and 2.61 rad/s for 5-7); its wrist inertias are small (the smallest eigenvalue of M is
about 0.004 kg m^2), so the discrete solution holds under a fine simulation only with
short steps: with 20 intervals and 4 substeps over 1.5 s the C module's simulation ends
0.03 rad from the goal, with 40 intervals and 1 substep 3 rad.

The check integrates the optimal torques with the C module's ``fd`` (RK4 with eight times
the substeps of the problem) and reports how far the end state lies from the goal.

Run:  python examples/trajopt_arm.py [--robot ur5_urdf] [--intervals 30] [--duration 1.5]
      [--substeps 2] [--plot trajopt_arm.png]
"""
from __future__ import annotations

import json

import numpy as np

import symdyn
from trajopt_common import plot_three, run, shooting_step, simulate, solve_with_ipopt

#: Franka Emika Panda datasheet limits (effort N m, velocity rad/s), for robots named panda
#: whose file has no limits.
PANDA_DATASHEET = {"effort": [87.0] * 4 + [12.0] * 3, "velocity": [2.175] * 4 + [2.61] * 3}


def robot_limits(name: str) -> dict:
    """``{"effort", "velocity", "lower", "upper"}`` arrays from the manifest's joints
    (inf where not given), the Panda datasheet's where the robot has none."""
    from symdyn.codegen.named import generated_folder
    joints = json.loads((generated_folder(name) / "manifest.json").read_text())["joints"]
    limits = {key: np.array([joint.get(key, np.inf if key != "lower" else -np.inf)
                             for joint in joints], dtype=float)
              for key in ("effort", "velocity", "lower", "upper")}
    if name == "panda" and not np.isfinite(limits["effort"]).any():
        for key, values in PANDA_DATASHEET.items():
            limits[key] = np.array(values)
    if not (np.isfinite(limits["effort"]).all() and np.isfinite(limits["velocity"]).all()):
        raise SystemExit(f"{name} has no effort and velocity limits for every joint")
    return limits


def solve(robot: str = "ur5_urdf", intervals: int = 30, duration: float = 1.5,
          substeps: int = 2, start=None, goal=None, backend_fd=None, expand: bool = False,
          hessian: str = "exact", verbose: bool = False) -> dict:
    """Solve the point-to-point problem; returns the trajectory, IPOPT's statistics and
    the check against the C module.

    Parameters
    ----------
    robot : str
        Bundled robot name or robot file.
    intervals, duration : int, float
        N and T (s).
    substeps : int
        RK4 steps per interval in the shooting constraint (the Panda's light wrist needs
        a step well below h = T / N).
    start, goal : array_like (n,), optional
        Joint positions, rad (default: a fixed pair inside the limits).
    backend_fd : casadi.Function, optional
        Another library's forward dynamics (q, dq, tau) -> ddq, to time it in the same
        problem (benchmarks/); default symdyn's.
    expand : bool
        Expand the NLP into SX (CasADi's ``expand``) before handing it to IPOPT.
    hessian : {"limited-memory", "exact"}
        IPOPT's ``hessian_approximation``: L-BFGS (first derivatives of fd only), or the
        exact Hessian of the Lagrangian (second derivatives through every RK4 stage).
    """
    import casadi

    dynamics = symdyn.runtime.load(robot, backend="casadi")
    n = dynamics.n
    fd = backend_fd if backend_fd is not None else dynamics.casadi_function("fd")
    limits = robot_limits(robot)
    start = np.zeros(n) if start is None else np.asarray(start, dtype=float)
    if goal is None:
        goal = np.clip(start + np.array([0.8, -0.5, 0.6, -0.7, 0.5, 0.4, -0.6])[:n],
                       limits["lower"] + 0.05, limits["upper"] - 0.05)
    goal = np.asarray(goal, dtype=float)
    h = duration / intervals

    x, u = casadi.SX.sym("x", 2 * n), casadi.SX.sym("u", n)
    derivative = casadi.Function("f", [x, u], [casadi.vertcat(x[n:], fd(x[:n], x[n:], u))])
    step = shooting_step(derivative, x, u, h, substeps)
    opti = casadi.Opti()
    X = opti.variable(2 * n, intervals + 1)
    U = opti.variable(n, intervals)
    opti.minimize(h * casadi.sumsqr(U))
    opti.subject_to(X[:, 1:] == step.map(intervals)(X[:, :-1], U))
    opti.subject_to(X[:, 0] == np.concatenate([start, np.zeros(n)]))
    opti.subject_to(X[:, -1] == np.concatenate([goal, np.zeros(n)]))
    opti.subject_to(opti.bounded(-limits["effort"], U, limits["effort"]))
    opti.subject_to(opti.bounded(-limits["velocity"], X[n:, :], limits["velocity"]))
    lower, upper = limits["lower"], limits["upper"]
    if np.isfinite(lower).all() and np.isfinite(upper).all():
        opti.subject_to(opti.bounded(lower, X[:n, :], upper))
    blend = np.linspace(0, 1, intervals + 1)
    path = start[:, None] + (goal - start)[:, None] * blend
    opti.set_initial(X[:n, :], path)
    opti.set_initial(U, np.asarray(dynamics.g(path[:, :-1].T)).T)
    solution, statistics = solve_with_ipopt(opti, verbose=verbose, options={"expand": expand},
                                            ipopt={"hessian_approximation": hessian})
    states, torques = np.array(solution.value(X)), np.array(solution.value(U)).reshape(n, -1)
    return {"robot": robot, "n": n, "h": h, "times": np.linspace(0, duration, intervals + 1),
            "q": states[:n].T, "dq": states[n:].T, "tau": torques.T, "start": start,
            "goal": goal, "limits": limits, **statistics,
            "cost": float(solution.value(opti.f)),
            **check(robot, start, goal, torques.T, h, 8 * substeps)}


def check(robot, start, goal, torques, h, substeps: int = 8) -> dict:
    """Integrate the torques (held over each interval) with the C module's fd by RK4 with
    ``substeps`` steps per interval; the end state's distance from (goal, 0)."""
    c_module = symdyn.runtime.load(robot, backend="c")
    n = len(start)

    def derivative(x, u):
        return np.concatenate([x[n:], c_module.fd(x[:n], x[n:], u)])

    x = simulate(derivative, np.concatenate([start, np.zeros(n)]), torques, h, substeps)
    return {"end_position_error": float(np.abs(x[:n] - goal).max()),
            "end_velocity_error": float(np.abs(x[n:]).max())}


def plot(result: dict, path: str) -> None:
    """Joint positions, velocities (limits dotted) and torques over their limits."""
    def draw(axes, times):
        for j in range(result["n"]):
            line, = axes[0].plot(times, result["q"][:, j], label=f"q{j + 1}")
            axes[1].plot(times, result["dq"][:, j], color=line.get_color())
            axes[1].axhline(result["limits"]["velocity"][j], color=line.get_color(), ls=":",
                            lw=0.8)
            axes[2].step(times[:-1], result["tau"][:, j] / result["limits"]["effort"][j],
                         where="post", color=line.get_color())
        axes[0].legend(ncol=4, fontsize=8)

    plot_three(result, path, draw, ("q (rad)", "dq (rad/s), limits dotted", "tau / effort limit"),
               f"{result['robot']}: minimum torque², {len(result['times']) - 1} intervals")


def summary(result: dict) -> str:
    return (f"end position error {result['end_position_error']:.2e} rad, end velocity "
            f"{result['end_velocity_error']:.2e} rad/s; cost {result['cost']:.4g} N^2 m^2 s")


def main(argv=None) -> dict:
    return run(solve, plot, summary, __doc__.splitlines()[0], "ur5_urdf", 30, 1.5, argv)


if __name__ == "__main__":
    main()
