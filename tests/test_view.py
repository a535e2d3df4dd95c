"""The 3-D view without a browser: the scene's chain against the symbolic forward
kinematics and Pinocchio, URDF visuals and meshes, the self-contained page, pictures and
animations, and the commands' errors (tests/test_view_browser.py opens the pages)."""
import base64
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import sympy
from click.testing import CliRunner

import symdyn
from symdyn.cli import main
from symdyn.errors import RobotFileError, SymdynError
from symdyn.symbolic.kinematics import frame_pose as symbolic_frame_pose
from symdyn.view import Motion, scene_of, write_animation, write_picture, write_view
from symdyn.view.page import scene_data
from symdyn.view.visuals import read_visuals, resolve_mesh

from view_helpers import example_robot_data, symbolic_fk

DATA = Path(__file__).parent / "data"
MANIPULATORS = ("puma560", "panda", "scara", "ur5", "ur5_urdf")


@pytest.mark.parametrize("name", MANIPULATORS)
def test_scene_tool_pose_is_fk(name):
    """The viewer's chain (the product the browser evaluates) gives the symbolic fk."""
    robot = symdyn.load_robot(name)
    scene = scene_of(robot)
    assert len(scene.bodies) == robot.dof + 1
    rng = np.random.default_rng(7)
    for q in rng.uniform(-2, 2, (3, robot.dof)):
        np.testing.assert_allclose(scene.tool_pose(q), symbolic_fk(robot, q), atol=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_scene_of_random_robots_with_base_and_tool(seed):
    """Random arms (both conventions, prismatic joints) on a tilted base with a tool
    offset: the chain gives the symbolic fk, and DH frame k the symbolic frame k."""
    from dataclasses import replace

    from symdyn.model.joints import Origin
    from symdyn.model.random_robots import random_robot
    from symdyn.symbolic.kinematics import chain_kinematics
    robot = replace(random_robot(seed, dof=4, convention=("standard", "modified")[seed % 2]),
                    base=Origin((0.1, -0.2, 0.3), (0.2, -0.1, 0.4)),
                    tool=Origin((0.0, 0.05, 0.12), (0.0, 0.3, 0.0)))
    scene = scene_of(robot)
    q = np.random.default_rng(seed).uniform(-1.5, 1.5, 4)
    np.testing.assert_allclose(scene.tool_pose(q), symbolic_fk(robot, q), atol=1e-12)
    frames = chain_kinematics(robot, [sympy.Float(v, 30) for v in q]).link_frames
    for marker in (m for m in scene.markers if m.group == "dh"):
        k = int(marker.name[2:])
        expected = np.array(frames[k].evalf(30).tolist(), dtype=float)
        if k == 0 and robot.base is not None:
            expected = np.array(robot.base.matrix.evalf(30).tolist(), dtype=float)
        np.testing.assert_allclose(scene.world_pose(marker.body, marker.pose, q), expected,
                                   atol=1e-12)


def test_named_frames_and_dh_frames_are_placed_by_the_kinematics():
    robot = symdyn.load_robot("ur5_urdf")
    scene = scene_of(robot)
    q = np.array([0.3, -1.1, 0.7, 0.2, -0.4, 1.3])
    named = [m for m in scene.markers if m.group == "named"]
    assert {m.name for m in named} == set(robot.frame_names)
    for marker in named:
        expected = symbolic_frame_pose(robot, [sympy.Float(v, 30) for v in q], marker.name)
        np.testing.assert_allclose(scene.world_pose(marker.body, marker.pose, q),
                                   np.array(expected.evalf(30).tolist(), dtype=float),
                                   atol=1e-12)
    puma = symdyn.load_robot("puma560")
    scene = scene_of(puma)
    dh = sorted((m for m in scene.markers if m.group == "dh"), key=lambda m: m.name)
    assert [m.name for m in dh] == [f"dh{k}" for k in range(7)]
    q = np.array([0.1, 0.2, -0.3, 0.4, 0.5, -0.6])
    last = next(m for m in dh if m.name == "dh6")
    # the puma has no tool transform: DH frame 6 is the fk frame
    np.testing.assert_allclose(scene.world_pose(last.body, last.pose, q), symbolic_fk(puma, q),
                               atol=1e-12)


def test_ur5_urdf_meshes_against_pinocchio():
    """example-robot-data's UR5: every visual is a mesh found next to the URDF (its
    package:// names resolved), and tool0 is where Pinocchio puts it."""
    import pinocchio
    robots = example_robot_data()
    urdf = robots / "ur_description" / "urdf" / "ur5_robot.urdf"
    robot = symdyn.load_robot(str(urdf), tip="tool0")
    scene = scene_of(robot)
    meshes = [s for s in scene.shapes if s.kind == "mesh"]
    assert len(meshes) == 7 and not scene.missing
    assert all(kind == "dae" for kind, _ in scene.meshes.values())
    model = pinocchio.buildModelFromUrdf(str(urdf))
    data = model.createData()
    q = np.array([0.4, -1.2, 1.5, -0.5, 1.2, 0.3])
    pinocchio.framesForwardKinematics(model, data, q)
    expected = data.oMf[model.getFrameId("tool0")].homogeneous
    np.testing.assert_allclose(scene.tool_pose(q), expected, atol=1e-12)
    # the visuals sit in the links' frames: shoulder_link's mesh moves with joint 1
    shoulder = next(s for s in meshes if s.label.startswith("shoulder_link"))
    np.testing.assert_allclose(scene.world_pose(shoulder.body, shoulder.pose, q),
                               data.oMf[model.getFrameId("shoulder_link")].homogeneous,
                               atol=1e-12)


def test_missing_meshes_fall_back_to_solids(tmp_path):
    """The vendored UR5 URDF has no meshes beside it: each is reported and its link drawn
    as a simple solid (a cylinder along the link)."""
    urdf = tmp_path / "ur5.urdf"
    shutil.copy(DATA / "urdf" / "ur5_robot.urdf", urdf)
    robot = symdyn.load_robot(str(urdf))
    scene = scene_of(robot)
    assert scene.missing and all("not found" in line for line in scene.missing)
    assert not any(s.kind == "mesh" for s in scene.shapes)
    assert {s.body for s in scene.shapes} == set(range(robot.dof + 1))


def test_mesh_path_and_relative_meshes(tmp_path):
    """package://PKG/... under --mesh-path (as PKG/... or ...), relative names beside the
    URDF; STL, OBJ embedded as they are."""
    (tmp_path / "share" / "arm" / "meshes").mkdir(parents=True)
    stl = tmp_path / "share" / "arm" / "meshes" / "link.stl"
    stl.write_bytes(b"solid x\nendsolid x\n")
    (tmp_path / "robot").mkdir()
    obj = tmp_path / "robot" / "tool.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert resolve_mesh("package://arm/meshes/link.stl", tmp_path / "robot",
                        [tmp_path / "share"]) == stl.resolve()
    assert resolve_mesh("package://arm/meshes/link.stl", tmp_path / "robot",
                        [tmp_path / "share" / "arm"]) == stl.resolve()
    assert resolve_mesh("package://arm/meshes/link.stl", tmp_path / "robot", []) is None
    urdf = tmp_path / "robot" / "arm.urdf"
    urdf.write_text("""<robot name="arm">
  <material name="blue"><color rgba="0 0 1 1"/></material>
  <link name="base"><visual><geometry><box size="0.1 0.2 0.3"/></geometry></visual></link>
  <link name="arm"><visual><origin xyz="0 0 0.5"/><geometry>
     <mesh filename="package://arm/meshes/link.stl" scale="0.001 0.001 0.001"/></geometry>
     <material name="blue"/></visual></link>
  <link name="hand"><visual><geometry><mesh filename="tool.obj"/></geometry></visual>
     <visual><geometry><mesh filename="gone.stl"/></geometry></visual></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
     <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="arm"/><child link="hand"/>
     <origin xyz="0 0 1"/><axis xyz="1 0 0"/></joint>
</robot>""")
    visuals, missing = read_visuals(urdf, [tmp_path / "share"])
    assert [v.shape for v in visuals] == ["box", "mesh", "mesh", "mesh"]
    assert visuals[1].mesh == stl.resolve() and visuals[1].size == (0.001,) * 3
    assert visuals[1].colour == (0, 0, 1, 1)
    assert visuals[2].mesh == obj.resolve()
    assert len(missing) == 1 and "gone.stl" in missing[0]
    robot = symdyn.load_robot(str(urdf))
    scene = scene_of(robot, mesh_paths=[tmp_path / "share"])
    assert sorted(kind for kind, _ in scene.meshes.values()) == ["obj", "stl"]
    assert scene.coordinates[0].lower == -1 and scene.coordinates[0].upper == 1
    data = scene_data(scene)
    embedded = {base64.b64decode(m["data"]) for m in data["meshes"].values()}
    assert stl.read_bytes() in embedded and obj.read_bytes() in embedded


