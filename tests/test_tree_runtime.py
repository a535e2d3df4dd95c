"""The runtime around a tree's generated module: the configuration space of a free flyer
(``symdyn.runtime.configuration``) against Pinocchio and 40-digit arithmetic, and the
simulation on the quaternion (``symdyn.sim.tree``)."""
import mpmath
import numpy as np
import pytest

from symdyn.errors import SymdynError
from symdyn.numeric import tree
from symdyn.numeric.tree import FREE_FLYER, PRISMATIC, REVOLUTE, TreeBody, TreeModel
from symdyn.runtime import configuration
from symdyn.sim.tree import TreeSystem, momentum, simulate_tree
from symdyn.sim.trajectory import SimulationError

pin = pytest.importorskip("pinocchio")

JOINTS = 3
#: rotation angles of the steps checked: tiny, the series' edge, small, large, near pi
ANGLES = (0.0, 1e-12, 1e-9, 1e-6, 9.9e-5, 1.01e-4, 1e-3, 0.1, 1.0, 3.0, np.pi - 1e-6,
          np.pi + 1e-6, 5.0, 10.0)


def free_flyer_model():
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    for k, axis in enumerate((pin.JointModelRX(), pin.JointModelRY(), pin.JointModelPZ())):
        joint = model.addJoint(joint, axis, pin.SE3.Identity(), f"joint{k + 1}")
    return model


def steps(rng, count=20):
    """Velocities whose base rotation has each angle of ANGLES."""
    for angle in ANGLES:
        for _ in range(count):
            v = rng.standard_normal(6 + JOINTS)
            v[3:6] *= angle / np.linalg.norm(v[3:6])
            yield angle, v


def configurations(rng, count=None):
    return configuration.random_configuration(-np.ones(JOINTS), np.ones(JOINTS), True, rng,
                                              count)


def worst(actual, expected):
    return float(np.max(np.abs(np.asarray(actual) - np.asarray(expected))))


def test_integrate_and_difference_against_pinocchio():
    model = free_flyer_model()
    rng = np.random.default_rng(22)
    errors = {"integrate": 0.0, "difference": 0.0}
    for angle, v in steps(rng):
        q = configurations(rng)
        ours, theirs = configuration.integrate(q, v, 1.0, True), pin.integrate(model, q, v)
        if angle == np.pi:
            continue
        errors["integrate"] = max(errors["integrate"], worst(ours, theirs))
        other = configurations(rng) if angle > 3 else theirs
        errors["difference"] = max(errors["difference"],
                                   worst(configuration.difference(q, other, True),
                                         pin.difference(model, q, other)))
        assert abs(np.linalg.norm(ours[3:7]) - 1.0) < 1e-15
    assert errors["integrate"] <= 1e-12 and errors["difference"] <= 1e-12, errors


def test_half_turn_is_the_same_placement_as_pinocchios():
    """At a rotation of exactly pi the quaternion's sign is a tie (its dot with q is 0):
    both give the same rotation."""
    model = free_flyer_model()
    q = configuration.neutral(JOINTS, True)
    v = np.array([0.3, 0.1, -0.2, 0.0, 0.0, np.pi, 0.1, 0.2, 0.3])
    ours, theirs = configuration.integrate(q, v, 1.0, True), pin.integrate(model, q, v)
    assert worst(ours[:3], theirs[:3]) < 1e-14 and worst(ours[7:], theirs[7:]) == 0
    rotation = pin.Quaternion(*ours[3:7][[3, 0, 1, 2]]).matrix()   # Quaternion(w, x, y, z)
    assert worst(rotation, pin.Quaternion(*theirs[3:7][[3, 0, 1, 2]]).matrix()) < 1e-15


