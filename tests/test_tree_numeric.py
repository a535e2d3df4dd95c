"""The tree topology (symdyn.model.topology) and the numeric reference for trees with an
optional free-flyer root (symdyn.numeric.tree), against Pinocchio on random trees built
here from the same numbers and on example-robot-data's Solo12 (free flyer), at random
states with random unit quaternions; plus the identities that hold for any tree."""
import numpy as np
import pytest

from symdyn.checks.tree_references import pinocchio_tree_model
from symdyn.errors import SymdynError
from symdyn.model.spatial import numeric_quaternion_rotation
from symdyn.model.topology import WORLD, Topology
from symdyn.numeric import tree
from symdyn.numeric.tree import (FREE_FLYER, LOCAL, LOCAL_WORLD_ALIGNED, PRISMATIC, REVOLUTE,
                                 TreeBody, TreeFrame, TreeModel)
from tree_helpers import (WORST, assert_close, from_pinocchio, random_quaternion, random_state,
                          solo12_path)

pin = pytest.importorskip("pinocchio")


# -- topology --------------------------------------------------------------------------
def test_topology_of_a_branching_tree():
    # 0 base; 1-2 left leg; 3-4 right leg; 5 on the world beside it
    topology = Topology((-1, 0, 1, 0, 3, -1))
    assert topology.count == len(topology) == 6
    assert topology.children(0) == (1, 3) and topology.children(2) == ()
    assert topology.roots == (0, 5) and topology.leaves == (2, 4, 5)
    assert topology.ancestors(4) == (3, 0) and topology.support(4) == (0, 3, 4)
    assert [topology.depth(b) for b in range(6)] == [0, 1, 2, 1, 2, 0]
    assert topology.subtree(0) == (0, 1, 2, 3, 4) and topology.subtree(3) == (3, 4)
    assert topology.path(2, 4) == (2, 1, 0, 3, 4)
    assert topology.path(4, 0) == (4, 3, 0) and topology.path(0, 2) == (0, 1, 2)
    assert topology.path(1, 1) == (1,)
    assert topology.path(2, 5) == (2, 1, 0, WORLD, 5)
    assert topology.is_topological and topology.is_depth_first and not topology.is_chain
    assert Topology((-1, 0, 0, 1)).is_topological and not Topology((-1, 0, 0, 1)).is_depth_first
    assert Topology.chain(4).parents == (-1, 0, 1, 2) and Topology.chain(4).is_chain


def test_topological_order_of_an_unordered_tree():
    topology = Topology((2, -1, 1, 2))            # 1 root, 2 on 1, 0 and 3 on 2
    assert not topology.is_topological and not topology.is_depth_first
    order = topology.topological_order()
    assert sorted(order) == [0, 1, 2, 3]
    position = {body: i for i, body in enumerate(order)}
    assert all(p == WORLD or position[p] < position[b] for b, p in enumerate(topology.parents))


@pytest.mark.parametrize("parents, message", [
    ((-1, 5), "body 1: parent 5 is out of range"),
    ((-1, -2), "body 1: parent -2 is out of range"),
    ((-1, 1), "body 1 is its own parent"),
    ((-1, 2, 3, 1), "cycle through bodies 1 -> 2 -> 3 -> 1"),
    ((1, 0), "cycle through bodies 0 -> 1 -> 0"),
    ((-1, 0.5), "body 1: parent must be an integer"),
    ((-1, True), "body 1: parent must be an integer"),
    (3, "parents must be a sequence of integers"),
])
def test_topology_errors(parents, message):
    with pytest.raises(SymdynError, match=message.replace(">", ".")):
        Topology(parents)


def test_topology_rejects_unknown_bodies():
    with pytest.raises(SymdynError, match="no body 3"):
        Topology((-1, 0, 1)).children(3)
    with pytest.raises(SymdynError, match="a chain needs a body count"):
        Topology.chain(-1)


