"""Size and time of the LaTeX reports at default settings (issue 16's targets: Puma 560 at
most 8 pages, Panda 15, a random 6-DOF arm with products of inertia 20; ``symdyn latex``
for a 7-DOF arm in under 30 s).

    python benchmarks/latex.py [--seeds 1,2,3,4,5,6]

Pages are counted by ``pdfinfo`` (poppler-utils) on the document pdflatex makes; times
are wall clock on this machine, derivation and rendering apart (pdflatex not included).
"""
import argparse
import re
import subprocess
import tempfile
import time
from pathlib import Path

import symdyn
from symdyn.latex import compile_pdf, render_latex
from symdyn.model.random_robots import random_robot


def measure(name, robot, folder: Path) -> dict:
    start = time.perf_counter()
    eom = symdyn.derive(robot)
    derived = time.perf_counter()
    text = render_latex(eom)
    rendered = time.perf_counter()
    tex = folder / f"{name}.tex"
    tex.write_text(text)
    pdf = compile_pdf(tex)
    info = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True,
                          check=True).stdout
    pages = int(re.search(r"^Pages:\s+(\d+)", info, re.M).group(1))
    return {"robot": name, "dof": robot.dof, "derive_s": derived - start,
            "latex_s": rendered - derived, "pages": pages, "kilobytes": len(text) / 1000}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="6", help="random 6-DOF arms (comma-separated)")
    arguments = parser.parse_args()
    robots = [("puma560", symdyn.load_robot("puma560")),
              ("panda", symdyn.load_robot("panda"))]
    robots += [(f"random6-seed{seed}", random_robot(int(seed), 6))
               for seed in arguments.seeds.split(",")]
    with tempfile.TemporaryDirectory() as folder:
        rows = [measure(name, robot, Path(folder)) for name, robot in robots]
    print(f"{'robot':18} {'dof':>3} {'derive s':>9} {'latex s':>8} {'pages':>6} {'kB':>7}")
    for row in rows:
        print(f"{row['robot']:18} {row['dof']:>3} {row['derive_s']:9.1f} {row['latex_s']:8.1f} "
              f"{row['pages']:>6} {row['kilobytes']:7.0f}")


if __name__ == "__main__":
    main()