def exp6_40_digits(twist):
    """(position, quaternion) of exp6 in 40-digit arithmetic, an independent route."""
    with mpmath.workdps(40):
        linear = mpmath.matrix([mpmath.mpf(float(x)) for x in twist[:3]])
        angular = mpmath.matrix([mpmath.mpf(float(x)) for x in twist[3:]])
        angle = mpmath.norm(angular)
        x, y, z = angular
        skew = mpmath.matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])
        if angle == 0:
            return np.array([float(c) for c in linear] + [0, 0, 0, 1])
        v_matrix = (mpmath.eye(3) + (1 - mpmath.cos(angle)) / angle ** 2 * skew
                    + (angle - mpmath.sin(angle)) / angle ** 3 * skew * skew)
        position = v_matrix * linear
        vector = mpmath.sin(angle / 2) / angle * angular
        sign = 1 if mpmath.cos(angle / 2) >= 0 else -1     # in the identity's hemisphere
        return np.array([float(c) for c in (*position, *(sign * vector),
                                             sign * mpmath.cos(angle / 2))])


def test_exp6_and_log6_against_40_digit_arithmetic():
    rng = np.random.default_rng(5)
    q = configuration.neutral(0, True)
    errors = []
    for angle, v in steps(rng, 5):
        twist = v[:6]
        exact = exp6_40_digits(twist)
        errors.append(worst(configuration.integrate(q, twist, 1.0, True), exact))
        if 0 < angle < np.pi - 1e-3:         # log6 of the rounded placement gives the twist back
            assert worst(configuration.difference(q, exact, True), twist) < 1e-14 * max(
                1.0, np.linalg.norm(twist) / (np.pi - angle))
    assert max(errors) < 2e-15, max(errors)


def test_batches_are_the_single_states_and_difference_inverts_integrate():
    rng = np.random.default_rng(3)
    q = configurations(rng, 50)
    v = rng.standard_normal((50, 6 + JOINTS))
    batch = configuration.integrate(q, v, 0.1, True)
    assert batch.shape == (50, 7 + JOINTS)
    for k in range(50):
        assert np.array_equal(batch[k], configuration.integrate(q[k], v[k], 0.1, True))
    back = configuration.difference(q, batch, True)
    assert worst(back, 0.1 * v) < 1e-13
    one = configuration.integrate(q, v[0], 0.1, True)       # one velocity for every state
    assert worst(one[7], configuration.integrate(q[7], v[0], 0.1, True)) == 0
    assert np.allclose(np.linalg.norm(batch[:, 3:7], axis=1), 1.0, rtol=0, atol=1e-15)
    fixed = configuration.integrate(q[:, 7:], v[:, 6:], 0.5)
    assert np.array_equal(fixed, q[:, 7:] + 0.5 * v[:, 6:])
    assert np.array_equal(configuration.difference(q[:, 7:], fixed), fixed - q[:, 7:])


def test_random_configurations_neutral_and_normalize():
    lower, upper = np.array([-1.0, 0.0, 2.0]), np.array([1.0, 0.5, 2.0])
    q = configuration.random_configuration(lower, upper, True, 7, count=1000)
    assert q.shape == (1000, 10)
    assert np.allclose(np.linalg.norm(q[:, 3:7], axis=1), 1.0, rtol=0, atol=1e-15)
    assert np.all(q[:, 7:] >= lower) and np.all(q[:, 7:] <= upper)
    assert np.all(q[:, 6] >= 0)
    # uniform on SO(3): E[w^2] = 1/4 for each coefficient of a uniform unit quaternion
    assert np.allclose(np.mean(q[:, 3:7] ** 2, axis=0), 0.25, atol=0.03)
    assert np.array_equal(configuration.neutral(2, True), [0, 0, 0, 0, 0, 0, 1, 0, 0])
    assert np.array_equal(configuration.neutral(2), [0, 0])
    scaled = q[0].copy()
    scaled[3:7] *= 3.0
    assert worst(configuration.normalize(scaled, True), q[0]) < 1e-15
    assert configuration.random_configuration(lower, upper, False, 1).shape == (3,)


@pytest.mark.parametrize("call, message", [
    (lambda: configuration.integrate(np.zeros(5), np.zeros(4), 1.0, True), "at least 7"),
    (lambda: configuration.integrate(np.zeros(8), np.zeros(8), 1.0, True), r"v: expected"),
    (lambda: configuration.difference(np.zeros(8), np.zeros(9), 1.0), "differ in size"),
    (lambda: configuration.normalize(np.zeros(7), True), "quaternion"),
    (lambda: configuration.random_configuration([1.0], [0.0]), "lower <= upper"),
])
def test_bad_input_is_one_clear_error(call, message):
    with pytest.raises(SymdynError, match=message):
        call()


