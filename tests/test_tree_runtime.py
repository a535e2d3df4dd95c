"""The runtime around a tree's generated module: the configuration space of a free flyer
(``symdyn.runtime.configuration``) against Pinocchio and 40-digit arithmetic, and the
simulation on the quaternion (``symdyn.sim.tree``)."""
import mpmath
import numpy as np
import pytest

from symdyn.errors import SymdynError
from symdyn.runtime import configuration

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
