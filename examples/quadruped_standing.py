"""Solo12 stands on its four feet, is pushed sideways, and a whole-body inverse-dynamics
controller keeps it up, through the generated module of its tree alone.

The robot: example-robot-data's ``solo_description/robots/solo12.urdf`` on a free-flying
base (``symdyn emit solo12.urdf --floating --contacts FL_FOOT,FR_FOOT,HL_FOOT,HR_FOOT``),
the four feet point contacts held where the standing pose of its SRDF puts them.

The plant: ``symdyn.sim.contacts.simulate_contacts``, the module's
``contact_dynamics_FL_FOOT_FR_FOOT_HL_FOOT_HR_FOOT`` (the KKT solve of the contact-constrained
dynamics) integrated by RK4 on the configuration manifold (Runge–Kutta–Munthe-Kaas), 1 ms
steps.  The push: a half-sine force on the base origin along world y, peak PUSH_FORCE for
PUSH_DURATION from PUSH_START (an impulse of 2/pi * 10 N * 0.1 s = 0.64 N s on a 2.5 kg
robot); the controller does not know it.

The controller, evaluated at every Runge–Kutta stage: the KKT solve itself, a least-squares
problem on the task accelerations with the contact-constrained dynamics as equality
constraints (no QP solver: with the four feet held the accelerations are a six-dimensional
family and the forces a six-dimensional one, so the tasks fix the one and a small force
weight the other; the friction cones are checked afterwards, not imposed):

    minimise   |a_b - a_b*|^2 + w_j |a_j - a_j*|^2 + sum_i lambda_i^T R_i W R_i^T lambda_i
    subject to M[base rows] a + h[base rows] = J[:, base]^T lambda    (the base is not actuated)
               J a + gamma = 0                                          (the feet do not move)

with a_b* = Kp log6(M_base^-1 M_ref) - Kd v_b (PD on the base pose in the tangent space of
SE(3), the module's velocity coordinates), a_j* = Kp_j (q_ref - q) - Kd_j v (posture),
W = diag(1, 1, w_n) (tangential forces weighted in world axes, so that the feet do not
squeeze), and then the joint torques tau_j = (M a + h - J^T lambda)[joints].  Only M, h,
jacobian_local, drift_local and fk of the module and numpy are used.

Run:  python examples/quadruped_standing.py [--folder GENERATED/solo] [--plot PNG] [--quick]
(the first run derives, emits and compiles Solo12 into symdyn's cache: about a minute).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

FEET = "FL_FOOT,FR_FOOT,HL_FOOT,HR_FOOT"
URDF = "solo_description/robots/solo12.urdf"
#: The SRDF's "standing" pose: base 0.235 m up, legs FL, FR, HL, HR (HAA, HFE, KFE).
STANDING = np.array([0.0, 0.0, 0.235, 0.0, 0.0, 0.0, 1.0,
                     0.1, 0.8, -1.6, -0.1, 0.8, -1.6, 0.1, -0.8, 1.6, -0.1, -0.8, 1.6])
PUSH_START, PUSH_DURATION, PUSH_FORCE = 0.1, 0.1, 10.0     # s, s, N (world y, half sine)
BASE_GAINS = (100.0, 20.0)            # Kp (1/s^2), Kd (1/s) on the base: critically damped
POSTURE_GAINS = (100.0, 20.0)         # on the joints
POSTURE_WEIGHT = 1e-3                 # of the joint accelerations against the base's
NORMAL_WEIGHT = 1e-2                  # of the normal forces against the tangential ones
FORCE_WEIGHT = 1e-3                   # of all forces against the accelerations
FRICTION = 0.7                        # the friction coefficient the forces are checked for
DURATION, STEP = 1.2, 1e-3            # s
QUICK_DURATION, QUICK_STEP = 0.8, 2e-3


def contact_frames(contacts: str = FEET) -> list:
    return [name.strip() for name in contacts.split(",")]


def module_folder(folder=None) -> Path:
    """The generated folder of Solo12 with the feet's contact dynamics: ``folder`` when
    given (emitted before), else emitted once into symdyn's cache from the URDF
    (``<cache>/examples/<version>-<robot hash>/solo``) and found there afterwards; the C
    library is compiled into the runtime's cache as any module's."""
    if folder is not None:
        return Path(folder)
    import symdyn
    from symdyn.runtime.compiler import cache_root
    from symdyn.symbolic.tree import derive_tree
    path = robot_file()
    robot = symdyn.load_robot(str(path), floating=True)
    root = cache_root() / "examples" / f"{symdyn.__version__}-{robot.hash()[:24]}-feet"
    if not (root / robot.name / "manifest.json").is_file():
        print(f"emitting {robot.name} with the contacts {FEET} into {root} (once)")
        symdyn.emit(derive_tree(robot, contacts=FEET), ("c", "numba"), root)
    return root / robot.name


def robot_file() -> Path:
    """example-robot-data's Solo12 URDF (a cmeel package: its files under cmeel.prefix)."""
    import importlib.metadata
    try:
        distribution = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise SystemExit("this example needs example-robot-data: pip install "
                         "example-robot-data (or give --folder)") from None
    path = Path(distribution.locate_file("cmeel.prefix/share/example-robot-data/robots")) / URDF
    if not path.is_file():
        raise SystemExit(f"example-robot-data has no {URDF} at {path}")
    return path