# -- simulation on the quaternion ------------------------------------------------------
class NumericTree:
    """The numeric reference (symdyn.numeric.tree) dressed as a loaded tree module."""

    def __init__(self, model):
        self.model, self.nq, self.nv = model, model.nq, model.nv

    def fd(self, q, v, tau, params=None):
        return tree.aba(self.model, q, v, tau)

    def M(self, q, params=None):
        return tree.crba(self.model, q)

    def h(self, q, v, params=None):
        return tree.nonlinear_effects(self.model, q, v)

    def g(self, q, params=None):
        return tree.gravity(self.model, q)

    def com(self, q, params=None):
        return tree.center_of_mass(self.model, q)

    def com_jacobian(self, q, params=None):
        return tree.center_of_mass_jacobian(self.model, q)


def skew(x):
    return np.array([[0, -x[2], x[1]], [x[2], 0, -x[0]], [-x[1], x[0], 0]])


class RigidBody:
    """One free-flying rigid body written out by hand: with I the spatial inertia at the
    body origin, a = I^-1 (tau - v x* I v) + (R^T g, 0)."""

    nq, nv = 7, 6

    def __init__(self, mass, com, inertia, gravity):
        cross = skew(com)
        self.mass, self.center, self.gravity = mass, np.asarray(com), np.asarray(gravity)
        self.inertia = np.block([[mass * np.eye(3), -mass * cross],
                                 [mass * cross, inertia - mass * cross @ cross]])

    def rotation(self, q):
        return np.column_stack([configuration.rotate(q[3:7], e) for e in np.eye(3)])

    def _bias(self, v):
        momentum = self.inertia @ v
        linear, angular = v[:3], v[3:]
        return np.concatenate([np.cross(angular, momentum[:3]),
                               np.cross(angular, momentum[3:]) + np.cross(linear, momentum[:3])])

    def _gravity(self, q):
        return np.concatenate([self.rotation(q).T @ self.gravity, np.zeros(3)])

    def fd(self, q, v, tau, params=None):
        return np.linalg.solve(self.inertia, tau - self._bias(v)) + self._gravity(q)

    def M(self, q, params=None):
        return self.inertia

    def g(self, q, params=None):
        return -self.inertia @ self._gravity(q)

    def h(self, q, v, params=None):
        return self._bias(v) + self.g(q)

    def com(self, q, params=None):
        return q[:3] + configuration.rotate(q[3:7], self.center)

    def com_jacobian(self, q, params=None):
        rotation = self.rotation(q)
        return np.hstack([rotation, -rotation @ skew(self.center)])


def body_data(name, parent, joint, translation, axis, mass, com, inertia):
    return TreeBody(name, parent, joint, np.eye(3), np.asarray(translation, dtype=float),
                    np.asarray(axis, dtype=float) / np.linalg.norm(axis), mass,
                    np.asarray(com, dtype=float), np.asarray(inertia, dtype=float))


def floating_tree(gravity=(0.0, 0.0, -9.81)):
    """A base with two branches: a two-link arm and a prismatic one."""
    inertia = np.diag([0.02, 0.03, 0.04]) + 0.004
    bodies = (body_data("base", -1, FREE_FLYER, (0, 0, 0), (0, 0, 1), 2.0, (0.01, 0.02, 0),
                        np.diag([0.2, 0.3, 0.25])),
              body_data("upper", 0, REVOLUTE, (0.2, 0, 0), (0, 1, 0.3), 0.5, (0.1, 0, 0),
                        inertia),
              body_data("lower", 1, REVOLUTE, (0.2, 0, 0), (1, 0, 0), 0.3, (0.05, 0.02, 0),
                        inertia / 2),
              body_data("slider", 0, PRISMATIC, (-0.1, 0.1, 0), (0, 0, 1), 0.4, (0, 0, 0.05),
                        inertia))
    return TreeModel(bodies, gravity=np.asarray(gravity, dtype=float))


