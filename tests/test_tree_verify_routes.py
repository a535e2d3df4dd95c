"""``symdyn verify`` of a tree (symdyn.checks.tree): the programs route keys per-frame parts
by the frames' own names (a name that is not an identifier, like the Allegro hand's
``link_3.0``, was compared under its identifier and read as a missing frame: inf), and the
fd(tau(a)) = a identity allows for the rounding of tau - h where h dwarfs M a (heavy
viscous friction on a light link) while still failing a wrong fd."""
import numpy as np

from symdyn.checks.tree import (comparison_checks, identity_checks, random_tree_states,
                                tree_route_checks)
from symdyn.checks.tree_references import ProgramRoute, ReferenceRoute
from symdyn.codegen.tree_functions import jacobian_frames, tree_functions
from symdyn.io.load import load_robot
from symdyn.symbolic.tree import derive_tree

TREE = """name: dotted_tree
gravity: [0, 0, -9.81]
frames:
  - {{name: foot.0, link: knee.0, xyz: [0, 0, -0.4]}}
  - {{name: toe, link: hip.0, xyz: [0, 0, -0.4]}}
links:
  - {{name: hip.0, body: thigh.0, joint: revolute, axis: [0, 1, 0], mass: {mass},
     com: [0, 0, -0.2], inertia: {{xx: {inertia}, yy: {inertia}, zz: {inertia}}},
     parent: base, friction: {{viscous: {viscous}}}}}
  - {{name: knee.0, body: shank.0, joint: revolute, axis: [0, 1, 0], origin: {{xyz: [0, 0, -0.4]}},
     mass: {mass}, com: [0, 0, -0.2], inertia: {{xx: {inertia}, yy: {inertia}, zz: {inertia}}},
     parent: base, friction: {{viscous: {viscous}}}}}
"""


def _routes(tmp_path, mass=1.0, inertia=0.01, viscous=0.0):
    path = tmp_path / "dotted_tree.yaml"
    path.write_text(TREE.format(mass=mass, inertia=inertia, viscous=viscous))
    robot = load_robot(str(path))
    equations = derive_tree(robot)
    route = ProgramRoute(equations, tree_functions(equations), {})
    return robot, route, ReferenceRoute(robot, jacobian_frames(equations))


def test_programs_route_keys_frames_by_their_names(tmp_path):
    robot, route, reference = _routes(tmp_path)
    states = random_tree_states(robot, 3, seed=1)
    q = states[0][0]
    assert set(route("fk", q)) == set(reference("fk", q))
    assert any("." in name for name in route("fk", q))
    checks = comparison_checks(route, reference, ["fk", "jacobian_local", "jacobian_world",
                                                  "drift_local", "drift_world"], states)
    assert all(check.error < 1e-12 for check in checks), checks


class _WrongForwardDynamics:
    """A route whose fd is off by 1e-6 relative: the identity must still fail it."""

    def __init__(self, route):
        self.route, self.name = route, "wrong fd"

    def __call__(self, function, *inputs):
        value = self.route(function, *inputs)
        return np.asarray(value) * (1 + 1e-6) if function == "fd" else value


def test_round_trip_allows_for_cancellation_but_fails_a_wrong_fd(tmp_path):
    robot, route, reference = _routes(tmp_path, mass=1e-4, inertia=1e-9, viscous=1000.0)
    states = random_tree_states(robot, 5, seed=2)
    checks = {c.name.split(": ", 1)[1]: c for c in tree_route_checks(route, reference, states,
                                                                     1e-9)}
    assert checks["fd(tau(a)) = a"].passed, checks["fd(tau(a)) = a"]
    plain_robot, plain, plain_reference = _routes(tmp_path)
    plain_states = random_tree_states(plain_robot, 5, seed=2)
    wrong = identity_checks(_WrongForwardDynamics(plain), plain_reference, plain_states, 1e-9)
    (round_trip,) = [c for c in wrong if c.name.endswith("fd(tau(a)) = a")]
    assert not round_trip.passed, round_trip