def test_urdf_declarations_are_refused(tmp_path):
    urdf = tmp_path / "bomb.urdf"
    urdf.write_text('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaa">]>'
                    '<robot name="r"><link name="&a;"/></robot>')
    with pytest.raises(RobotFileError, match="DOCTYPE"):
        read_visuals(urdf)


def test_quadrotor_scene_moves_its_base():
    model = symdyn.load_robot("crazyflie_x")
    scene = scene_of(model)
    x, y, z, phi, theta, psi = 0.3, -0.2, 1.1, 0.2, -0.3, 0.9
    pose = scene.tool_pose([x, y, z, phi, theta, psi])
    c, s = np.cos, np.sin
    rz = np.array([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
    ry = np.array([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
    rx = np.array([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
    np.testing.assert_allclose(pose[:3, :3], rz @ ry @ rx, atol=1e-14)
    np.testing.assert_allclose(pose[:3, 3], [x, y, z], atol=1e-14)
    rotors = [s for s in scene.shapes if s.label.startswith("rotor")]
    assert len(rotors) == 4


def test_page_is_self_contained(tmp_path):
    """One file: three.js and the viewer inline (data: URLs behind an import map), no
    element that loads anything from elsewhere."""
    path = write_view(scene_of(symdyn.load_robot("puma560")), tmp_path / "view.html",
                      [0.1] * 6)
    text = Path(path).read_text()
    assert not re.search(r"<(script|link|img|iframe)[^>]*\b(src|href)=", text)
    imports = json.loads(re.search(r'<script type="importmap">(.*?)</script>', text).group(1))
    assert set(imports["imports"]) >= {"three", "three/addons/OrbitControls.js"}
    assert all(url.startswith("data:text/javascript;base64,")
               for url in imports["imports"].values())
    three = base64.b64decode(imports["imports"]["three"].split(",", 1)[1]).decode()
    assert "REVISION" in three
    assert (Path(symdyn.view.__file__).parent / "assets" / "LICENSE-three.txt").is_file()
    data = json.loads(re.search(r'id="symdyn-scene">(.*?)</script>', text, re.S).group(1))
    assert [c["value"] for c in data["coordinates"]] == [0.1] * 6


def test_names_cannot_break_out_of_the_page(tmp_path):
    """Link and joint names are data: a name with markup stays inside the scene's JSON."""
    hostile = "j</script><script>alert(1)</script><!--"
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(f"""<robot name="arm"><link name="a"/><link name="b"/>
  <joint name="{hostile.replace('<', '&lt;').replace('>', '&gt;')}" type="revolute">
  <parent link="a"/><child link="b"/><origin xyz="0 0 1"/><axis xyz="0 1 0"/></joint>
</robot>""")
    text = Path(write_view(scene_of(symdyn.load_robot(str(urdf))),
                           tmp_path / "arm.html")).read_text()
    assert "alert(1)</script>" not in text and "<!--" not in text.split("<body>")[1]
    data = json.loads(re.search(r'id="symdyn-scene">(.*?)</script>', text, re.S).group(1))
    assert data["coordinates"][0]["name"] == hostile


def test_show_returns_the_path_and_an_inline_view(tmp_path):
    path = symdyn.show("scara", [0.2, -0.3, 0.05], path=tmp_path / "scara.html")
    assert Path(path).is_file() and str(path).endswith("scara.html")
    assert path._repr_html_().startswith("<iframe srcdoc=")
    with pytest.raises(SymdynError, match="3 finite numbers"):
        symdyn.show("scara", [0.2], path=tmp_path / "bad.html")
    assert not (tmp_path / "bad.html").exists()
    # a loaded generated module stands for its (bundled) robot
    from types import SimpleNamespace
    module = SimpleNamespace(name="scara", param_names=(), n=3)
    assert Path(symdyn.show(module, path=tmp_path / "module.html")).is_file()
    # free parameters: given, or taken as 1 with a warning
    symdyn.show("planar2r", path=tmp_path / "planar.html", params={"l1": 0.5, "l2": 0.4})


def test_picture_and_gif(tmp_path):
    pytest.importorskip("matplotlib")
    from PIL import Image
    scene = scene_of(symdyn.load_robot("scara"))
    png = write_picture(scene, tmp_path / "scara.png", [0.3, -0.5, 0.05])
    image = np.asarray(Image.open(png).convert("L"), dtype=float)
    assert image.std() > 5                                    # not blank
    t = np.linspace(0, 1, 6)
    motion = Motion(t, np.column_stack([t, -t, 0.05 * t]))
    gif = write_animation(scene, motion, tmp_path / "motion.gif")
    with Image.open(gif) as movie:
        assert movie.n_frames == 6
    if shutil.which("ffmpeg"):
        mp4 = write_animation(scene, motion, tmp_path / "motion.mp4")
        assert Path(mp4).stat().st_size > 1000


def test_stl_meshes_in_pictures(tmp_path):
    """Binary and ASCII STL read alike; a picture of a URDF with STL meshes draws them."""
    pytest.importorskip("matplotlib")
    from symdyn.view.picture import stl_triangles
    triangles = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 0], [0, 0, 1], [1, 0, 0]]],
                         dtype=np.float32)
    binary = tmp_path / "binary.stl"
    binary.write_bytes(b"x" * 80 + np.uint32(2).tobytes() + b"".join(
        np.zeros(3, np.float32).tobytes() + t.tobytes() + b"\0\0" for t in triangles))
    ascii_stl = tmp_path / "ascii.stl"
    ascii_stl.write_text("solid s\n" + "".join(
        "facet normal 0 0 0\nouter loop\n" + "".join(f"vertex {x} {y} {z}\n" for x, y, z in t)
        + "endloop\nendfacet\n" for t in triangles) + "endsolid s\n")
    np.testing.assert_array_equal(stl_triangles(binary), triangles)
    np.testing.assert_array_equal(stl_triangles(ascii_stl), triangles)
    assert len(stl_triangles(binary, limit=1)) == 1
    urdf = tmp_path / "arm.urdf"
    urdf.write_text("""<robot name="arm"><link name="a"><visual><geometry>
      <mesh filename="binary.stl"/></geometry></visual></link><link name="b"/>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
      <origin xyz="0 0 1"/><axis xyz="0 1 0"/></joint></robot>""")
    scene = scene_of(symdyn.load_robot(str(urdf)))
    assert [s.kind for s in scene.shapes if s.body == 0] == ["mesh"]
    assert write_picture(scene, tmp_path / "arm.png", [0.3]).stat().st_size > 10_000


def test_show_command(tmp_path):
    runner = CliRunner()
    result = runner.invoke(main, ["show", "puma560", "--q", "0,0.5,-0.5,0,0.5,0", "-o",
                                  str(tmp_path / "puma.html")])
    assert result.exit_code == 0, result.output
    assert "7 bodies" in result.output and (tmp_path / "puma.html").is_file()
    result = runner.invoke(main, ["show", "scara", "-o", str(tmp_path / "scara.png")])
    assert result.exit_code == 0, result.output
    for arguments, message in (
            (["show", "puma560", "--q", "1,2"], "--q: expected 6"),
            (["show", "puma560", "-o", str(tmp_path / "x.txt")], "-o: expected an .html"),
            (["show", "puma560", "--mesh-path", str(tmp_path / "none")], "--mesh-path"),
            (["show", "nosuchrobot"], "unknown robot"),
            (["simulate", "scara", "--t", "0.01", "--animate", str(tmp_path / "m.avi")],
             "--animate: expected")):
        result = runner.invoke(main, arguments)
        assert result.exit_code == 2, (arguments, result.output)
        assert message in result.output and "Traceback" not in result.output


def test_simulate_animate_and_latex_figure(tmp_path):
    runner = CliRunner()
    page = tmp_path / "motion.html"
    result = runner.invoke(main, ["simulate", "scara", "--t", "0.2", "--tau", "1",
                                  "--animate", str(page)])
    assert result.exit_code == 0, result.output
    text = page.read_text()
    data = json.loads(re.search(r'id="symdyn-scene">(.*?)</script>', text, re.S).group(1))
    assert len(data["motion"]["t"]) == 13                     # 0.2 s at 60 samples a second
    assert data["motion"]["t"][-1] == pytest.approx(0.2)
    tex = tmp_path / "scara.tex"
    result = runner.invoke(main, ["latex", "scara", "-o", str(tex), "--what", "g",
                                  "--figure"])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "scara_figure.png").is_file()
    text = tex.read_text()
    assert r"\usepackage{graphicx}" in text and r"\includegraphics" in text
    assert "scara_figure.png" in text
    if shutil.which("pdflatex"):                   # the picture is found when compiling
        result = runner.invoke(main, ["latex", "scara", "-o", str(tex), "--what", "g",
                                      "--figure", "--pdf"])
        assert result.exit_code == 0, result.output
        assert tex.with_suffix(".pdf").stat().st_size > 20_000