def tumbling_state(nq, nv):
    q = configuration.neutral(nq - 7, True)
    q[3:7] = [0.3, -0.2, 0.4, 0.8]
    q = configuration.normalize(q, True)
    v = np.linspace(-1.0, 1.2, nv)
    v[3:6] = [2.0, -3.0, 4.0]                      # tumbling fast about every axis
    return q, v


def test_hand_written_rigid_body_is_the_numeric_reference():
    body = body_data("base", -1, FREE_FLYER, (0, 0, 0), (0, 0, 1), 1.5, (0.1, -0.05, 0.02),
                     np.diag([0.1, 0.2, 0.15]))
    reference = NumericTree(TreeModel((body,)))
    hand = RigidBody(1.5, (0.1, -0.05, 0.02), np.diag([0.1, 0.2, 0.15]), (0, 0, -9.81))
    q, v = tumbling_state(7, 6)
    tau = np.linspace(-1, 1, 6)
    for name, arguments in (("fd", (q, v, tau)), ("M", (q,)), ("g", (q,)), ("h", (q, v)),
                            ("com", (q,)), ("com_jacobian", (q,))):
        assert worst(getattr(hand, name)(*arguments),
                     getattr(reference, name)(*arguments)) < 1e-13, name


def test_free_floating_tree_conserves_energy_and_momentum_on_the_unit_sphere():
    dynamics = NumericTree(floating_tree())
    q, v = tumbling_state(dynamics.nq, dynamics.nv)
    trajectory = simulate_tree(dynamics, q, v, t_end=0.1, dt=2e-3)
    energy_scale = max(abs(trajectory.kinetic[0]), 1.0)
    assert np.max(np.abs(trajectory.energy_residual)) < 1e-7 * energy_scale
    assert np.max(np.abs(np.linalg.norm(trajectory.q[:, 3:7], axis=1) - 1.0)) < 4e-16
    system = TreeSystem(dynamics, q)
    total_mass = sum(b.mass for b in dynamics.model.bodies)
    assert worst(system.weight, total_mass * np.array([0, 0, -9.81])) < 1e-12
    linear0, angular0 = momentum(dynamics, trajectory.q[0], trajectory.dq[0])
    for t, position, velocity in zip(trajectory.t[::5], trajectory.q[::5],
                                     trajectory.dq[::5]):
        linear, angular = momentum(dynamics, position, velocity)
        assert worst(linear, linear0 + system.weight * t) < 1e-9
        assert worst(angular, angular0) < 1e-9 * np.linalg.norm(angular0)


def test_without_gravity_the_whole_momentum_is_conserved_and_the_centre_moves_straight():
    dynamics = NumericTree(floating_tree(gravity=(0.0, 0.0, 0.0)))
    q, v = tumbling_state(dynamics.nq, dynamics.nv)
    trajectory = simulate_tree(dynamics, q, v, t_end=0.1, dt=2e-3)
    first = momentum(dynamics, trajectory.q[0], trajectory.dq[0])
    last = momentum(dynamics, trajectory.q[-1], trajectory.dq[-1])
    assert worst(last[0], first[0]) < 1e-9 * np.linalg.norm(first[0])   # RK4 error, O(dt^4)
    assert worst(last[1], first[1]) < 1e-9 * np.linalg.norm(first[1])
    centres = np.array([dynamics.com(x) for x in trajectory.q])
    expected = centres[0] + np.outer(trajectory.t, first[0]) / 3.2        # total mass 3.2 kg
    assert worst(centres, expected) < 1e-10


def test_semi_implicit_steps_keep_the_quaternion_and_a_bounded_energy_error():
    body = RigidBody(1.5, (0.1, -0.05, 0.02), np.diag([0.1, 0.2, 0.15]), (0, 0, -9.81))
    q, v = tumbling_state(7, 6)
    drifts = []
    for dt in (2e-3, 1e-3):
        trajectory = simulate_tree(body, q, v, t_end=0.2, dt=dt, method="semi-implicit")
        assert np.max(np.abs(np.linalg.norm(trajectory.q[:, 3:7], axis=1) - 1.0)) < 4e-16
        drifts.append(np.max(np.abs(trajectory.energy_residual)))
    assert 1.7 < drifts[0] / drifts[1] < 2.3, drifts            # first order in dt


