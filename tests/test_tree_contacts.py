"""What whole-body controllers call, numerically (symdyn.numeric.contacts, centroidal,
tree_derivatives, contact_derivatives), against Pinocchio 4.1 at random states of Solo12 (four feet as point
contacts) and TALOS (both soles as 6-D contacts), and against central differences and the
identities each quantity must satisfy."""
import numpy as np
import pytest

from symdyn.errors import SymdynError
from symdyn.model.spatial import numeric_quaternion_rotation
from symdyn.numeric import centroidal, contact_derivatives, contacts, tree, tree_derivatives
from symdyn.numeric.contacts import Contact, ProximalSettings
from symdyn.numeric.tree import LOCAL, LOCAL_WORLD_ALIGNED
from tree_helpers import WORST, assert_close, floating_robot, random_quaternion, random_state

pin = pytest.importorskip("pinocchio")

SOLO = "solo_description/robots/solo12.urdf"
TALOS = "talos_data/robots/talos_reduced.urdf"
SOLO_FEET = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")
TALOS_SOLES = ("left_sole_link", "right_sole_link")
STATES = 20
TOLERANCE = 1e-10                       # relative, against Pinocchio
REFERENCES = {LOCAL: pin.LOCAL, LOCAL_WORLD_ALIGNED: pin.LOCAL_WORLD_ALIGNED}


def pin_contacts(pin_model, specs):
    """The same contacts as Pinocchio's RigidConstraintModels: frame -> (parent joint,
    frame placement), the anchor as joint 2 (the world) and its placement."""
    models = []
    for spec in specs:
        frame = pin_model.frames[pin_model.getFrameId(spec.frame)]
        kind = pin.ContactType.CONTACT_3D if spec.kind == contacts.POINT \
            else pin.ContactType.CONTACT_6D
        model = pin.RigidConstraintModel(kind, pin_model, frame.parentJoint, frame.placement,
                                         0, pin.SE3(*spec.anchor), REFERENCES[spec.reference])
        model.m_baumgarte_parameters.Kp = spec.position_gain
        model.m_baumgarte_parameters.Kd = spec.velocity_gain
        models.append(model)
    return models


def pin_constraint_dynamics(pin_model, specs, q, v, tau, settings):
    models = pin_contacts(pin_model, specs)
    datas = [model.createData() for model in models]
    data = pin_model.createData()
    pin.initConstraintDynamics(pin_model, data, models, datas)
    proximal = pin.ProximalSettings(settings.absolute_accuracy, settings.relative_accuracy,
                                    settings.mu, settings.max_iterations)
    acceleration = pin.constraintDynamics(pin_model, data, q, v, tau, models, datas, proximal)
    jacobian = pin.getConstraintsJacobian(pin_model, data, models, datas)
    return acceleration.copy(), data.lambda_c.copy(), proximal.iter, jacobian.copy()


def pin_impulse_dynamics(pin_model, specs, q, v, restitution, mu):
    models = pin_contacts(pin_model, specs)
    datas = [model.createData() for model in models]
    data = pin_model.createData()
    pin.initConstraintDynamics(pin_model, data, models, datas)
    velocity = pin.impulseDynamics(pin_model, data, q, v, models, datas, restitution,
                                   pin.ProximalSettings(1e-12, 1e-12, mu, 1))
    return velocity.copy(), data.impulse_c.copy()


def contact_sets(robot):
    """(specs, settings) cases: each reference frame, plain and with Baumgarte gains, the
    exact solve, one damped solve and Pinocchio's proximal iterations (accuracies well
    above rounding, so that both stop at the same iteration)."""
    frames, kind = (SOLO_FEET, contacts.POINT) if robot == SOLO else (TALOS_SOLES, contacts.SIX_D)
    rng = np.random.default_rng(7)
    cases = []
    for reference in (LOCAL, LOCAL_WORLD_ALIGNED):
        for gains in ((0.0, 0.0), (30.0, 4.0)):
            specs = tuple(Contact(name, kind, reference, *gains,
                                  anchor=(numeric_quaternion_rotation(random_quaternion(rng)),
                                          rng.normal(size=3)))
                          for name in frames)
            for settings in (ProximalSettings(), ProximalSettings(mu=1e-3),
                             ProximalSettings(1e-8, 1e-8, 1e-2, 100)):
                cases.append((specs, settings))
    return cases


