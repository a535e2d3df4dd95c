"""``symdyn verify`` and ``symdyn latex`` of a kinematic tree: the checks pass on small trees
(fixed and floating, armature, friction, a free parameter), fail when a function is wrong,
and the LaTeX report of the planar walker prints M and g equal to the numeric reference
(read back through the report's meaning, not its text) or refuses a large tree in one
line."""
import shutil
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
import sympy
from click.testing import CliRunner
from test_tree_programs import branching_fixed_tree, floating_two_legs

import symdyn
from symdyn.checks.suite import verify_tree
from symdyn.checks.tree import (batch_checks, numeric_robot, pinocchio_route, random_tree_states,
                                tree_route_checks)
from symdyn.checks.tree_references import ModuleRoute, ProgramRoute, ReferenceRoute
from symdyn.cli import main
from symdyn.codegen.tree_functions import jacobian_frames, tree_functions
from symdyn.errors import SymdynError
from symdyn.io import load_robot
from symdyn.latex import render_latex
from symdyn.latex.tree import build_tree_report, closed_form
from symdyn.model.tree import RigidBody

WALKER = Path(__file__).resolve().parent / "data" / "walker2.yaml"

#: a floating base with two one-joint legs and a fixed foot on each
TWO_LEG_URDF = """<robot name="hopper">
  <link name="base"><inertial><mass value="3"/><origin xyz="0 0 0.05"/>
    <inertia ixx="0.05" iyy="0.04" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="left"><inertial><mass value="0.5"/><origin xyz="0 0 -0.1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="right"><inertial><mass value="0.5"/><origin xyz="0 0 -0.1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="left_foot"/><link name="right_foot"/>
  <joint name="left_hip" type="revolute"><parent link="base"/><child link="left"/>
    <origin xyz="0 0.1 0" rpy="0.1 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="5"/></joint>
  <joint name="right_hip" type="revolute"><parent link="base"/><child link="right"/>
    <origin xyz="0 -0.1 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="5"/></joint>
  <joint name="left_ankle" type="fixed"><parent link="left"/><child link="left_foot"/>
    <origin xyz="0 0 -0.2"/></joint>
  <joint name="right_ankle" type="fixed"><parent link="right"/><child link="right_foot"/>
    <origin xyz="0 0 -0.2"/></joint>
</robot>
"""


def run(*arguments):
    return CliRunner().invoke(main, [str(a) for a in arguments])


@lru_cache(maxsize=None)
def walker():
    return load_robot(WALKER)


def with_free_mass(robot):
    """The floating two-leg tree with its base mass a free parameter ``m0``."""
    from dataclasses import replace
    body = robot.base_body
    return replace(robot, base_body=RigidBody(sympy.Symbol("m0", positive=True), body.com,
                                              body.inertia))


def failed(checks):
    return [c.line() for c in checks if not c.passed]


def test_programs_pass_every_check_on_small_trees():
    for robot in (walker(), branching_fixed_tree(), with_free_mass(floating_two_legs())):
        checks = verify_tree(robot, count=3, seed=4, backends=False)
        assert not failed(checks), (robot.name, failed(checks))
        names = {c.name for c in checks}
        for function in ("M", "h", "g", "tau", "fd", "com", "com_jacobian", "fk",
                         "jacobian_local", "jacobian_world", "drift_local", "drift_world"):
            assert f"programs: {function} vs numeric reference" in names
            if _has_pinocchio():
                assert f"programs: {function} vs Pinocchio" in names
        assert "programs: v^T Mdot v = 2 v^T (h - g - friction)" in names
        assert "programs: 1/2 v^T M v = kinetic energy" in names


def _has_pinocchio():
    try:
        import pinocchio  # noqa: F401
    except ImportError:
        return False
    return True


def test_random_states_have_unit_quaternions():
    states = random_tree_states(floating_two_legs(), 50, seed=1)
    quaternions = np.array([q[3:7] for q, *_ in states])
    assert np.allclose(np.linalg.norm(quaternions, axis=1), 1.0, rtol=0, atol=1e-15)
    assert np.std(quaternions[:, 0]) > 0.2          # spread over SO(3), not one attitude


class Wrong:
    """A route that returns ``function`` changed by ``change``, everything else as given."""

    def __init__(self, route, function, change):
        self.route, self.function, self.change = route, function, change
        self.name = "wrong"

    def __call__(self, function, *inputs):
        value = self.route(function, *inputs)
        return self.change(value, *inputs) if function == self.function else value