def push(t: float) -> np.ndarray:
    """The external force on the base origin (N, world axes) at time t."""
    phase = (t - PUSH_START) / PUSH_DURATION
    if not 0.0 <= phase <= 1.0:
        return np.zeros(3)
    return np.array([0.0, PUSH_FORCE * np.sin(np.pi * phase), 0.0])


class WholeBodyController:
    """The whole-body inverse dynamics of the module docstring: ``solve(q, v)`` returns
    ``(tau (nv,), a (nv,), forces (m,))``, the joint torques (zero base wrench), the
    accelerations and the contact forces (LOCAL axes, as the module's) it plans."""

    def __init__(self, dynamics, reference, contacts: str = FEET):
        from symdyn.runtime.configuration import difference
        self.dynamics, self.reference = dynamics, np.asarray(reference, dtype=float)
        self.frames = contact_frames(contacts)
        self.difference = difference
        nv = dynamics.nv
        self.weights = np.concatenate([np.ones(6), np.full(nv - 6, POSTURE_WEIGHT)])

    def targets(self, q, v) -> np.ndarray:
        """a* (nv,): PD on the base pose in its tangent space, PD on the posture."""
        error = self.difference(q, self.reference, floating=True)
        gains = np.concatenate([np.full(6, BASE_GAINS[0]), np.full(len(v) - 6,
                                                                   POSTURE_GAINS[0])])
        damping = np.concatenate([np.full(6, BASE_GAINS[1]), np.full(len(v) - 6,
                                                                     POSTURE_GAINS[1])])
        return gains * error - damping * v

    def solve(self, q, v) -> tuple:
        dynamics = self.dynamics
        nv = dynamics.nv
        mass, bias = dynamics.M(q), dynamics.h(q, v)
        jacobians, drifts = dynamics.jacobian_local(q), dynamics.drift_local(q, v)
        placements = dynamics.fk(q)
        J = np.concatenate([jacobians[frame][:3] for frame in self.frames])
        gamma = np.concatenate([drifts[frame][:3] for frame in self.frames])
        m = len(gamma)
        force_weight = np.zeros((m, m))
        for index, frame in enumerate(self.frames):
            rotation = placements[frame][:3, :3]
            block = rotation.T @ np.diag([1.0, 1.0, NORMAL_WEIGHT]) @ rotation
            force_weight[3 * index:3 * index + 3, 3 * index:3 * index + 3] = block
        hessian = np.zeros((nv + m, nv + m))
        hessian[:nv, :nv] = np.diag(self.weights)
        hessian[nv:, nv:] = FORCE_WEIGHT * force_weight
        gradient = np.concatenate([self.weights * self.targets(q, v), np.zeros(m)])
        constraints = np.zeros((6 + m, nv + m))
        constraints[:6, :nv] = mass[:6]
        constraints[:6, nv:] = -J[:, :6].T
        constraints[6:, :nv] = J
        right = np.concatenate([-bias[:6], -gamma])
        kkt = np.block([[hessian, constraints.T],
                        [constraints, np.zeros((6 + m, 6 + m))]])
        solution = np.linalg.solve(kkt, np.concatenate([gradient, right]))
        acceleration, forces = solution[:nv], solution[nv:nv + m]
        tau = mass @ acceleration + bias - J.T @ forces
        tau[:6] = 0.0                  # zero up to round-off: the base rows are constraints
        return tau, acceleration, forces


def run(dynamics, duration: float = DURATION, dt: float = STEP) -> dict:
    """Stand, get pushed, recover: the closed loop simulated with the contacts held.
    Returns the trajectory, the controller and the summary's numbers."""
    from symdyn.sim.contacts import simulate_contacts
    controller = WholeBodyController(dynamics, STANDING)

    def torque(t, q, v):
        """The controller's joint torques and the push as the base's wrench (base frame)."""
        tau = controller.solve(q, v)[0]
        tau[:3] += _to_base(q, push(t))
        return tau

    trajectory = simulate_contacts(dynamics, FEET, STANDING, np.zeros(dynamics.nv), torque,
                                   duration, dt, "rk4")
    return {"trajectory": trajectory, "controller": controller, **summary(trajectory)}


def _to_base(q, force) -> np.ndarray:
    """A world force in the base frame: R(quat)^T f."""
    from symdyn.runtime.configuration import rotate
    conjugate = np.concatenate([-q[3:6], q[6:7]])
    return rotate(conjugate, force)


