"""Pinocchio's C++ timings, from a tiny timer built against the PyPI wheel's headers.

The ``pin`` wheel ships Pinocchio's and Boost's headers and ``libpinocchio_default`` under
its ``cmeel.prefix``; Eigen's headers come from the ``cmeel-eigen`` wheel (both are in
the ``symdyn[bench]`` extra).  ``symdyn/bench/timers/pinocchio_timer.cpp`` (package data)
reads the model from a text file written here from the Pinocchio model that
:func:`symdyn.numeric.pinocchio_model.pinocchio_model` builds from the same joint frames as
the generated code.  The executable is cached by a hash of its source, compiler and flags
(about a minute to build on a 2-core machine, most of it the derivative algorithms'
templates; the first ``symdyn bench`` pays it once).
"""
from __future__ import annotations

import hashlib
import importlib.util
import logging
import os
import shutil
import subprocess
import tempfile
from contextlib import contextmanager
from pathlib import Path

from ..runtime.compiler import cache_root, compiler_identity
from .timer_build import TIMERS, timer_flags

log = logging.getLogger(__name__)

TIMER = TIMERS / "pinocchio_timer.cpp"
#: The trees' timer: the model from Pinocchio's own URDF parser, as its text archive.
TREE_TIMER = TIMER.with_name("pinocchio_tree_timer.cpp")
DEFINES = ("-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
           "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
           "-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION")
#: The C++ timer's own flags; the flags that decide the machine code are added to them:
#: :func:`symdyn.bench.timer_build.timer_flags`, the same as the generated code's C timer.
FLAGS = ("-DNDEBUG", "-std=c++17")


def cpp_flags() -> tuple:
    """Every flag the C++ timers are compiled with: the shared
    :func:`~symdyn.bench.timer_build.timer_flags` without those that target this CPU
    (``-march=native`` and its CPU key), then :data:`FLAGS`.  The algorithms themselves are
    the wheel's prebuilt ``libpinocchio_default``, built for the generic CPU, and Eigen's
    ABI (its alignment and aligned allocator) follows the vector instructions: a timer built
    with ``-march=native`` crashed freeing a vector the library had allocated
    (``pinocchio::neutral``), so the timer is built for the CPU the library is built for."""
    return tuple(flag for flag in timer_flags()
                 if not flag.startswith(("-march=", "-DSYMDYN_CPU="))) + FLAGS


def wheel_prefix() -> Path | None:
    """The ``cmeel.prefix`` folder of the installed ``pin`` wheel, or None."""
    spec = importlib.util.find_spec("pinocchio")
    if spec is None or spec.origin is None:
        return None
    for parent in Path(spec.origin).resolve().parents:
        if parent.name == "cmeel.prefix":
            return parent
    return None


def unavailable_reason() -> str | None:
    """Why the C++ timer cannot be built here, or None if it can."""
    prefix = wheel_prefix()
    if prefix is None:
        return "Pinocchio (pip package pin) is not installed"
    if not (prefix / "include" / "pinocchio" / "multibody.hpp").exists():
        return f"no Pinocchio headers under {prefix}"
    if not (prefix / "include" / "eigen3" / "Eigen").exists():
        return "no Eigen headers (pip install cmeel-eigen, part of symdyn[bench])"
    if not (prefix / "lib" / "libpinocchio_default.so").exists():
        return f"no libpinocchio_default.so under {prefix / 'lib'}"
    if shutil.which(os.environ.get("CXX", "c++")) is None:
        return "no C++ compiler (set CXX)"
    if not TIMER.exists():
        return f"{TIMER} is missing (reinstall symdyn)"
    return None