def test_rk4_on_the_manifold_is_of_order_four():
    """Errors of the final state against a fine step shrink 16 times per halved step (a
    step that added body velocities of different stages without dexp^-1 is of order 2)."""
    body = RigidBody(1.5, (0.1, -0.05, 0.02), np.diag([0.1, 0.2, 0.15]), (0, 0, -9.81))
    q, v = tumbling_state(7, 6)
    finals = {dt: simulate_tree(body, q, v, t_end=0.4, dt=dt) for dt in (0.02, 0.01, 0.00125)}
    reference = finals[0.00125]

    def error(dt):
        return np.linalg.norm(np.concatenate([
            configuration.difference(reference.q[-1], finals[dt].q[-1], True),
            finals[dt].dq[-1] - reference.dq[-1]]))

    assert error(0.02) / error(0.01) > 12.0, (error(0.02), error(0.01))


def test_tree_simulation_errors():
    dynamics = NumericTree(floating_tree())
    q, v = tumbling_state(dynamics.nq, dynamics.nv)
    with pytest.raises(SymdynError, match="expected shapes"):
        simulate_tree(dynamics, q[:-1], v)
    with pytest.raises(SymdynError, match="unknown method 'scipy'"):
        simulate_tree(dynamics, q, v, method="scipy")
    with pytest.raises(SimulationError, match="energy drift"):
        simulate_tree(dynamics, q, 40 * v, t_end=0.5, dt=0.05)


# -- the benchmark's generated side, the CLI slots -------------------------------------
def tiny_tree():
    """A floating base with a two-link leg and a one-link arm, a frame on each tip."""
    from symdyn.model.joints import Frame, Origin
    from symdyn.model.robot import Link
    from symdyn.model.tree import FLOATING, RigidBody, TreeRobot
    inertia = (0.01, 0.02, 0.015, 0, 0, 0)
    links = (Link.general("revolute", Origin((0.1, 0, 0)), (0, 1, 0), 0.5, (0.05, 0, 0),
                          inertia, name="hip"),
             Link.general("revolute", Origin((0.2, 0, 0)), (1, 0, 0), 0.3, (0.1, 0, 0),
                          inertia, name="knee"),
             Link.general("prismatic", Origin((0, 0.1, 0)), (0, 0, 1), 0.2, (0, 0, 0.05),
                          inertia, name="wrist"))
    frames = (Frame("foot", 2, Origin((0.2, 0, 0))), Frame("hand", 3, Origin((0, 0, 0.1))))
    return TreeRobot("tiny", links, (-1, 0, -1), base=FLOATING,
                     base_body=RigidBody(2, (0, 0, 0.01), (0.1, 0.2, 0.15, 0, 0, 0)),
                     frames=frames, link_names=("thigh", "shin", "upperarm"))


def test_describe_slot_of_a_tree():
    from symdyn import registry
    import symdyn.cli  # noqa: F401  (fills the command line's slots)
    line = registry.slot(tiny_tree(), "describe")(tiny_tree())
    assert line == ("tree of 3 joints RRP on a floating base (4 bodies, 2 leaves), nq = 10, "
                    "nv = 9; parents -1,0,-1; frames foot, hand")


@pytest.fixture(scope="module")
def tiny_folder(tmp_path_factory):
    """The tiny tree's generated C module."""
    from symdyn.codegen.emission import emit
    from symdyn.symbolic.derivation import derive
    folder = tmp_path_factory.mktemp("tiny")
    emit(derive(tiny_tree()), "c", folder)
    return folder / "tiny"


