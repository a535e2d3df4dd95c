"""A non-editable install (wheel) ships the templates and robots, and can emit and load."""
import os
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_wheel_install_can_emit_and_load(tmp_path):
    wheels = tmp_path / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps",
                    "-q", "-w", str(wheels), str(ROOT)], check=True, capture_output=True,
                   timeout=600)
    [wheel] = list(wheels.glob("symdyn-*.whl"))
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target",
                    str(target), str(wheel)], check=True, capture_output=True, timeout=600)
    script = textwrap.dedent("""
        import numpy as np, symdyn, sys
        assert symdyn.__file__.startswith(sys.argv[1]), symdyn.__file__
        robot = symdyn.load_robot("scara")
        symdyn.emit(symdyn.derive(robot), "all", "out")
        q = np.array([0.1, -0.2, 0.05])
        reference = symdyn.rnea(robot, q, q, q)
        for backend in ("c", "numba"):
            dynamics = symdyn.runtime.load("out/scara", backend=backend)
            assert np.allclose(dynamics.tau(q, q, q), reference, rtol=1e-12, atol=1e-12)
            # the compiled extension, built from the wheel's own source
            assert type(dynamics.tau).__name__ == "builtin_function_or_method", backend
            assert type(dynamics.dtau).__name__ == "builtin_function_or_method", backend
        from symdyn.runtime.extension import NATIVE_SOURCE
        assert str(NATIVE_SOURCE).startswith(sys.argv[1]), NATIVE_SOURCE
        dynamics = symdyn.runtime.load("scara", backend="c")   # by name, via the cache
        assert np.allclose(dynamics.tau(q, q, q), reference, rtol=1e-12, atol=1e-12)
        from symdyn.codegen.templates import templates_folder
        assert str(templates_folder()).startswith(sys.argv[1]), templates_folder()
        from symdyn.bench.manipulator import _c_from_c
        from symdyn.bench.pinocchio_timer import TIMER
        assert TIMER.is_file() and str(TIMER).startswith(sys.argv[1]), TIMER
        from pathlib import Path
        timings = _c_from_c(Path("out/scara"), "scara", 3, False, 100)
        assert set(timings) >= {"tau", "M", "fd"}, timings
        print("ok")
    """)
    work = tmp_path / "work"
    work.mkdir()
    environment = dict(os.environ, PYTHONPATH=str(target),
                       SYMDYN_CACHE_DIR=str(tmp_path / "cache"))
    result = subprocess.run([sys.executable, "-c", script, str(target)], cwd=work,
                            capture_output=True, text=True, env=environment, timeout=600)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().endswith("ok")
    result = subprocess.run([sys.executable, "-m", "symdyn.cli", "robots"], cwd=work,
                            capture_output=True, text=True, env=environment, timeout=120)
    assert "puma560" in result.stdout


def test_pyproject_lists_every_package():
    """Every folder of the package (and templates/) is listed in pyproject's packages."""
    import tomllib
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
                 ["packages"])
    folders = {"symdyn." + ".".join(p.relative_to(ROOT / "symdyn").parts)
               for p in (ROOT / "symdyn").rglob("*") if p.is_dir() and p.name != "__pycache__"}
    folders |= {"symdyn.templates." + p.name for p in (ROOT / "templates").iterdir()
                if p.is_dir() and p.name != "__pycache__"}
    folders |= {"symdyn", "symdyn.templates"}
    assert listed == folders