def summary(trajectory) -> dict:
    """The numbers the example prints (and its test checks)."""
    normal = trajectory.normal_forces
    world = trajectory.world_forces.reshape(len(trajectory.t), -1, 3)
    tangential = np.linalg.norm(world[:, :, :2], axis=2)
    height = trajectory.q[:, 2]
    from symdyn.runtime.configuration import difference
    final_error = difference(trajectory.q[-1], STANDING, floating=True)
    return {
        "max_height_deviation": float(np.max(np.abs(height - STANDING[2]))),
        "max_lateral_deviation": float(np.max(np.abs(trajectory.q[:, 1] - STANDING[1]))),
        "min_normal_force": float(normal.min()),
        "max_friction_ratio": float(np.max(tangential / normal)),
        "final_pose_error": float(np.linalg.norm(final_error[:6])),
        "final_base_speed": float(np.linalg.norm(trajectory.dq[-1, :6])),
        "max_base_speed": float(np.max(np.linalg.norm(trajectory.dq[:, :3], axis=1))),
        "max_joint_torque": float(np.max(np.abs(trajectory.tau[:, 6:]))),
        "max_foot_drift": float(trajectory.position_drift.max()),
        "energy_residual": float(np.max(np.abs(trajectory.energy_residual))),
    }


def report(result: dict, name: str) -> str:
    t = result["trajectory"].t
    return "\n".join([
        f"{name}: {len(t) - 1} RK4 steps of {t[1] - t[0]:g} s, feet {FEET} held; push "
        f"{PUSH_FORCE:g} N (world y, half sine) for {PUSH_DURATION:g} s at t = "
        f"{PUSH_START:g} s",
        f"base height: max deviation {result['max_height_deviation'] * 1e3:.3f} mm from "
        f"{STANDING[2]:g} m; lateral excursion {result['max_lateral_deviation'] * 1e3:.2f} mm"
        f", peak speed {result['max_base_speed']:.3f} m/s",
        f"normal forces: min {result['min_normal_force']:.3f} N (all positive: "
        f"{result['min_normal_force'] > 0}); max |f_t|/f_n {result['max_friction_ratio']:.3f}"
        f" (friction cone mu = {FRICTION:g}: {result['max_friction_ratio'] < FRICTION})",
        f"final error: base pose |log6| {result['final_pose_error']:.2e}, base speed "
        f"{result['final_base_speed']:.2e} (m/s, rad/s) at t = {t[-1]:g} s",
        f"max joint torque {result['max_joint_torque']:.3f} N m; feet drift "
        f"(uncorrected, acceleration-level contacts) {result['max_foot_drift']:.2e} m; "
        f"energy balance {result['energy_residual']:.1e} J",
    ])


def plot(result: dict, path) -> None:
    """Base height and the four normal forces against time."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    trajectory = result["trajectory"]
    t = trajectory.t
    figure, axes = plt.subplots(3, 1, figsize=(7, 6.5), sharex=True)
    axes[0].plot(t, (trajectory.q[:, 2] - STANDING[2]) * 1e3, label="base height")
    axes[0].axhline(0.0, color="gray", linestyle="--", label=f"reference {STANDING[2]:g} m")
    axes[0].set_ylabel("height error (mm)")
    axes[1].plot(t, trajectory.q[:, 1] * 1e3, label="base y")
    axes[1].plot(t, [push(time)[1] for time in t], label="push (N)")
    axes[1].set_ylabel("y (mm) | push (N)")
    for index, frame in enumerate(contact_frames()):
        axes[2].plot(t, trajectory.normal_forces[:, index], label=frame,
                     linestyle="--" if frame.startswith("H") else "-")
    axes[2].set_ylabel("normal force (N)")
    axes[2].set_xlabel("t (s)")
    for axis in axes:
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right", fontsize="small", ncol=4)
    axes[0].set_title("Solo12 pushed sideways, whole-body inverse dynamics (KKT)")
    figure.tight_layout()
    figure.savefig(path, dpi=80)
    plt.close(figure)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--folder", help="a generated folder of Solo12 with the feet's "
                        "contacts (default: emitted once into symdyn's cache)")
    parser.add_argument("--plot", default="quadruped_standing.png",
                        help="PNG of the base height and normal forces ('' for none)")
    parser.add_argument("--quick", action="store_true",
                        help=f"{QUICK_DURATION:g} s at {QUICK_STEP:g} s steps (the test's)")
    options = parser.parse_args(argv)
    from symdyn.runtime import load
    dynamics = load(module_folder(options.folder), backend="c")
    duration, dt = (QUICK_DURATION, QUICK_STEP) if options.quick else (DURATION, STEP)
    result = run(dynamics, duration, dt)
    print(report(result, dynamics.name))
    if options.plot:
        try:
            plot(result, options.plot)
            print(f"wrote {options.plot}")
        except ImportError:
            print("no plot: matplotlib is not installed (pip install 'symdyn[plot]')")
    return result


if __name__ == "__main__":
    main()
