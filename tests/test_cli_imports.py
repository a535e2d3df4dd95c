"""The command line stays thin at start-up (``symdyn.cli.common``'s docstring): importing
``symdyn.cli`` (what ``symdyn --help`` does) imports no library layer and none of SymPy,
numba, numpy, jinja2; ``symdyn emit`` imports the codegen but not what other commands
use (numba, the benchmarks, the simulation, the viewer).  Fresh interpreters; the
emission itself is replaced by a recorder (nothing is emitted)."""
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("sympy", "numba", "numpy", "jinja2", "scipy", "matplotlib")


def imported_after(code: str) -> dict:
    """``{"modules": [...]}`` of a fresh interpreter after ``code``."""
    script = code + "\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))\n"
    result = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True,
                            text=True, env=dict(os.environ, PYTHONPATH=str(ROOT)),
                            timeout=120)
    assert result.returncode == 0, result.stderr
    return set(json.loads(result.stdout.strip().splitlines()[-1]))


def test_the_command_line_imports_no_library():
    modules = imported_after("import symdyn.cli")
    assert not [name for name in HEAVY if name in modules]
    layers = {name.split(".")[1] for name in modules
              if name.startswith("symdyn.") and name.count(".") >= 1}
    assert layers <= {"cli", "errors", "files", "registry", "_version"}, layers


def test_emit_imports_what_it_uses_only(tmp_path):
    modules = imported_after(f"""
import symdyn.codegen.emission as emission
emission.emit = lambda equations, target, out_dir: []
from symdyn.cli import main
try:
    main(["emit", "planar2r", "--target", "c", "-o", {str(tmp_path)!r}])
except SystemExit as stop:
    assert stop.code in (0, None), stop.code
""")
    assert "symdyn.symbolic.derivation" in modules and "symdyn.codegen.emission" in modules
    unused = [name for name in ("numba", "symdyn.bench", "symdyn.sim", "symdyn.view",
                                "symdyn.checks", "symdyn.identification", "symdyn.latex")
              if name in modules]
    assert not unused
