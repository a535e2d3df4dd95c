"""Inertia checks that serve real data: a tensor that breaks the triangle inequality loads
with one warning per link saying how far off it is (strict=True / --strict: an error);
negative masses and tensors that are not symmetric positive semidefinite stay errors.  The
unrepaired published Puma 560 (Corke's numbers) is the test case."""
import copy
import warnings
from pathlib import Path

import numpy as np
import pytest
import sympy
import yaml
from click.testing import CliRunner

import symdyn
from helpers import robot as bundled
from symdyn.cli import main
from symdyn.errors import InertiaWarning, RobotFileError
from symdyn.model.inertia import inertia_problem, judge_inertia, triangle_excess
from symdyn.numeric import numeric_equations, rnea

DATA = Path(__file__).parent / "data"
CORKE = DATA / "puma560_corke.yaml"


def _load_with_warnings(path, **options):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = symdyn.load_robot(path, **options)
    return robot, [w for w in caught if issubclass(w.category, InertiaWarning)]


def test_unrepaired_puma_loads_with_one_warning_per_link():
    robot, caught = _load_with_warnings(CORKE)
    assert robot.dof == 6
    messages = [str(w.message) for w in caught]
    assert len(messages) == 2
    assert "link 1" in messages[0] and "0.35 kg m^2" in messages[0]
    assert "link 3" in messages[1] and "0.0075 kg m^2" in messages[1]     # 0.086 - 0.066 - 0.0125
    assert all(str(CORKE) in m and "strict" in m for m in messages)


def test_strict_refuses_it_naming_the_link():
    with pytest.raises(RobotFileError) as caught:
        symdyn.load_robot(CORKE, strict=True)
    assert caught.value.link == 1 and caught.value.key == "inertia"
    assert "triangle inequality" in str(caught.value) and str(CORKE) in str(caught.value)


def test_cli_warns_and_strict_exits_2():
    runner = CliRunner()
    result = runner.invoke(main, ["eval", str(CORKE), "--q", "0,0,0,0,0,0"])
    assert result.exit_code == 0, result.output
    assert result.stderr.count("symdyn: warning:") == 2 and "link 3" in result.stderr
    result = runner.invoke(main, ["eval", str(CORKE), "--strict", "--q", "0,0,0,0,0,0"])
    assert result.exit_code == 2
    assert "link 1" in result.stderr and "Traceback" not in result.output


def test_unrepaired_puma_dynamics_are_those_of_its_numbers():
    """The derivation, the numeric RNEA and Pinocchio agree on the published numbers."""
    pinocchio = pytest.importorskip("pinocchio")
    from symdyn.numeric.pinocchio_model import pinocchio_model

    robot, _ = _load_with_warnings(CORKE)
    equations = numeric_equations(symdyn.derive(robot))
    model = pinocchio_model(robot)
    data = model.createData()
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, dq, ddq = rng.uniform(-2, 2, (3, 6))
        reference = rnea(robot, q, dq, ddq)
        np.testing.assert_allclose(equations.tau(q, dq, ddq), reference, rtol=1e-12, atol=1e-10)
        rigid = rnea(robot, q, dq, ddq, friction=False)
        np.testing.assert_allclose(pinocchio.rnea(model, data, q, dq, ddq), rigid, rtol=1e-12,
                                   atol=1e-10)


def test_the_bundled_repair_of_link_1_changes_no_torque():
    """Link 1 turns about its y axis only: its Ixx, Izz (0 published, 0.175 bundled) do not
    enter the dynamics; link 3's Izz (0.0125 published, 0.020 bundled) does."""
    published, _ = _load_with_warnings(CORKE)
    document = yaml.safe_load(CORKE.read_text())
    document["links"][2]["inertia"]["zz"] = 0.020
    with pytest.warns(InertiaWarning, match="link 1"):
        repaired_link_3 = symdyn.io.robot_from_document(document, "<link 3 repaired>")
    rng = np.random.default_rng(6)
    q, dq, ddq = rng.uniform(-2, 2, (3, 20, 6))
    np.testing.assert_allclose(rnea(repaired_link_3, q, dq, ddq),
                               rnea(bundled("puma560"), q, dq, ddq), rtol=1e-13, atol=1e-11)
    assert np.abs(rnea(published, q, dq, ddq) - rnea(bundled("puma560"), q, dq, ddq)).max() > 1e-4


@pytest.mark.parametrize("tensor, words", [
    ([[1, 0.5, 0], [0.4, 1, 0], [0, 0, 1]], "not symmetric"),
    ([[1, 2, 0], [2, 1, 0], [0, 0, 1]], "positive semidefinite"),
    ([[-0.1, 0, 0], [0, 1, 0], [0, 0, 1]], "positive semidefinite"),
])
def test_unphysical_tensors_stay_errors(tensor, words):
    assert words in inertia_problem(sympy.Matrix(tensor))


def test_triangle_excess_is_judged_on_principal_moments():
    assert triangle_excess(sympy.Matrix(np.diag([1.0, 1.0, 2.0]))) is None      # a flat disc
    excess, principal = triangle_excess(sympy.Matrix(np.diag([0.1, 0.1, 0.5])))
    assert abs(excess - 0.3) < 1e-15 and principal == pytest.approx((0.1, 0.1, 0.5))
    assert triangle_excess(sympy.Matrix([[sympy.Symbol("a"), 0, 0], [0, 1, 0], [0, 0, 1]])) is None


def test_negative_mass_stays_an_error(tmp_path):
    document = yaml.safe_load(CORKE.read_text())
    document["links"][1]["mass"] = -1
    path = tmp_path / "negative.yaml"
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(RobotFileError, match="negative"), pytest.warns(InertiaWarning):
        symdyn.load_robot(path)