def test_simulating_the_generated_tree_keeps_energy_momentum_and_the_quaternion(
        tiny_folder, capsys):
    from symdyn.cli.simulate import simulate_tree_model
    from symdyn.runtime import load
    dynamics = load(tiny_folder, backend="c")
    q, v = tumbling_state(dynamics.nq, dynamics.nv)
    trajectory = simulate_tree(dynamics, q, v, t_end=0.2, dt=1e-3)
    assert np.max(np.abs(trajectory.energy_residual)) < 1e-9 * trajectory.kinetic[0]
    assert np.max(np.abs(np.linalg.norm(trajectory.q[:, 3:7], axis=1) - 1.0)) < 4e-16
    first = momentum(dynamics, trajectory.q[0], trajectory.dq[0])[1]
    last = momentum(dynamics, trajectory.q[-1], trajectory.dq[-1])[1]
    assert worst(last, first) < 1e-9 * np.linalg.norm(first)
    options = dict(q0_text=None, dq0_text=",".join(map(str, v)), tau_text="0", backend="c",
                   t_end=0.05, dt=1e-3, method="rk4", controller="none", animate=None,
                   output=None, plot_path=None)
    simulate_tree_model(tiny_tree(), "tiny", options)     # emitted from the tree itself
    printed = capsys.readouterr().out
    assert "tiny: 50 rk4 steps" in printed and "floating base" in printed
    assert "quaternion norm" in printed and "angular momentum about the centre of mass" in printed


def test_timed_calls_and_the_c_timer_of_a_generated_tree(tiny_folder):
    from symdyn.bench.tree import PAIRS, time_generated_tree, timed_calls
    from symdyn.runtime import read_manifest
    robot = tiny_tree()
    folder = tiny_folder
    manifest = read_manifest(folder)
    functions = tuple(dict.fromkeys(pair[0] for pair in PAIRS))
    q, v = tumbling_state(robot.nq, robot.nv)
    state = (q, v, np.zeros(robot.nv), np.ones(robot.nv))
    text = timed_calls(manifest, state, 7, functions)
    assert 'TIME("fd", tiny_fd(q, v, tau, out))' in text
    assert 'TIME_BLOCKED("tau_blocked", tiny_tau_blocked(BATCH, Q, V, A, OUT))' in text
    assert "#define NQ 10" in text and "#define FIRST 7" in text
    timings = time_generated_tree(folder, state, 7, functions, 50, 8)
    assert set(timings) == {name for function in functions
                            for name in (function, f"{function}_blocked")}
    assert all(seconds > 0 for seconds in timings.values())


def test_bench_rows_follow_the_functions_of_the_module():
    """The table of counterparts: a family row expands into the module's contact sets (the
    timer's options name each and its frames), rows of absent functions are skipped by
    name, and a function with inputs the C timer lacks is left out of its calls."""
    from symdyn.bench.tree import PAIRS, module_rows, timed_calls
    functions = {name: {"inputs": ["q"], "shape": [3]} for name, _, _ in PAIRS}
    functions["contact_dynamics_LF_RF_6d"] = {"inputs": ["q", "v", "tau"], "shape": [21]}
    functions["dtau"] = {"inputs": ["q", "v", "a"], "shape": [2, 9, 9]}
    functions["impulse_dynamics_LF"] = {"inputs": ["q", "v"], "shape": [12]}
    functions["odd"] = {"inputs": ["q", "w"], "shape": [1]}
    manifest = {"robot": "r", "functions": functions,
                "contact_sets": {"LF,RF:6d": "contact_dynamics_LF_RF_6d"}}
    rows, skipped = module_rows(manifest)
    assert [row[:3] for row in rows[:len(PAIRS)]] == list(PAIRS)
    contact = [row for row in rows if row[0] == "contact_dynamics_LF_RF_6d"]
    assert [(row[1], row[3]) for row in contact] == [
        ("contact_dynamics_LF_RF_6d", ("--contact", "contact_dynamics_LF_RF_6d", "LF,RF:6d"))]
    assert ("dtau", "dtau", "computeRNEADerivatives (dtau_dq, dtau_dv)",
            ("--time", "dtau")) in rows
    assert skipped == ["centroidal_map", "dfd", "contact_dynamics_derivatives_*",
                       "impulse_dynamics_LF (its contact set is not in the manifest)"]
    assert module_rows(None) == ([(*pair, ()) for pair in PAIRS], [])
    state = (np.zeros(3), np.zeros(2), np.zeros(2), np.zeros(2))
    text = timed_calls(manifest, state, 0, ["dtau", "odd", "contact_dynamics_LF_RF_6d"])
    assert 'TIME("dtau", r_dtau(q, v, a, out))' in text and "odd" not in text
    assert "#define OUT_SIZE 162" in text