# -- models and conversion to Pinocchio ------------------------------------------------
def random_tree(rng, count, floating):
    """A random branching tree, numbered depth-first as Pinocchio requires of its joints
    (its CRBA fills contiguous subtree blocks)."""
    lowest = 0 if floating else -1                 # a fixed tree may have several roots
    drawn = [-1] + [int(rng.integers(lowest, index)) for index in range(1, count)]
    order = Topology(tuple(drawn)).topological_order()
    renumber = {old: new for new, old in enumerate(order)}
    parents = [-1 if drawn[old] == -1 else renumber[drawn[old]] for old in order]
    assert Topology(tuple(parents)).is_depth_first
    bodies, frames = [], []
    for index in range(count):
        parent = parents[index]
        if index == 0 and floating:
            joint = FREE_FLYER
        else:
            joint = REVOLUTE if rng.random() < 0.7 else PRISMATIC
        axis = rng.normal(size=3)
        root = rng.normal(size=(3, 3))
        bodies.append(TreeBody(
            name=f"body{index}", parent=parent, joint=joint,
            rotation=numeric_quaternion_rotation(random_quaternion(rng)),
            translation=rng.normal(scale=0.3, size=3), axis=axis / np.linalg.norm(axis),
            mass=rng.uniform(0.5, 3.0), com=rng.normal(scale=0.1, size=3),
            inertia=root @ root.T * 0.05 + 0.01 * np.eye(3)))
        frames.append(TreeFrame(f"frame{index}", index,
                                numeric_quaternion_rotation(random_quaternion(rng)),
                                rng.normal(scale=0.2, size=3)))
    return TreeModel(tuple(bodies), tuple(frames), gravity=rng.normal(size=3) * 5.0)


def to_pinocchio(model):
    """The same tree built in Pinocchio joint by joint (addJoint, appendBodyToJoint,
    addFrame) from the same numbers (the route ``symdyn verify`` uses too)."""
    return pinocchio_tree_model(pin, model)


def compare_with_pinocchio(model, pin_model, frame_ids, q, v, a, tau):
    data = pin_model.createData()
    assert_close(tree.rnea(model, q, v, a), pin.rnea(pin_model, data, q, v, a), "tau")
    mass_matrix = tree.crba(model, q)
    expected = pin.crba(pin_model, data, q).copy()
    expected = np.triu(expected) + np.triu(expected, 1).T
    assert_close(mass_matrix, expected, "M")
    assert_close(tree.nonlinear_effects(model, q, v),
                 pin.nonLinearEffects(pin_model, data, q, v), "h")
    assert_close(tree.gravity(model, q), pin.computeGeneralizedGravity(pin_model, data, q), "g")
    assert_close(tree.forward_dynamics(model, q, v, tau),
                 pin.aba(pin_model, data, q, v, tau), "fd")
    assert_close(tree.aba(model, q, v, tau), pin.aba(pin_model, data, q, v, tau), "aba")
    pin.framesForwardKinematics(pin_model, data, q)
    for (rotation, translation), frame_id in zip(tree.frame_placements(model, q), frame_ids):
        assert_close(rotation, data.oMf[frame_id].rotation, "frame rotation")
        assert_close(translation, data.oMf[frame_id].translation, "frame translation")
    for index, frame_id in enumerate(frame_ids):
        for ours, theirs in ((LOCAL, pin.LOCAL), (LOCAL_WORLD_ALIGNED, pin.LOCAL_WORLD_ALIGNED)):
            assert_close(tree.frame_jacobian(model, q, index, ours),
                         pin.computeFrameJacobian(pin_model, data, q, frame_id, theirs),
                         f"Jacobian {ours}")
    pin.forwardKinematics(pin_model, data, q, v, np.zeros(pin_model.nv))
    pin.updateFramePlacements(pin_model, data)
    for index, frame_id in enumerate(frame_ids):
        for ours, theirs in ((LOCAL, pin.LOCAL), (LOCAL_WORLD_ALIGNED, pin.LOCAL_WORLD_ALIGNED)):
            assert_close(tree.frame_drift(model, q, v, index, ours),
                         pin.getFrameClassicalAcceleration(pin_model, data, frame_id,
                                                           theirs).vector, f"drift {ours}")
    assert_close(tree.center_of_mass(model, q), pin.centerOfMass(pin_model, data, q), "CoM")
    assert_close(tree.center_of_mass_jacobian(model, q),
                 pin.jacobianCenterOfMass(pin_model, data, q), "CoM Jacobian")
    assert_close(tree.kinetic_energy(model, q, v),
                 pin.computeKineticEnergy(pin_model, data, q, v), "kinetic energy")
    for dt in (1.0, 0.01):
        assert_close(tree.integrate(model, q, v, dt), pin.integrate(pin_model, q, v * dt),
                     "integrate")
    q1 = random_state(np.random.default_rng(int(abs(q[-1]) * 1e6)), model)[0]
    assert_close(tree.difference(model, q, q1), pin.difference(pin_model, q, q1), "difference")