@pytest.mark.parametrize("robot", [SOLO, TALOS])
def test_contact_dynamics_against_pinocchio(robot):
    pin_model, model, _ = floating_robot(robot)
    rng = np.random.default_rng(23)
    cases = contact_sets(robot)
    for state in range(STATES):
        q, v, _, tau = random_state(rng, model)
        specs, settings = cases[state % len(cases)]
        solution = contacts.contact_dynamics(model, q, v, tau, specs, settings)
        acceleration, forces, iterations, jacobian = pin_constraint_dynamics(
            pin_model, specs, q, v, tau, settings)
        assert_close(contacts.contact_jacobian(model, q, specs), jacobian, "contact Jacobian")
        assert_close(solution.acceleration, acceleration, "contact a", TOLERANCE)
        assert_close(solution.forces, forces, "contact lambda", TOLERANCE)
        assert solution.iterations == iterations
        # the equations themselves: M a + h = tau + J^T lambda, J a + gamma + e = mu-term
        mass_matrix = tree.crba(model, q)
        assert_close(mass_matrix @ solution.acceleration + tree.nonlinear_effects(model, q, v),
                     tau + jacobian.T @ solution.forces, "M a + h = tau + J^T lambda", 1e-10)
        if settings.mu == 0.0:
            residual = jacobian @ solution.acceleration + contacts.contact_drift(model, q, v, specs) \
                + contacts.baumgarte_terms(model, q, v, specs)
            assert np.max(np.abs(residual)) <= 1e-9 * max(1.0, np.max(np.abs(forces)))