def model_text(model) -> str:
    """The timer's model file for a ``pinocchio.Model`` of revolute/prismatic z joints."""
    lines = [str(model.nv)]
    for joint in range(1, model.njoints):
        name = model.joints[joint].shortname()
        kind = "P" if name.endswith("PZ") else "R"
        if not name.endswith(("RZ", "PZ")):
            raise ValueError(f"joint {joint}: {name} is not a z revolute/prismatic joint")
        placement = model.jointPlacements[joint]
        inertia = model.inertias[joint]
        numbers = [*placement.rotation.ravel(), *placement.translation, inertia.mass,
                   *inertia.lever, *inertia.inertia.ravel()]
        lines.append(f"{kind} {model.parents[joint]} "
                     + " ".join(repr(float(x)) for x in numbers))
    lines.append(" ".join(repr(float(x)) for x in model.armature))
    lines.append(" ".join(repr(float(x)) for x in model.gravity.linear))
    return "\n".join(lines) + "\n"


def build_timer(source: Path = TIMER, libraries=("pinocchio_default",)) -> Path:
    """Compile (or find in the cache) a timer executable from ``source`` (default the
    manipulator timer; :data:`TREE_TIMER` for trees), linked with ``libraries`` of the
    wheel."""
    prefix = wheel_prefix()
    compiler = shutil.which(os.environ.get("CXX", "c++"))
    include = [f"-I{TIMERS}", f"-I{prefix / 'include'}", f"-I{prefix / 'include' / 'eigen3'}"]
    link = [f"-L{prefix / 'lib'}", *(f"-l{library}" for library in libraries),
            f"-Wl,-rpath,{prefix / 'lib'}"]
    digest = hashlib.sha256(source.read_bytes())
    digest.update((TIMERS / "timing.h").read_bytes())
    digest.update(compiler_identity(compiler).encode())
    digest.update(" ".join([*cpp_flags(), *DEFINES, *include, *link]).encode())
    folder = cache_root() / "pinocchio" / digest.hexdigest()[:24]
    executable = folder / source.stem
    if executable.exists():
        return executable
    folder.mkdir(parents=True, exist_ok=True)
    with _locked(folder / ".lock"):            # one build: another process waits, then finds it
        if not executable.exists():
            _compile(compiler, include, link, folder, executable, source)
    return executable


@contextmanager
def _locked(path: Path):
    """An exclusive lock on ``path`` (``flock``; none where ``fcntl`` is missing): two
    processes that need the timer at once (``symdyn bench`` twice, the test suite's
    workers) build it once."""
    try:
        import fcntl
    except ImportError:                             # not POSIX: two builds, one wins
        yield
        return
    with open(path, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _compile(compiler: str, include: list, link: list, folder: Path, executable: Path,
             source: Path):
    """Compile the timer into a temporary file of ``folder``, renamed to ``executable``."""
    handle, temporary = tempfile.mkstemp(dir=folder, prefix=f".{source.stem}-")
    os.close(handle)
    command = [compiler, *cpp_flags(), *DEFINES, "-Wno-deprecated-declarations", *include,
               str(source), *link, "-o", temporary]
    log.info("building the Pinocchio C++ timer: %s", " ".join(command))
    result = subprocess.run(command, capture_output=True, text=True, timeout=1800)
    if result.returncode != 0:
        os.unlink(temporary)
        raise RuntimeError("building the Pinocchio C++ timer failed:\n" + result.stderr)
    os.replace(temporary, executable)


def time_pinocchio_cpp(model, iterations: int) -> dict:
    """Seconds per call of rnea, crba, computeCoriolisMatrix, computeGeneralizedGravity,
    aba, computeRNEADerivatives and computeABADerivatives from C++, keyed ``tau``, ``M``,
    ``C``, ``g``, ``fd``, ``dtau``, ``dfd``."""
    executable = build_timer()
    with tempfile.TemporaryDirectory(prefix="symdyn-pinocchio-") as work:
        path = Path(work) / "model.txt"
        path.write_text(model_text(model))
        best = {}
        for _ in range(3):                  # separate processes: the best of three runs
            output = subprocess.run([str(executable), str(path), str(iterations)],
                                    check=True, capture_output=True, text=True,
                                    timeout=600).stdout
            for line in output.splitlines():
                name, value = line.split()[0], float(line.split()[1]) * 1e-9
                best[name] = min(best.get(name, value), value)
    return best