def check_properties(model, q, v, a):
    mass_matrix = tree.crba(model, q)
    assert np.array_equal(mass_matrix, mass_matrix.T)
    assert np.min(np.linalg.eigvalsh(mass_matrix)) > 0
    assert_close(0.5 * v @ mass_matrix @ v, tree.kinetic_energy(model, q, v), "1/2 v'Mv = T")
    # tau = M a + h, and M's columns from the RNEA at unit accelerations without gravity
    assert_close(tree.rnea(model, q, v, a), mass_matrix @ a + tree.nonlinear_effects(model, q, v),
                 "tau = M a + h")
    tau = tree.rnea(model, q, v, a)                  # both forward dynamics invert the RNEA
    assert_close(tree.aba(model, q, v, tau), a, "aba(rnea(a)) = a", 1e-10)
    assert_close(tree.forward_dynamics(model, q, v, tau), a, "fd(rnea(a)) = a", 1e-10)
    zero_gravity = TreeModel(model.bodies, model.frames, gravity=np.zeros(3))
    columns = np.column_stack([tree.rnea(zero_gravity, q, np.zeros(model.nv), unit)
                               for unit in np.eye(model.nv)])
    assert_close(columns, mass_matrix, "M from RNEA columns", 1e-11)
    # the integrated configuration stays on the unit sphere; difference inverts integrate
    step = 0.3 * v / max(1.0, np.linalg.norm(v))
    q1 = tree.integrate(model, q, step)
    if model.floating:
        assert abs(np.linalg.norm(q1[3:7]) - 1.0) < 1e-14
    assert_close(tree.difference(model, q, q1), step, "difference(q, integrate(q, v))", 1e-11)


TREES = [(seed, count, floating) for seed, (count, floating) in
         enumerate([(3, True), (4, False), (5, True), (6, False), (7, True), (8, True),
                    (5, False), (8, False), (2, True), (1, True), (6, True), (7, False)])]


@pytest.mark.parametrize("seed, count, floating", TREES)
def test_random_trees_against_pinocchio(seed, count, floating):
    rng = np.random.default_rng(1000 + seed)
    model = random_tree(rng, count, floating)
    pin_model, frame_ids = to_pinocchio(model)
    assert (model.nq, model.nv) == (pin_model.nq, pin_model.nv)
    assert list(pin_model.parents)[1:] == [p + 1 for p in model.topology.parents]
    assert model.nq == model.nv + (1 if floating else 0)
    for _ in range(10):                              # 12 trees x 10 states
        q, v, a, tau = random_state(rng, model)
        compare_with_pinocchio(model, pin_model, frame_ids, q, v, a, tau)
        check_properties(model, q, v, a)


def test_solo12_against_pinocchio():
    pin_model = pin.buildModelFromUrdf(str(solo12_path()), pin.JointModelFreeFlyer())
    model, frame_ids = from_pinocchio(pin_model)
    assert (model.nq, model.nv, len(model.bodies)) == (19, 18, 13) and model.floating
    assert model.topology.children(0) == (1, 4, 7, 10)
    rng = np.random.default_rng(12)
    for _ in range(100):
        q, v, a, tau = random_state(rng, model)
        compare_with_pinocchio(model, pin_model, frame_ids, q, v, a, tau)
        check_properties(model, q, v, a)