def test_quadrotor_follows_the_same_rule(tmp_path):
    document = yaml.safe_load(symdyn.io.bundled_robot_path("crazyflie_x").read_text())
    document = copy.deepcopy(document)
    document["inertia"] = {"xx": 1, "yy": 1, "zz": 5}
    path = tmp_path / "quad.yaml"
    path.write_text(yaml.safe_dump(document))
    _, caught = _load_with_warnings(path)
    assert len(caught) == 1 and "triangle" in str(caught[0].message)
    with pytest.raises(RobotFileError, match="triangle") as error:
        symdyn.load_robot(path, strict=True)
    assert error.value.key == "inertia"


# --- nearly semidefinite tensors: rounding in a file (issue 26, TIAGo's antennas) -------

TIAGO_ANTENNA = [[2.371e-08, 6.119e-08, 1.179e-08], [6.119e-08, 2.833e-08, 7.74e-09],
                 [1.179e-08, 7.74e-09, 3.849e-08]]          # tiago.urdf, base_antenna_left_link


def test_an_antenna_is_indefinite_by_rounding_only_against_the_body_it_joins():
    """Indefinite by 3.5e-8 kg m^2: 39 % of its own largest moment (an error on its own),
    3.5e-8 of a 1 kg m^2 body it is folded into (a warning)."""
    moments = np.linalg.eigvalsh(np.array(TIAGO_ANTENNA))
    assert moments.min() < -0.3 * moments.max()
    error, warning = judge_inertia(sympy.Matrix(TIAGO_ANTENNA))
    assert "positive semidefinite" in error and warning is None
    error, warning = judge_inertia(sympy.Matrix(TIAGO_ANTENNA), body_scale=1.0)
    assert error is None and "indefinite by 3.53e-08 kg m^2" in warning


def _urdf(tmp_path, antenna_tensor):
    values = dict(zip(("ixx", "ixy", "ixz", "iyy", "iyz", "izz"),
                      (antenna_tensor[0][0], antenna_tensor[0][1], antenna_tensor[0][2],
                       antenna_tensor[1][1], antenna_tensor[1][2], antenna_tensor[2][2])))
    inertia = " ".join(f'{key}="{value!r}"' for key, value in values.items())
    text = f"""<robot name="rover">
  <link name="base"><inertial><mass value="20"/>
    <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="antenna"><inertial><mass value="0.000001"/><inertia {inertia}/></inertial></link>
  <link name="arm"><inertial><mass value="2"/>
    <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="antenna_joint" type="fixed"><parent link="base"/><child link="antenna"/></joint>
  <joint name="arm_joint" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/></joint>
</robot>"""
    path = tmp_path / "rover.urdf"
    path.write_text(text)
    return path


def test_a_urdf_link_indefinite_by_rounding_loads_with_one_warning_naming_it(tmp_path):
    path = _urdf(tmp_path, TIAGO_ANTENNA)
    robot, caught = _load_with_warnings(path)
    assert robot.dof == 1 and len(caught) == 1
    message = str(caught[0].message)
    assert "'antenna'" in message and "3.53e-08 kg m^2" in message and "strict" in message
    with pytest.raises(RobotFileError, match="antenna.*refused: strict"):
        symdyn.load_robot(path, strict=True)
    result = CliRunner().invoke(main, ["derive", str(path), "--what", "g", "--strict"])
    assert result.exit_code == 2 and "antenna" in result.stderr


def test_a_clearly_negative_urdf_tensor_stays_an_error(tmp_path):
    path = _urdf(tmp_path, [[-0.5, 0, 0], [0, 1, 0], [0, 0, 1]])
    with pytest.raises(RobotFileError, match="'antenna'.*not positive semidefinite"):
        symdyn.load_robot(path)


def test_a_robot_file_tensor_indefinite_by_rounding_of_its_own_scale_warns(tmp_path):
    document = yaml.safe_load(symdyn.io.bundled_robot_path("scara").read_text())
    document["links"][1]["inertia"] = {"xx": -1e-9, "yy": 0.5, "zz": 0.6}
    path = tmp_path / "rounded.yaml"
    path.write_text(yaml.safe_dump(document))
    _, caught = _load_with_warnings(path)
    assert len(caught) == 1 and "indefinite by 1e-09" in str(caught[0].message)
    document["links"][1]["inertia"] = {"xx": -1e-3, "yy": 0.5, "zz": 0.6}
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(RobotFileError, match="not positive semidefinite"):
        symdyn.load_robot(path)


# --- identified sets marked as not physically consistent (issue 26, item 3) -------------

def test_an_identified_set_marked_inconsistent_loads_with_one_warning(tmp_path):
    document = yaml.safe_load(symdyn.io.bundled_robot_path("scara").read_text())
    document = {"name": "scara_identified",
                "identified": {"physically_consistent": False}, **{
                    k: v for k, v in document.items() if k != "name"}}
    document["links"][1]["inertia"] = {"xx": -0.01, "yy": 0.5, "zz": 0.6}
    document["links"][2]["mass"] = -0.2
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    robot, caught = _load_with_warnings(path)
    assert len(caught) == 1, [str(w.message) for w in caught]
    message = str(caught[0].message)
    assert "not physically consistent" in message and "link 2" in message
    assert "1 more" in message and float(robot.links[2].mass) == -0.2
    with pytest.raises(RobotFileError, match="link 2"):
        symdyn.load_robot(path, strict=True)
    document["identified"]["physically_consistent"] = True            # then the rules hold
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    with pytest.raises(RobotFileError, match="not positive semidefinite"):
        symdyn.load_robot(path)
    document["identified"]["physically_consistent"] = "no"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    with pytest.raises(RobotFileError, match="identified.physically_consistent"):
        symdyn.load_robot(path)