def test_pinocchio_tree_timer_on_solo12():
    """Pinocchio's C++ algorithms on its own model of Solo12's URDF (the timer is built
    against the wheel once, then cached); no times asserted, only that each is timed."""
    from symdyn.bench.pinocchio_timer import unavailable_reason
    from symdyn.bench.tree import PAIRS, format_tree_report, run_tree_benchmark
    if unavailable_reason() is not None:
        pytest.skip(unavailable_reason())
    import site
    from pathlib import Path
    urdf = next((Path(root) / "cmeel.prefix/share/example-robot-data/robots/solo_description"
                 "/robots/solo12.urdf" for root in site.getsitepackages()
                 if (Path(root) / "cmeel.prefix/share/example-robot-data").is_dir()), None)
    if urdf is None:
        pytest.skip("example-robot-data is not installed")
    report = run_tree_benchmark(urdf, True, frames=("FL_FOOT", "HR_FOOT"), quick=True)
    assert (report["nq"], report["nv"]) == (19, 18)
    assert {key for _, key, _ in PAIRS} <= set(report["pinocchio_cpp"])
    assert all(seconds > 0 for seconds in report["pinocchio_cpp"].values())
    assert "crba" in format_tree_report(report)
    with pytest.raises(SymdynError, match="no frame NOSE"):
        run_tree_benchmark(urdf, True, frames=("NOSE",), quick=True)


def test_the_timer_without_contacts_refuses_a_contact_set(tmp_path):
    """The build without the contact algorithms (what the benches above use: no contact set
    timed; the suite's only real build on a cold cache) refuses --contact, --impulse and
    --contact-derivatives with one line and exit 2."""
    import subprocess
    from symdyn.bench import pinocchio_timer
    if pinocchio_timer.unavailable_reason() is not None:
        pytest.skip(pinocchio_timer.unavailable_reason())
    defines = (pinocchio_timer.WITHOUT_CONTACTS,)
    executable = pinocchio_timer._built(pinocchio_timer._timer_executable(defines), defines)
    path = tmp_path / "model.txt"
    path.write_text(pinocchio_timer.model_text(free_flyer_model()))
    for option in pinocchio_timer.CONTACT_OPTIONS:
        done = subprocess.run([str(executable), str(path), "10", "7", option, "feet", "base"],
                              capture_output=True, text=True, timeout=60)
        assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
        assert done.stderr.startswith(f"{option}: this timer is built without the contact")


TINY_URDF = """<?xml version="1.0"?>
<robot name="tiny">
  <link name="base"><inertial><origin xyz="0 0 0.01"/><mass value="2"/>
    <inertia ixx="0.1" iyy="0.2" izz="0.15" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="hip" type="revolute"><parent link="base"/><child link="thigh"/>
    <origin xyz="0.1 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="5"/></joint>
  <link name="thigh"><inertial><origin xyz="0.05 0 0"/><mass value="0.5"/>
    <inertia ixx="0.01" iyy="0.02" izz="0.015" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="knee" type="revolute"><parent link="thigh"/><child link="shin"/>
    <origin xyz="0.2 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="5"/></joint>
  <link name="shin"><inertial><origin xyz="0.1 0 0"/><mass value="0.3"/>
    <inertia ixx="0.01" iyy="0.02" izz="0.015" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="foot_joint" type="fixed"><parent link="shin"/><child link="foot"/>
    <origin xyz="0.2 0 0"/></joint>
  <link name="foot"/>
  <joint name="wrist" type="prismatic"><parent link="base"/><child link="upperarm"/>
    <origin xyz="0 0.1 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="5"/></joint>
  <link name="upperarm"><inertial><origin xyz="0 0 0.05"/><mass value="0.2"/>
    <inertia ixx="0.01" iyy="0.02" izz="0.015" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="hand_joint" type="fixed"><parent link="upperarm"/><child link="hand"/>
    <origin xyz="0 0 0.1"/></joint>
  <link name="hand"/>
</robot>
"""


