"""The views in a real browser: Debian's headless Chromium driven by Playwright (the test
extra; ``.ci/run`` installs ``chromium``).  From the page itself: the number of links in the
scene graph, a slider moving the end effector to the pose fk gives (read back from the
scene graph, to 1e-12: the issue asks for 1e-6, it agrees to round-off), a screenshot that
is not blank, and no request leaving the machine.  One browser for the module; skipped,
with the reason, where it cannot be had."""
import io
import os
import shutil
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
import pytest
from click.testing import CliRunner

import symdyn
from symdyn.cli import main
from symdyn.view import scene_of, write_view

from view_helpers import example_robot_data, symbolic_fk as fk

CHROMIUM = [os.environ.get("SYMDYN_CHROMIUM", ""), "/usr/bin/chromium",
            "/usr/bin/chromium-browser"]
LOCAL_SCHEMES = {"file", "data", "blob", "about"}
PLAYWRIGHT = pytest.importorskip(
    "playwright.sync_api", reason="Playwright is not installed (pip install playwright; it "
    "drives the system's chromium, no browser download)")


@pytest.fixture(scope="module")
def browser():
    executable = next((c for c in CHROMIUM if c and shutil.which(c)), None)
    if executable is None:
        pytest.skip("no Chromium to drive (Debian: apt-get install chromium; or set "
                    "SYMDYN_CHROMIUM)")
    manager = PLAYWRIGHT.sync_playwright().start()
    try:
        instance = manager.chromium.launch(
            executable_path=executable, headless=True,
            args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"])
    except Exception as error:                 # noqa: BLE001 - any launch failure: skip
        manager.stop()
        pytest.skip(f"Chromium ({executable}) could not be started: {str(error)[:200]}")
    yield instance
    instance.close()
    manager.stop()


class Page:
    """A page opened from file:// with every request recorded and any non-local one
    aborted."""

    def __init__(self, browser, path):
        self.requests, self.errors = [], []
        self.context = browser.new_context(viewport={"width": 900, "height": 650})
        self.context.route("**/*", self._route)
        self.page = self.context.new_page()
        self.page.on("request", lambda request: self.requests.append(request.url))
        self.page.on("pageerror", lambda error: self.errors.append(str(error)))
        self.page.goto(Path(path).resolve().as_uri())
        self.page.wait_for_function("window.symdynView && window.symdynView.ready !== undefined",
                                    timeout=60_000)
        assert self.evaluate("symdynView.ready") is True, self.evaluate("symdynView.errors")

    def _route(self, route):
        if urlparse(route.request.url).scheme in LOCAL_SCHEMES:
            route.continue_()
        else:
            route.abort()

    def evaluate(self, script, argument=None):
        return self.page.evaluate(script, argument)

    def move_sliders(self, q):
        """Set each joint slider as a user would (its value, then an input event)."""
        self.evaluate("""q => q.forEach((v, i) => {
            const slider = document.getElementById('q' + i);
            slider.value = String(v);
            slider.dispatchEvent(new Event('input', {bubbles: true}));
        })""", [repr(float(v)) for v in q])

    def tool_pose(self) -> np.ndarray:
        """The tool frame's world matrix, read from the three.js scene graph."""
        elements = self.evaluate(
            "symdynView.scene.getObjectByName('tool').matrixWorld.elements.slice()")
        return np.array(elements, dtype=float).reshape(4, 4).T   # column-major

    def screenshot(self) -> np.ndarray:
        from PIL import Image
        image = Image.open(io.BytesIO(self.page.screenshot()))
        return np.asarray(image.convert("RGB"), dtype=float)

    def close(self):
        leaving = [url[:80] for url in self.requests if urlparse(url).scheme not in LOCAL_SCHEMES]
        self.context.close()
        assert not leaving, f"requests that left the machine: {leaving}"
        assert not self.errors, self.errors


def assert_not_blank(image):
    """A rendered picture: many colours, and not just the background."""
    pixels = image.reshape(-1, 3)
    assert pixels.std(axis=0).max() > 10
    assert len(np.unique(pixels[::7].round(-1), axis=0)) > 30
    background = np.array([0xf4, 0xf4, 0xf2], dtype=float)
    assert np.mean(np.abs(pixels - background).sum(axis=1) > 30) > 0.03


def fk_point(robot, q, k) -> np.ndarray:
    """The origin of joint frame J_k (body k) at q (numeric kinematics)."""
    from symdyn.numeric import joint_frames
    return joint_frames(robot).joint_poses(q)[k - 1][:3, 3]


def test_puma560_in_the_browser(browser, tmp_path):
    robot = symdyn.load_robot("puma560")
    path = write_view(scene_of(robot), tmp_path / "puma560.html")
    page = Page(browser, path)
    try:
        assert page.evaluate("symdynView.linkCount()") == robot.dof + 1
        names = page.evaluate("""(() => { const found = [];
            symdynView.scene.traverse(o => { if (o.userData.kind === 'link') found.push(o.name); });
            return found; })()""")
        assert names == [f"body:{k}" for k in range(robot.dof + 1)]
        np.testing.assert_allclose(page.tool_pose(), fk(robot, np.zeros(6)), atol=1e-12)
        before = page.screenshot()
        assert_not_blank(before)
        q = np.array([0.4, -0.7, 0.9, -1.1, 0.6, 2.0])
        page.move_sliders(q)
        np.testing.assert_allclose(page.evaluate("symdynView.coordinates()"), q, rtol=0,
                                   atol=0)
        np.testing.assert_allclose(page.tool_pose(), fk(robot, q), atol=1e-12)
        after = page.screenshot()
        assert np.abs(after - before).mean() > 0.5            # the robot moved on screen
        # names on hover: the pointer on the middle of link 2 shows what is under it
        middle = (fk_point(robot, q, 1) + fk_point(robot, q, 2)) / 2
        x, y = page.evaluate("p => symdynView.onScreen(p)", list(middle))
        page.page.mouse.move(x, y)
        page.page.wait_for_function("document.getElementById('tip').style.display === 'block'",
                                    timeout=10_000)
        assert "link" in page.evaluate("document.getElementById('tip').textContent")
        # toggles hide overlays: the DH frames are visible, then not
        visible = "symdynView.scene.getObjectByName('dh:dh3').visible"
        assert page.evaluate(visible)
        page.page.click("#toggle-dh")
        assert not page.evaluate(visible)
    finally:
        page.close()


def test_ur5_with_meshes_in_the_browser(browser, tmp_path):
    """example-robot-data's UR5: its seven COLLADA meshes embedded and loaded, tool0 where
    Pinocchio puts it after the sliders move."""
    import pinocchio
    urdf = example_robot_data() / "ur_description" / "urdf" / "ur5_robot.urdf"
    robot = symdyn.load_robot(str(urdf), tip="tool0")
    path = write_view(scene_of(robot), tmp_path / "ur5.html")
    page = Page(browser, path)
    try:
        assert page.evaluate("symdynView.errors") == []
        assert page.evaluate("symdynView.meshCount") == 7
        assert page.evaluate("symdynView.linkCount()") == robot.dof + 1
        triangles = page.evaluate("""(() => { let n = 0;
            symdynView.scene.traverse(o => { if (o.isMesh && o.geometry.index === null
                && o.geometry.attributes.position.count > 3000) n += 1; });
            return n; })()""")
        assert triangles >= 5                                  # real meshes, not solids
        q = np.array([0.4, -1.2, 1.5, -0.5, 1.2, 0.3])
        page.move_sliders(q)
        model = pinocchio.buildModelFromUrdf(str(urdf))
        data = model.createData()
        pinocchio.framesForwardKinematics(model, data, q)
        np.testing.assert_allclose(page.tool_pose(),
                                   data.oMf[model.getFrameId("tool0")].homogeneous, atol=1e-12)
        assert_not_blank(page.screenshot())
    finally:
        page.close()


def test_animation_in_the_browser(browser, tmp_path):
    """``simulate --animate``: a quadrotor's flight; at a timeline position the body is at
    the flight's position and ZYX attitude; play advances the timeline."""
    path = tmp_path / "flight.html"
    csv = tmp_path / "flight.csv"
    result = CliRunner().invoke(main, ["simulate", "crazyflie_x", "--t", "1.5", "--animate",
                                       str(path), "-o", str(csv)])
    assert result.exit_code == 0, result.output
    flight = np.genfromtxt(csv, delimiter=",", names=True)
    page = Page(browser, path)
    try:
        motion = page.evaluate("symdynView.data.motion")
        t = np.array(motion["t"])
        assert t[0] == 0 and t[-1] == pytest.approx(1.5) and 60 <= len(t) <= 100
        k = len(t) * 2 // 3
        page.evaluate("""k => { const line = document.getElementById('timeline');
            line.value = String(k); line.dispatchEvent(new Event('input')); }""", k)
        row = int(np.argmin(np.abs(flight["t"] - t[k])))
        assert flight["t"][row] == pytest.approx(t[k], abs=1e-12)
        x, y, z, phi, theta, psi = (flight[name][row] for name in
                                    ("x", "y", "z", "phi", "theta", "psi"))
        c, s = np.cos, np.sin
        rotation = (np.array([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
                    @ np.array([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
                    @ np.array([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]]))
        pose = page.tool_pose()
        np.testing.assert_allclose(pose[:3, :3], rotation, atol=1e-12)
        np.testing.assert_allclose(pose[:3, 3], [x, y, z], atol=1e-12)
        assert z > 0.3                                          # it climbed
        page.evaluate("document.getElementById('timeline').value = '0'; "
                      "document.getElementById('timeline').dispatchEvent(new Event('input'))")
        page.page.click("#play")
        page.page.wait_for_function("parseInt(document.getElementById('timeline').value) > 5",
                                    timeout=20_000)
        assert_not_blank(page.screenshot())
    finally:
        page.close()


def test_stl_and_obj_meshes_in_the_browser(browser, tmp_path):
    """A URDF with an STL (ASCII) and an OBJ mesh beside it: both parsed in the page, at the
    poses of their links."""
    (tmp_path / "meshes").mkdir()
    facets = [((0, 0, 0), (1, 0, 0), (0, 1, 0)), ((0, 0, 0), (0, 1, 0), (0, 0, 1)),
              ((0, 0, 0), (0, 0, 1), (1, 0, 0)), ((1, 0, 0), (0, 1, 0), (0, 0, 1))]
    stl = ["solid tetrahedron"]
    for facet in facets:
        stl += ["facet normal 0 0 0", "outer loop"]
        stl += [f"vertex {x} {y} {z}" for x, y, z in facet]
        stl += ["endloop", "endfacet"]
    (tmp_path / "meshes" / "tetrahedron.stl").write_text("\n".join(stl + ["endsolid"]) + "\n")
    (tmp_path / "meshes" / "plate.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n")
    urdf = tmp_path / "arm.urdf"
    urdf.write_text("""<robot name="meshes">
  <link name="base"><visual><geometry><mesh filename="meshes/tetrahedron.stl"
      scale="0.2 0.2 0.2"/></geometry></visual></link>
  <link name="arm"><visual><origin xyz="0 0 0.3"/><geometry>
      <mesh filename="package://arm/meshes/plate.obj" scale="0.3 0.1 1"/></geometry>
      <material name="red"><color rgba="0.8 0.1 0.1 1"/></material></visual></link>
  <joint name="lift" type="prismatic"><parent link="base"/><child link="arm"/>
      <origin xyz="0 0 0.5"/><axis xyz="0 0 1"/>
      <limit lower="0" upper="0.4" effort="10" velocity="1"/></joint>
</robot>""")
    robot = symdyn.load_robot(str(urdf))
    scene = scene_of(robot)                   # package 'arm' is nowhere above the URDF
    assert len(scene.missing) == 1 and "plate.obj" in scene.missing[0]
    scene = scene_of(robot, mesh_paths=[tmp_path])            # package://arm/X -> tmp_path/X
    assert not scene.missing
    page = Page(browser, write_view(scene, tmp_path / "meshes.html", [0.25]))
    try:
        assert page.evaluate("symdynView.errors") == []
        assert page.evaluate("symdynView.meshCount") == 2
        counts = page.evaluate("""(() => { const found = [];
            symdynView.scene.traverse(shape => { if (shape.name !== 'shape:mesh') return;
                let count = 0;
                shape.traverse(o => {
                    if (o.isMesh) count += o.geometry.attributes.position.count; });
                found.push(count); });
            return found.sort((a, b) => a - b); })()""")
        assert counts == [6, 12]                 # the OBJ's two triangles, the STL's four
        np.testing.assert_allclose(page.tool_pose()[:3, 3], [0, 0, 0.75], atol=1e-12)
    finally:
        page.close()