def test_integrate_of_a_pure_rotation_and_small_steps():
    body = TreeBody("base", -1, FREE_FLYER, np.eye(3), np.zeros(3), (0, 0, 1), 1.0,
                    np.zeros(3), np.eye(3))
    model = TreeModel((body,))
    pin_model, _ = to_pinocchio(model)
    q = model.neutral()
    for v in (np.array([0, 0, 0, 0, 0, np.pi / 2]), np.array([1e-9, 0, 0, 2e-9, 0, 1e-9]),
              np.array([0.5, -1.0, 0.2, 0.0, 0.0, 3.0]), np.array([0.0, 0.0, 0.0, 4.0, 0, 0]),
              np.array([1.0, 2.0, 3.0, 0, 0, 0]), np.zeros(6)):
        q1 = tree.integrate(model, q, v)
        assert_close(q1, pin.integrate(pin_model, q, v), "integrate")
        assert_close(tree.difference(model, q, q1), pin.difference(pin_model, q, q1),
                     "difference")
        if np.linalg.norm(v[3:]) < np.pi:             # log6 returns angles in [0, pi]
            assert_close(tree.difference(model, q, q1), v, "difference", 1e-9)
    quarter = tree.integrate(model, q, np.array([0, 0, 0, 0, 0, np.pi / 2]))
    assert_close(quarter, [0, 0, 0, 0, 0, np.sin(np.pi / 4), np.cos(np.pi / 4)], "quarter turn")


# -- bad models ------------------------------------------------------------------------
def body(parent, joint=REVOLUTE, **changes):
    values = dict(name="b", parent=parent, joint=joint, rotation=np.eye(3),
                  translation=np.zeros(3), axis=(0, 0, 1), mass=1.0, com=np.zeros(3),
                  inertia=np.eye(3))
    values.update(changes)
    return TreeBody(**values)


@pytest.mark.parametrize("make, message", [
    (lambda: TreeModel((body(-1), body(0, FREE_FLYER))), "a free flyer may only be"),
    (lambda: TreeModel((body(1), body(-1))), "topological order"),
    (lambda: TreeModel((body(-1), body(3))), "out of range"),
    (lambda: body(-1, "spherical"), "joint type 'spherical'"),
    (lambda: body(-1, axis=(0, 0, 2)), "axis must be a unit vector"),
    (lambda: body(-1, mass=-1.0), "mass must be finite and >= 0"),
    (lambda: body(-1, mass="heavy"), "mass must be finite and >= 0"),
    (lambda: TreeModel(("body",)), "bodies must be TreeBody values"),
    (lambda: TreeModel((body(-1),), (TreeFrame("f", 1, np.eye(3), np.zeros(3)),)),
     "frame 'f': no body 1"),
    (lambda: body(-1, rotation=2 * np.eye(3)), "not a rotation matrix"),
    (lambda: body(-1, com=(0, 0)), r"com must be finite numbers of shape \(3,\)"),
    (lambda: body(-1, inertia=[[1, 1, 0], [0, 1, 0], [0, 0, 1]]), "inertia must be symmetric"),
])
def test_bad_models_are_refused(make, message):
    with pytest.raises(SymdynError, match=message):
        make()


def test_bad_state_and_frame_are_refused():
    model = TreeModel((body(-1),), (TreeFrame("tip", 0, np.eye(3), np.zeros(3)),))
    with pytest.raises(SymdynError, match=r"q must have shape \(1,\)"):
        tree.rnea(model, np.zeros(2), np.zeros(1), np.zeros(1))
    with pytest.raises(SymdynError, match="no frame named 'foot'"):
        tree.frame_jacobian(model, np.zeros(1), "foot")
    with pytest.raises(SymdynError, match="reference frame 'world'"):
        tree.frame_jacobian(model, np.zeros(1), "tip", "world")


if __name__ == "__main__":
    # the largest relative error of each quantity against Pinocchio over every state above
    for case in TREES:
        test_random_trees_against_pinocchio(*case)
    test_solo12_against_pinocchio()
    for what, worst in sorted(WORST.items()):
        print(f"{what:40s} {worst:.2e}")