def test_bench_slot_of_a_tree_side_by_side_with_pinocchio(tmp_path, tiny_folder, monkeypatch):
    """The bench slot on the tiny tree and the URDF of the same tree: both sides timed,
    every row with its ratios (no times asserted); the generated module agrees with
    Pinocchio's model of the URDF (whose joints Pinocchio orders by name: the leg's
    before the wrist's), so the two time the same tree."""
    from dataclasses import replace
    from symdyn.bench.pinocchio_timer import unavailable_reason
    from symdyn.cli.bench import bench_tree
    if unavailable_reason() is not None:
        pytest.skip(unavailable_reason())
    urdf = tmp_path / "tiny.urdf"
    urdf.write_text(TINY_URDF)
    robot = replace(tiny_tree(), source=str(urdf))
    report, text = bench_tree(robot, str(urdf), 16, True)
    assert report["frames"] == ["foot", "hand"] and (report["nq"], report["nv"]) == (10, 9)
    for row in report["rows"]:
        assert row["ratio"] > 0 and row["blocked_ratio"] > 0, row
    assert set(report["stages_seconds"]) == {"derive", "emit c", "compile and load",
                                             "first call", "total (robot file to first call)"}
    assert "computeJointJacobians + getFrameJacobian (LOCAL)" in text
    from symdyn.bench.pinocchio_timer import cpp_flags
    from symdyn.bench.timer_build import timer_flags
    from symdyn.runtime.flags import code_flags, runtime_flags, targets_this_cpu
    flags = timer_flags()          # one flag set: the runtime's, on both sides, printed
    assert report["flags"] == list(flags) == list(code_flags())
    assert set(flags) <= set(runtime_flags()) and "-O3" in flags
    native = {flag for flag in flags if targets_this_cpu(flag)}
    assert report["cpp_flags"] == list(cpp_flags())
    # the users' C++ flags (the suite builds its timer at SYMDYN_PINOCCHIO_LEVEL, conftest.py)
    from symdyn.bench.pinocchio_timer import LEVEL_VARIABLE
    monkeypatch.delenv(LEVEL_VARIABLE, raising=False)
    assert [f for f in flags if f not in native] == list(cpp_flags())[:len(flags) - len(native)]
    assert f"flags: symdyn C {' '.join(flags)}; Pinocchio's C++ timer " in text
    assert ("not timed (not in the module): dtau, dfd, contact_dynamics_derivatives_*, "
            "contact_dynamics_*") in text.replace(
        "centroidal_map, ", "")
    with pytest.raises(SymdynError, match="compares with Pinocchio's model of its URDF"):
        bench_tree(tiny_tree(), "tiny", 16, True)
    from symdyn.runtime import load
    dynamics = load(tiny_folder, backend="c")
    model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    data = model.createData()
    rng = np.random.default_rng(9)
    for _ in range(5):
        q = configuration.random_configuration(-np.ones(3), np.ones(3), True, rng)
        v, a = rng.standard_normal((2, 9))
        assert worst(dynamics.tau(q, v, a), pin.rnea(model, data, q, v, a)) < 1e-12
        assert worst(dynamics.com(q), pin.centerOfMass(model, data, q)) < 1e-14


def test_evaluate_slot_of_a_tree_is_the_emitted_module(tiny_folder):
    """eval's tree slot (the numeric reference) against the generated C (the programs)."""
    from symdyn.cli.evaluate import evaluate_tree
    from symdyn.runtime import load
    dynamics = load(tiny_folder, backend="c")
    q, v = tumbling_state(10, 9)
    a = np.linspace(-1, 1, 9)
    scaled = q.copy()
    scaled[3:7] *= 2.0                                   # normalised by the slot
    result = evaluate_tree(tiny_tree(), "lagrange", scaled, v, a, {})
    assert worst(result["M"], dynamics.M(q)) < 1e-13
    assert worst(result["h"], dynamics.h(q, v)) < 1e-12
    assert worst(result["g"], dynamics.g(q)) < 1e-12
    assert worst(result["tau"], dynamics.tau(q, v, a)) < 1e-12
    assert worst(result["fd"], a) < 1e-12
    assert worst(result["com"], dynamics.com(q)) < 1e-14