@pytest.mark.parametrize("robot", [SOLO, TALOS])
def test_impulse_dynamics_against_pinocchio(robot):
    pin_model, model, _ = floating_robot(robot)
    frames, kind = (SOLO_FEET, contacts.POINT) if robot == SOLO else (TALOS_SOLES, contacts.SIX_D)
    rng = np.random.default_rng(24)
    for state in range(STATES):
        q, v, _, _ = random_state(rng, model)
        reference = (LOCAL, LOCAL_WORLD_ALIGNED)[state % 2]
        restitution, mu = ((0.0, 0.0), (0.5, 1e-3))[(state // 2) % 2]
        specs = tuple(Contact(name, kind, reference) for name in frames)
        solution = contacts.impulse_dynamics(model, q, v, specs, restitution, mu)
        velocity, impulses = pin_impulse_dynamics(pin_model, specs, q, v, restitution, mu)
        assert_close(solution.velocity, velocity, "impulse v+", TOLERANCE)
        assert_close(solution.impulses, impulses, "impulse Lambda", TOLERANCE)
        jacobian = contacts.contact_jacobian(model, q, specs)
        assert_close(tree.crba(model, q) @ (solution.velocity - v), jacobian.T @ solution.impulses,
                     "M (v+ - v) = J^T Lambda", 1e-10)
        if mu == 0.0:
            residual = jacobian @ solution.velocity + restitution * jacobian @ v
            assert np.max(np.abs(residual)) <= 1e-12 * np.max(np.abs(jacobian @ v))


@pytest.mark.parametrize("reference, kind", [(LOCAL_WORLD_ALIGNED, contacts.POINT),
                                             (LOCAL, contacts.SIX_D)])
def test_contact_drift_is_the_derivative_of_the_contact_velocity(reference, kind):
    """Along q(t) = integrate(q, v t) (a = 0, no gravity), d/dt (J v) = gamma for the rows
    that are the derivative of a velocity: a point in world axes, a frame's LOCAL twist."""
    _, model, _ = floating_robot(SOLO)
    rng = np.random.default_rng(25)
    specs = tuple(Contact(name, kind, reference) for name in SOLO_FEET)
    step = 1e-6
    for _ in range(3):
        q, v, _, _ = random_state(rng, model)
        forward = contacts.contact_jacobian(model, tree.integrate(model, q, v, step), specs) @ v
        backward = contacts.contact_jacobian(model, tree.integrate(model, q, v, -step), specs) @ v
        assert_close((forward - backward) / (2 * step), contacts.contact_drift(model, q, v, specs),
                     "drift by differences", 1e-7)


@pytest.mark.parametrize("robot", [SOLO, TALOS])
def test_centroidal_quantities_against_pinocchio(robot):
    pin_model, model, _ = floating_robot(robot)
    rng = np.random.default_rng(26)
    mass = sum(body.mass for body in model.bodies)
    for _ in range(STATES):
        q, v, a, _ = random_state(rng, model)
        data = pin_model.createData()
        centroidal_map = centroidal.centroidal_map(model, q)
        assert_close(centroidal_map, pin.computeCentroidalMap(pin_model, data, q), "A_G", 1e-12)
        variation = pin.computeCentroidalMapTimeVariation(pin_model, data, q, v)
        drift = centroidal.centroidal_drift(model, q, v)
        assert_close(drift, variation @ v, "A_G' v", 1e-12)
        pin.ccrba(pin_model, data, q, v)
        assert_close(centroidal.centroidal_inertia(model, q), data.Ig.matrix(), "I_G", 1e-12)
        assert_close(centroidal.centroidal_momentum(model, q, v), data.hg.vector, "h_G", 1e-12)
        pin.centerOfMass(pin_model, data, q, v)
        velocity = centroidal.center_of_mass_velocity(model, q, v)
        assert_close(velocity, data.vcom[0], "CoM velocity", 1e-12)
        pin.computeCentroidalMomentumTimeVariation(pin_model, data, q, v, a)
        assert_close(centroidal_map @ a + drift, data.dhg.vector, "h_G'", 1e-12)
        # identities: A_G v = h_G (two routes), linear rows = m J_com, I_G's blocks
        assert_close(centroidal_map @ v, centroidal.centroidal_momentum(model, q, v),
                     "A_G v = sum X* I v", 1e-12)
        assert_close(centroidal_map[:3], mass * tree.center_of_mass_jacobian(model, q),
                     "A_G linear = m J_com", 1e-12)
        assert_close(velocity, tree.center_of_mass_jacobian(model, q) @ v, "c' = J_com v", 1e-12)
        inertia = centroidal.centroidal_inertia(model, q)
        assert_close(inertia[:3, :3], mass * np.eye(3), "I_G mass block", 1e-12)
        assert np.max(np.abs(inertia[:3, 3:])) <= 1e-12 * mass
    # A_G' v by differences along q(t) = integrate(q, v t)
    step = 1e-6
    for _ in range(3):
        q, v, _, _ = random_state(rng, model)
        forward = centroidal.centroidal_map(model, tree.integrate(model, q, v, step)) @ v
        backward = centroidal.centroidal_map(model, tree.integrate(model, q, v, -step)) @ v
        assert_close((forward - backward) / (2 * step), centroidal.centroidal_drift(model, q, v),
                     "A_G' v by differences", 1e-7)


@pytest.mark.parametrize("robot, frames, rows", [(SOLO, SOLO_FEET, centroidal.LINEAR),
                                                 (TALOS, TALOS_SOLES, centroidal.SPATIAL)])
def test_task_space_inertia_against_pinocchio(robot, frames, rows):
    """Lambda against the inverse of Pinocchio's Delassus matrix of one contact on the
    frame (LOCAL: Pinocchio 4.1's computeDelassusMatrix returns the LOCAL one whatever the
    contact's reference frame), world-aligned against Pinocchio's Jacobian and M; the
    dynamically consistent inverse against its defining identities."""
    pin_model, model, _ = floating_robot(robot)
    rng = np.random.default_rng(27)
    kind = contacts.POINT if rows == centroidal.LINEAR else contacts.SIX_D
    for state in range(STATES):
        q, _, _, _ = random_state(rng, model)
        frame = frames[state % len(frames)]
        reference = (LOCAL, LOCAL_WORLD_ALIGNED)[(state // 2) % 2]
        models = pin_contacts(pin_model, [Contact(frame, kind, reference)])
        datas = [m.createData() for m in models]
        data = pin_model.createData()
        if reference == LOCAL:
            delassus = pin.computeDelassusMatrix(pin_model, data, q, models, datas, 0.0)
        else:
            pin_jacobian = pin.computeFrameJacobian(pin_model, data, q,
                                                    pin_model.getFrameId(frame),
                                                    pin.LOCAL_WORLD_ALIGNED)
            pin_jacobian = pin_jacobian[:3] if rows == centroidal.LINEAR else pin_jacobian
            pin_mass = pin.crba(pin_model, data, q)
            pin_mass = np.triu(pin_mass) + np.triu(pin_mass, 1).T
            delassus = pin_jacobian @ np.linalg.solve(pin_mass, pin_jacobian.T)
        inertia = centroidal.task_space_inertia(model, q, frame, reference, rows)
        assert_close(inertia, np.linalg.inv(delassus), f"Lambda {reference}", TOLERANCE)
        jacobian = tree.frame_jacobian(model, q, frame, reference)
        jacobian = jacobian[:3] if rows == centroidal.LINEAR else jacobian
        inverse = centroidal.dynamically_consistent_inverse(model, q, frame, reference, rows)
        assert_close(jacobian @ inverse, np.eye(len(jacobian)), "J J_bar = 1", 1e-10)
        mass_matrix = tree.crba(model, q)
        assert_close(mass_matrix @ inverse, jacobian.T @ inertia, "M J_bar = J^T Lambda", 1e-10)


def _along(function, point, direction, model=None, step=1e-6):
    """The central difference of ``function`` at ``point`` along ``direction`` (through
    ``integrate`` when ``model`` is given: a tangent direction of q)."""
    if model is None:
        return (function(point + direction * step) - function(point - direction * step)) \
            / (2 * step)
    return (function(tree.integrate(model, point, direction * step))
            - function(tree.integrate(model, point, -direction * step))) / (2 * step)


@pytest.mark.parametrize("robot", [SOLO, TALOS])
def test_derivatives_against_pinocchio(robot):
    pin_model, model, _ = floating_robot(robot)
    rng = np.random.default_rng(28)
    for _ in range(STATES):
        q, v, a, tau = random_state(rng, model)
        data = pin_model.createData()
        derivatives = tree_derivatives.rnea_derivatives(model, q, v, a)
        dtau_dq, dtau_dv, dtau_da = pin.computeRNEADerivatives(pin_model, data, q, v, a)
        assert_close(derivatives.dtau_dq, dtau_dq, "dtau/dq", 1e-12)
        assert_close(derivatives.dtau_dv, dtau_dv, "dtau/dv", 1e-12)
        assert_close(derivatives.dtau_da, np.triu(dtau_da) + np.triu(dtau_da, 1).T, "dtau/da",
                     1e-12)
        forward = tree_derivatives.aba_derivatives(model, q, v, tau)
        da_dq, da_dv, da_dtau = pin.computeABADerivatives(pin_model, data, q, v, tau)
        assert_close(forward.ddq_dq, da_dq, "da/dq", TOLERANCE)
        assert_close(forward.ddq_dv, da_dv, "da/dv", TOLERANCE)
        assert_close(forward.ddq_dtau, np.triu(da_dtau) + np.triu(da_dtau, 1).T, "da/dtau",
                     TOLERANCE)


@pytest.mark.parametrize("robot", [SOLO, TALOS])
def test_derivatives_against_central_differences(robot):
    """Along random directions (tangent for q), derivative @ d against central differences
    (a random direction sees an error in any column)."""
    _, model, _ = floating_robot(robot)
    rng = np.random.default_rng(29)
    for _ in range(2):
        q, v, a, tau = random_state(rng, model)
        inverse = tree_derivatives.rnea_derivatives(model, q, v, a)
        forward = tree_derivatives.aba_derivatives(model, q, v, tau)
        cases = (  # (derivative, function of one argument, point, tangent?, name, tolerance)
            (inverse.dtau_dq, lambda x: tree.rnea(model, x, v, a), q, True, "dtau/dq", 1e-7),
            (inverse.dtau_dv, lambda x: tree.rnea(model, q, x, a), v, False, "dtau/dv", 1e-7),
            (forward.ddq_dq, lambda x: tree.aba(model, x, v, tau), q, True, "da/dq", 1e-6),
            (forward.ddq_dv, lambda x: tree.aba(model, q, x, tau), v, False, "da/dv", 1e-6),
            (forward.ddq_dtau, lambda x: tree.aba(model, q, v, x), tau, False, "da/dtau", 1e-6))
        for derivative, function, point, tangent, name, tolerance in cases:
            for _ in range(2):
                direction = rng.normal(size=model.nv)
                assert_close(derivative @ direction,
                             _along(function, point, direction, model if tangent else None),
                             f"{name} by differences", tolerance)


def test_rnea_derivatives_with_external_wrenches_against_pinocchio():
    pin_model, model, _ = floating_robot(SOLO)
    rng = np.random.default_rng(30)
    for _ in range(5):
        q, v, a, _ = random_state(rng, model)
        wrenches = rng.normal(size=(len(model.bodies), 6))
        derivatives = tree_derivatives.rnea_derivatives(model, q, v, a, wrenches)
        fext = [pin.Force.Zero()] + [pin.Force(wrench) for wrench in wrenches]
        data = pin_model.createData()    # kept alive: the results are views into it
        dtau_dq, dtau_dv, _ = pin.computeRNEADerivatives(pin_model, data, q, v, a, fext)
        assert_close(derivatives.dtau_dq, dtau_dq, "dtau/dq with fext", 1e-12)
        assert_close(derivatives.dtau_dv, dtau_dv, "dtau/dv with fext", 1e-12)


def derivative_cases(robot):
    frames, kind = (SOLO_FEET, contacts.POINT) if robot == SOLO else (TALOS_SOLES, contacts.SIX_D)
    gains = [(0.0, 0.0), (0.0, 3.0)] + ([(5.0, 3.0)] if kind == contacts.POINT else [])
    rng = np.random.default_rng(8)
    return [tuple(Contact(name, kind, reference, *gain, anchor=(np.eye(3), rng.normal(size=3)))
                  for name in frames)
            for reference in (LOCAL, LOCAL_WORLD_ALIGNED) for gain in gains]


@pytest.mark.parametrize("robot", [SOLO, TALOS])
def test_contact_dynamics_derivatives_against_pinocchio(robot):
    pin_model, model, _ = floating_robot(robot)
    rng = np.random.default_rng(31)
    cases = derivative_cases(robot)
    names = ("da/dq", "da/dv", "da/dtau", "dlambda/dq", "dlambda/dv", "dlambda/dtau")
    for state in range(STATES):
        q, v, _, tau = random_state(rng, model)
        specs = cases[state % len(cases)]
        ours = contact_derivatives.contact_dynamics_derivatives(model, q, v, tau, specs)
        models = pin_contacts(pin_model, specs)
        datas = [m.createData() for m in models]
        data = pin_model.createData()
        pin.initConstraintDynamics(pin_model, data, models, datas)
        settings = pin.ProximalSettings(1e-12, 1e-12, 0.0, 1)
        pin.constraintDynamics(pin_model, data, q, v, tau, models, datas, settings)
        theirs = pin.computeConstraintDynamicsDerivatives(pin_model, data, models, datas,
                                                          settings)
        for name, mine, expected in zip(names, ours, theirs):
            assert_close(mine, expected, f"contact {name}", TOLERANCE)


@pytest.mark.parametrize("robot", [SOLO, TALOS])
def test_contact_dynamics_derivatives_against_central_differences(robot):
    """Along random directions (tangent for q): derivative @ d against the central
    difference of (a, lambda) (all columns would cost 4 nv contact solves)."""
    _, model, _ = floating_robot(robot)
    rng = np.random.default_rng(32)
    for specs in derivative_cases(robot)[-1:]:          # world-aligned, with the gains
        q, v, _, tau = random_state(rng, model)
        ours = contact_derivatives.contact_dynamics_derivatives(model, q, v, tau, specs)

        def solved(q_, v_):
            solution = contacts.contact_dynamics(model, q_, v_, tau, specs)
            return np.concatenate([solution.acceleration, solution.forces])

        for _ in range(3):
            direction = rng.normal(size=model.nv)
            assert_close(np.concatenate([ours.ddq_dq, ours.dlambda_dq]) @ direction,
                         _along(lambda x: solved(x, v), q, direction, model),
                         "contact d/dq by differences", 1e-6)
            assert_close(np.concatenate([ours.ddq_dv, ours.dlambda_dv]) @ direction,
                         _along(lambda x: solved(q, x), v, direction),
                         "contact d/dv by differences", 1e-6)


def test_contact_derivatives_refuse_a_six_d_position_gain():
    _, model, _ = floating_robot(TALOS)
    q, v, _, tau = random_state(np.random.default_rng(33), model)
    with pytest.raises(SymdynError, match="position gain of the 6-D contact on "
                                          "'left_sole_link' is not yet supported"):
        contact_derivatives.contact_dynamics_derivatives(
            model, q, v, tau, [Contact("left_sole_link", contacts.SIX_D, position_gain=1.0)])


def test_contact_sets_from_strings_and_bad_input():
    _, model, _ = floating_robot(SOLO)
    parsed = contacts.contacts_of(model, "FL_FOOT, FR_FOOT:6d")
    assert [(c.frame, c.kind, c.reference) for c in parsed] == \
        [("FL_FOOT", "3d", LOCAL), ("FR_FOOT", "6d", LOCAL)]
    q, v = model.neutral(), np.zeros(model.nv)
    with pytest.raises(SymdynError, match="no frame named 'LF_FOOT'"):
        contacts.contact_dynamics(model, q, v, np.zeros(model.nv), "LF_FOOT")
    with pytest.raises(SymdynError, match="kind '2d' is not one of 3d, 6d"):
        contacts.contacts_of(model, "FL_FOOT:2d")
    with pytest.raises(SymdynError, match="the contact set is empty"):
        contacts.contacts_of(model, "")
    with pytest.raises(SymdynError, match="reference frame 'world'"):
        Contact("FL_FOOT", reference="world")
    with pytest.raises(SymdynError, match="position_gain must be a finite number >= 0"):
        Contact("FL_FOOT", position_gain=-1.0)
    with pytest.raises(SymdynError, match="anchor: not a rotation matrix"):
        Contact("FL_FOOT", anchor=(2 * np.eye(3), np.zeros(3)))
    with pytest.raises(SymdynError, match="mu must be a finite number >= 0"):
        ProximalSettings(mu=-1.0)
    with pytest.raises(SymdynError, match="max_iterations must be an integer >= 1"):
        ProximalSettings(max_iterations=0)
    with pytest.raises(SymdynError, match=r"tau must have shape \(18,\)"):
        contacts.contact_dynamics(model, q, v, np.zeros(3), "FL_FOOT")
    with pytest.raises(SymdynError, match=r"the restitution must be in \[0, 1\]"):
        contacts.impulse_dynamics(model, q, v, "FL_FOOT", restitution=2.0)
    with pytest.raises(SymdynError, match="the contacts FL_FOOT:3d, FL_FOOT:3d are not "
                                          "independent"):
        contacts.contact_dynamics(model, q, v, np.zeros(model.nv), "FL_FOOT,FL_FOOT")
    with pytest.raises(SymdynError, match="relative_accuracy must be a finite number >= 0"):
        ProximalSettings(relative_accuracy="tight")
    damped = contacts.contact_dynamics(model, q, v, np.zeros(model.nv), "FL_FOOT,FL_FOOT",
                                       ProximalSettings(mu=1e-3))
    assert np.all(np.isfinite(damped.acceleration))


def test_se3_log_against_pinocchio():
    """The one log6 (the runtime's, of the rotation's quaternion) against ``pin.log6`` on
    random placements, and at angles near 0 and near pi (where a matrix logarithm loses
    digits) against the rotation vector it was made from; the exp6 round trip of each."""
    rng = np.random.default_rng(34)
    cases = [(numeric_quaternion_rotation(random_quaternion(rng)), None) for _ in range(40)]
    for angle in (0.0, 1e-12, 1e-8, 1e-5, 1e-3, 1.0, np.pi - 1e-3, np.pi - 1e-6, np.pi - 1e-9):
        for _ in range(4):
            axis = rng.normal(size=3)
            vector = angle * axis / np.linalg.norm(axis)
            cases.append((pin.exp3(vector), vector))
    for rotation, vector in cases:
        translation = rng.normal(size=3)
        ours = contacts.se3_log(rotation, translation)
        theirs = pin.log6(pin.SE3(rotation, translation)).vector
        # within 0.15 rad of pi pin.log6 itself is off by up to 2e-11 (its exp6 round trip)
        assert_close(ours, theirs, "log6", 1e-12 if np.linalg.norm(ours[3:]) < 3.0 else 1e-10)
        if vector is not None:
            assert_close(ours[3:], vector, "log3", 1e-12)
        placement = pin.exp6(pin.Motion(ours))
        assert_close(placement.rotation, rotation, "exp6(log6) rotation", 1e-14)
        assert_close(placement.translation, translation, "exp6(log6) translation", 1e-14)
    half_turn = contacts.se3_log(pin.exp3(np.array([np.pi, 0.0, 0.0])), np.zeros(3))
    assert_close(np.abs(half_turn), [0.0, 0.0, 0.0, np.pi, 0.0, 0.0], "log6 at pi", 1e-15)



if __name__ == "__main__":
    # the largest relative error of each quantity over every state above
    for name in (SOLO, TALOS):
        test_contact_dynamics_against_pinocchio(name)
        test_impulse_dynamics_against_pinocchio(name)
        test_centroidal_quantities_against_pinocchio(name)
        test_derivatives_against_pinocchio(name)
        test_contact_dynamics_derivatives_against_pinocchio(name)
    test_task_space_inertia_against_pinocchio(SOLO, SOLO_FEET, centroidal.LINEAR)
    test_task_space_inertia_against_pinocchio(TALOS, TALOS_SOLES, centroidal.SPATIAL)
    for what, worst in sorted(WORST.items()):
        print(f"{what:40s} {worst:.2e}")