@pytest.mark.parametrize("function, change, expected", [
    ("M", lambda M, q: M + np.outer(np.arange(len(M)), np.ones(len(M))) * 1e-6,
     {"M vs numeric reference", "M symmetric", "1/2 v^T M v = kinetic energy"}),
    ("g", lambda g, q: 1.0001 * g, {"g vs numeric reference", "g = -m J_com^T g0",
                                    "g = dV/dq (differences)", "h(q, 0) = g(q)"}),
    ("h", lambda h, q, v: h + 1e-3 * v * np.abs(v),
     {"h vs numeric reference", "tau = M a + h", "v^T Mdot v = 2 v^T (h - g - friction)"}),
    ("com_jacobian", lambda J, q: J * 1.001,
     {"com_jacobian vs numeric reference", "g = -m J_com^T g0",
      "J_com = d com/dq (differences)"}),
    ("drift_world", lambda d, q, v: {k: x + 1e-6 for k, x in d.items()},
     {"drift_world vs numeric reference"}),
    ("jacobian_world", lambda J, q: {k: x[:, ::-1] for k, x in J.items()},
     {"jacobian_world vs numeric reference", "J_world = d fk/dq (differences)"}),
])
def test_a_wrong_function_fails_its_checks(function, change, expected):
    robot, parameters = numeric_robot(floating_two_legs())
    equations = symdyn.derive(robot)
    reference = ReferenceRoute(robot, jacobian_frames(equations))
    route = Wrong(ProgramRoute(equations, tree_functions(equations), parameters), function,
                  change)
    checks = tree_route_checks(route, reference, random_tree_states(robot, 2), 1e-9)
    failing = {c.name.removeprefix("wrong: ") for c in checks if not c.passed}
    assert expected <= failing, (expected - failing, failing)


@pytest.mark.parametrize("make", [lambda: with_free_mass(floating_two_legs()),
                                  branching_fixed_tree], ids=["floating", "friction"])
def test_the_emitted_c_module_passes(tmp_path, make):
    """The C modules of the floating two-leg tree with a free parameter and of the fixed
    branching tree with armature, viscous and Coulomb friction (numba's module is the same
    blocks printed again; ``symdyn verify`` checks both)."""
    robot = make()
    equations = symdyn.derive(robot)
    symdyn.emit(equations, "c", tmp_path)
    dynamics = symdyn.runtime.load(tmp_path / robot.name, backend="c")
    numeric, parameters = numeric_robot(robot)
    reference = ReferenceRoute(numeric, jacobian_frames(equations))
    route = ModuleRoute(dynamics, parameters)
    states = random_tree_states(robot, 3)
    checks = tree_route_checks(route, reference, states, 1e-9, pinocchio_route(reference))
    checks += batch_checks(route, states)
    assert not failed(checks), failed(checks)
    assert any(c.name == "c: batched = single (every function; blocked code)" for c in checks)


def test_cli_verify_prints_a_table_for_yaml_and_floating_urdf(tmp_path):
    result = run("verify", WALKER, "--no-backends", "--count", "2", "--tolerance", "1e-9")
    assert result.exit_code == 0, result.output
    assert "programs: M vs numeric reference" in result.output
    assert ", 0 failed" in result.output
    urdf = tmp_path / "hopper.urdf"
    urdf.write_text(TWO_LEG_URDF)
    result = run("verify", urdf, "--floating", "--no-backends", "--states", "2")
    assert result.exit_code == 0, result.output
    assert "programs: jacobian_world vs numeric reference" in result.output
    assert ", 0 failed" in result.output


# -- LaTeX --------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def walker_report():
    return build_tree_report(symdyn.derive(walker()))


def test_walker_report_prints_m_and_g_equal_to_the_reference():
    report, sections = walker_report()
    robot = walker()
    reference = ReferenceRoute(robot, ())
    printed = {entry.key: report.display(entry) for section in sections
               for entry in section.entries}
    assert ("M", 0, 0) in printed and ("g", 2) in printed
    form = report.eom
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = rng.uniform(-np.pi, np.pi, robot.nq)
        values = dict(zip(form.q, q))
        mass, gravity = reference("M", q), reference("g", q)
        for i in range(robot.nv):
            expected = gravity[i]
            got = report.evaluate(printed[("g", i)], values) if ("g", i) in printed else 0.0
            assert abs(got - expected) <= 1e-12 * np.abs(gravity).max(), ("g", i)
            for j in range(i, robot.nv):
                got = report.evaluate(printed[("M", i, j)], values) \
                    if ("M", i, j) in printed else 0.0
                assert abs(got - mass[i, j]) <= 1e-12 * np.abs(mass).max(), ("M", i, j)


def test_walker_document_and_floating_rows():
    text = render_latex(symdyn.derive(walker()))
    assert r"\begin{document}" in text and "M_{11}" in text and "g_{3}" in text
    assert "do not edit by hand" in text
    legs = render_latex(symdyn.derive(floating_two_legs()), what=("g",))
    assert "quaternion" in legs and "q_{4}" in legs and "M_{11}" not in legs
    with pytest.raises(SymdynError, match="M and g only"):
        render_latex(symdyn.derive(walker()), what=("M", "C"))


def test_large_trees_are_refused_in_one_line():
    with pytest.raises(SymdynError) as error:
        closed_form(symdyn.derive(walker()), limit=100)
    message = str(error.value)
    assert message.startswith("walker2: too large for a LaTeX report (")
    assert "distinct subexpressions" in message and "\n" not in message


def test_cli_latex_and_pdf(tmp_path):
    output = tmp_path / "walker.tex"
    pdf = shutil.which("pdflatex") is not None
    result = run("latex", WALKER, "-o", output, *(["--pdf"] if pdf else []))
    assert result.exit_code == 0, result.output
    assert "M_{11}" in output.read_text()
    if pdf:
        assert (tmp_path / "walker.pdf").stat().st_size > 0
