"""How closely the browser's scene graph follows the kinematics: the tool frame's world
matrix read back from the page (three.js, headless Chromium) against the symbolic fk, over
random joint positions, and the time a page takes to be ready.

    python benchmarks/view_in_browser.py [puma560 ur5_urdf ...] [--chromium /usr/bin/chromium]

Needs Playwright (the test extra) and a Chromium; downloads nothing.
"""
import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from playwright.sync_api import sync_playwright

import symdyn
from symdyn.view import scene_of, write_view

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from view_helpers import symbolic_fk  # noqa: E402

if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("robots", nargs="*", default=["puma560", "ur5_urdf", "panda", "scara"])
    parser.add_argument("--chromium", default="/usr/bin/chromium")
    parser.add_argument("--states", type=int, default=20)
    options = parser.parse_args()
    with sync_playwright() as playwright, tempfile.TemporaryDirectory() as folder:
        browser = playwright.chromium.launch(
            executable_path=options.chromium,
            args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"])
        for name in options.robots:
            robot = symdyn.load_robot(name)
            path = write_view(scene_of(robot), Path(folder) / f"{robot.name}.html")
            page = browser.new_page()
            start = time.perf_counter()
            page.goto(Path(path).as_uri())
            page.wait_for_function("window.symdynView && symdynView.ready === true")
            ready = time.perf_counter() - start
            worst = 0.0
            for q in np.random.default_rng(1).uniform(-2, 2, (options.states, robot.dof)):
                page.evaluate("q => symdynView.setCoordinates(q)", [float(v) for v in q])
                elements = page.evaluate(
                    "symdynView.scene.getObjectByName('tool').matrixWorld.elements.slice()")
                pose = np.array(elements).reshape(4, 4).T
                worst = max(worst, float(np.abs(pose - symbolic_fk(robot, q)).max()))
            print(f"{name:10s} page of {Path(path).stat().st_size / 1e6:.1f} MB ready in "
                  f"{ready:.2f} s; max |scene graph - symbolic fk| over {options.states} "
                  f"random q: {worst:.2e}")
            page.close()
        browser.close()
