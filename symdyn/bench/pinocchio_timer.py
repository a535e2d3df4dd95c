"""Pinocchio's C++ timings, from a tiny timer built against the PyPI wheel's headers.

The ``pin`` wheel ships Pinocchio's and Boost's headers and ``libpinocchio_default`` under
its ``cmeel.prefix``; Eigen's headers come from the ``cmeel-eigen`` wheel (both are in
the ``symdyn[bench]`` extra).  One timer serves manipulators and trees (a chain is a tree):
``symdyn/bench/timers/pinocchio_tree_timer.cpp`` (package data) reads the model from a text
file written here (:func:`model_text`) from a Pinocchio model: the one
:func:`symdyn.numeric.pinocchio_model.pinocchio_model` builds from the same joint frames as
the generated code, or the one Pinocchio's URDF parser builds (:mod:`.tree`).  The
executable is cached by a hash of its source, compiler and flags (two to three minutes of
CPU to build, whatever the optimisation level: the headers alone take 6 to 10 CPU s
(``-fsyntax-only``), the rest is the front end instantiating the templates the timer calls
(``-fsyntax-only`` of the whole file: 179 CPU s); the first ``symdyn bench`` pays it once,
and the full build serves both benches).  Where no contact set is timed, a smaller build
without the contact algorithms does (:func:`build_timer`).  ``SYMDYN_PINOCCHIO_INSTANTIATIONS
=wheel`` builds a timer that runs the wheel's compiled instantiations of every algorithm
(:func:`instantiation_defines`): a build of some 50 CPU s instead of 130 (the test suite's).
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

import numpy as np

from ..errors import SymdynError
from ..runtime.compiler import cache_root, compiler_identity, run_compiler
from ..runtime.flags import at_level, optimisation_level, targets_this_cpu
from .timer_build import TIMERS, timer_flags

log = logging.getLogger(__name__)

#: The one C++ timer, of trees and manipulators.
TIMER = TIMERS / "pinocchio_tree_timer.cpp"
#: The wheel's libraries the timer links with.
LIBRARIES = ("pinocchio_default", "boost_serialization")
#: The frame types of the timer's model file, by their number there.
FRAME_TYPES = ("OP_FRAME", "JOINT", "FIXED_JOINT", "BODY", "SENSOR")
#: What a manipulator's bench times, keyed as the timer prints them: rnea, crba,
#: computeCoriolisMatrix, computeGeneralizedGravity, aba, computeRNEADerivatives,
#: computeABADerivatives.
MANIPULATOR_KEYS = ("tau", "M", "C", "g", "fd", "dtau", "dfd")
DEFINES = ("-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
           "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
           "-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION")
#: The define that leaves the contact algorithms out of the timer (``build_timer(contacts=
#: False)``): the build without them is the smaller one (see :func:`build_timer`).
WITHOUT_CONTACTS = "-DSYMDYN_TIMER_WITHOUT_CONTACTS"
#: The timer's options that time a contact set (they need the full build).
CONTACT_OPTIONS = ("--contact", "--impulse", "--contact-derivatives")
#: The C++ timer's own flags; the flags that decide the machine code are added to them:
#: :func:`symdyn.bench.timer_build.timer_flags`, the same as the generated code's C timer.
FLAGS = ("-DNDEBUG", "-std=c++17")
#: The environment variable that chooses whose instantiations of Pinocchio's templates
#: the timer runs: ``timer`` (the default) or ``wheel`` (:func:`instantiation_defines`).
INSTANTIATIONS_VARIABLE = "SYMDYN_PINOCCHIO_INSTANTIATIONS"
#: The define of ``SYMDYN_PINOCCHIO_INSTANTIATIONS=wheel``: the timer calls the algorithms on
#: ``Eigen::Ref`` views of the state, the argument types of the wheel's explicit
#: instantiations (the header of ``timers/pinocchio_tree_timer.cpp``).
WHEEL_INSTANTIATIONS = "-DSYMDYN_TIMER_WHEEL_INSTANTIATIONS"
#: The environment variable that sets the C++ timer's optimisation level instead of the
#: shared flags' ``-O3`` (one of ``symdyn.runtime.flags.LEVELS``; unset: ``-O3``).  The test
#: suite, which asserts no times, takes ``-O1`` (tests/conftest.py): with the wheel's
#: instantiations the algorithms timed are the wheel's compiled code whatever the level,
#: and the build takes some 29 CPU s instead of 39 (-O0: 34).  The level is in the cache key.
LEVEL_VARIABLE = "SYMDYN_PINOCCHIO_LEVEL"
#: Seconds one compiler run of the timer's build may take (minutes of CPU on a busy
#: machine); past it the compiler is ended with its process group
#: (:func:`symdyn.runtime.compiler.run_compiler`).
BUILD_TIMEOUT = 1800.0


def instantiation_defines() -> tuple:
    """The defines of ``$SYMDYN_PINOCCHIO_INSTANTIATIONS``: none for ``timer`` (or unset),
    :data:`WHEEL_INSTANTIATIONS` for ``wheel``; one SymdynError naming the variable for
    another value.

    With plain ``VectorXd`` arguments (``timer``), the header templates of crba and aba
    (and of getFrameClassicalAcceleration, the contact algorithms) are instantiated and
    compiled in the timer (with :func:`cpp_flags`: ``nm`` of the build has no crba or aba
    symbol of the wheel), while rnea, nonLinearEffects, computeGeneralizedGravity,
    computeCoriolisMatrix, computeRNEADerivatives, computeABADerivatives,
    forwardKinematics, computeJointJacobians, the centre of mass and the centroidal map
    run the wheel's compiled instantiations whatever the variable (their public functions
    forward to explicitly instantiated ones of ``Eigen::Ref`` arguments).  With ``wheel``,
    every algorithm the wheel instantiates runs the wheel's code, and the build (without
    contacts) takes some 52 CPU s instead of 134 (measured one at a time, ``-O3``, on 2
    shared cores); the wheel's crba timed 6-15 % slower than the timer's own on scara, the
    Panda and Solo12 (the other algorithms within noise), so ``symdyn bench`` keeps
    ``timer`` unless told, and the test suite, which asserts no times, takes ``wheel``."""
    value = os.environ.get(INSTANTIATIONS_VARIABLE, "").strip()
    if value in ("", "timer"):
        return ()
    if value == "wheel":
        return (WHEEL_INSTANTIATIONS,)
    raise SymdynError(f"{INSTANTIATIONS_VARIABLE}={value!r}: expected timer (the default: "
                      "the timer instantiates what its calls need) or wheel (the wheel's "
                      "compiled instantiations)")


def cpp_flags() -> tuple:
    """Every flag the C++ timers are compiled with: the shared
    :func:`~symdyn.bench.timer_build.timer_flags` without those that target this CPU
    (:func:`~symdyn.runtime.flags.targets_this_cpu`: ``-march=native``, its CPU key and the
    ``-mno-fma`` and ``-mno-fma4`` that go with it), at the level
    of :data:`LEVEL_VARIABLE` where it is set, then
    :data:`FLAGS`, then
    :func:`instantiation_defines` (printed with the flags in the bench's report).  Most of
    the algorithms are the wheel's prebuilt ``libpinocchio_default`` (all of them with
    ``wheel``, :func:`instantiation_defines`), built for the generic CPU, and Eigen's
    ABI (its alignment and aligned allocator) follows the vector instructions: a timer built
    with ``-march=native`` crashed freeing a vector the library had allocated
    (``pinocchio::neutral``), so the timer is built for the CPU the library is built for."""
    shared = at_level(timer_flags(), optimisation_level(LEVEL_VARIABLE))
    return (tuple(flag for flag in shared if not targets_this_cpu(flag)) + FLAGS
            + instantiation_defines())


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


def refuse_jointless(model, source) -> None:
    """One SymdynError naming ``source`` where ``model`` (a ``pinocchio.Model``) has no
    joints (nq = nv = 0): nothing to time, and the C++ timer would crash on it."""
    if model.nv == 0:
        raise SymdynError(f"{source}: Pinocchio's model has no joints (nq = nv = 0): nothing "
                          "to time (every joint of the URDF is fixed; --floating gives it a "
                          "free-flying base)")


def model_text(model) -> str:
    """The timer's model file of a ``pinocchio.Model`` (its format in the header of
    ``timers/pinocchio_tree_timer.cpp``): each joint's type, parent, placement and
    inertia, each frame, the armature, gravity; a model without joints is refused
    (:func:`refuse_jointless`)."""
    refuse_jointless(model, model.name or "the model")
    def numbers(values):
        return " ".join(repr(float(x)) for x in values)

    def placement(se3):
        return numbers([*se3.rotation.ravel(), *se3.translation])

    lines = [str(model.njoints - 1)]
    for joint in range(1, model.njoints):
        kind = model.joints[joint].shortname()
        inertia = model.inertias[joint]
        line = (f"{kind} {model.parents[joint]} {placement(model.jointPlacements[joint])} "
                f"{numbers([inertia.mass, *inertia.lever, *inertia.inertia.ravel()])}")
        if "Unaligned" in kind:
            line += " " + numbers(model.joints[joint].extract().axis)
        lines.append(line)
    frames = list(model.frames)[1:]                       # the universe is the timer's own
    lines.append(str(len(frames)))
    for frame in frames:
        if not frame.name or any(c.isspace() for c in frame.name):
            raise SymdynError(f"Pinocchio's frame {frame.name!r} has no name the timer reads")
        lines.append(f"{frame.name} {FRAME_TYPES.index(str(frame.type))} "
                     f"{frame.parentJoint} {frame.parentFrame} {placement(frame.placement)}")
    lines.append(numbers(model.armature))
    lines.append(numbers(model.gravity.linear))
    return "\n".join(lines) + "\n"


def state_pattern(model) -> tuple:
    """The timed state (the C++ timer computes the same one): ``q = integrate(neutral,
    0.1 (i mod 7 + 1))``, ``v_i = 0.2 - 0.05 (i mod 9)``, ``a_i = 0.3``, ``tau_i = 0.3``."""
    import pinocchio
    index = np.arange(model.nv)
    step = 0.1 * (index % 7 + 1)
    q = pinocchio.integrate(model, pinocchio.neutral(model), step)
    v = 0.2 - 0.05 * (index % 9)
    return np.asarray(q), v, np.full(model.nv, 0.3), np.full(model.nv, 0.3)


def rnea_check(model) -> float:
    """Pinocchio's ``rnea`` at the timed state, summed: what the C++ timer prints as
    ``check`` on the model it read."""
    import pinocchio
    q, v, a, _ = state_pattern(model)
    return float(np.sum(pinocchio.rnea(model, model.createData(), q, v, a)))


def checked(timings: dict, model) -> None:
    """Raise if the C++ timer's ``check`` (rnea on the model it read; popped from
    ``timings``, where it was read as ns) is not Pinocchio's own from Python to 1e-12
    relative: the model crossed over whole."""
    theirs = timings.pop("check", None)
    if theirs is None:
        return
    theirs *= 1e9                          # the timings are read as ns
    ours = rnea_check(model)
    if abs(theirs - ours) > 1e-12 * max(1.0, abs(ours)):
        raise SymdynError(f"the C++ timer's model differs from Pinocchio's: rnea sums "
                          f"{theirs!r} and {ours!r}")


def build_timer(contacts: bool = True) -> Path:
    """Compile (or find in the cache) the timer executable of :data:`TIMER`, linked with
    the wheel's :data:`LIBRARIES`.

    With ``contacts`` false (no contact set is to be timed: the manipulators' bench, a
    tree without contact sets), the full build is used where the cache has it, else the
    timer is built without the contact algorithms (:data:`WITHOUT_CONTACTS`), which
    instantiates fewer of Pinocchio's templates: some 90 CPU s less than the full build
    (test_benchmark.py on a cold cache, side by side: 280 and 189 CPU s).

    The cache entry is keyed by the timer's source and ``timing.h``, the compiler, the
    flags, the defines and the wheel's include and library paths, not by the folder the
    source lies in, so every checkout (clone, worktree) of the same source finds one
    build.
    """
    full = _timer_executable(())
    if contacts or full.exists():
        return _built(full, ())
    return _built(_timer_executable((WITHOUT_CONTACTS,)), (WITHOUT_CONTACTS,))


def _timer_command(defines: tuple) -> tuple:
    """(compiler, include, link, key): the build's compiler, its ``-I`` and link flags,
    and the text its cache key hashes besides the sources (no path of the checkout)."""
    prefix = wheel_prefix()
    compiler = shutil.which(os.environ.get("CXX", "c++"))
    wheel = [f"-I{prefix / 'include'}", f"-I{prefix / 'include' / 'eigen3'}"]
    link = [f"-L{prefix / 'lib'}", *(f"-l{library}" for library in LIBRARIES),
            f"-Wl,-rpath,{prefix / 'lib'}"]
    key = " ".join([*cpp_flags(), *DEFINES, *defines, *wheel, *link])
    return compiler, [f"-I{TIMERS}", *wheel], link, key


def _timer_executable(defines: tuple) -> Path:
    """Where the cache keeps the timer built with the extra ``defines``."""
    compiler, _, _, key = _timer_command(defines)
    digest = hashlib.sha256(TIMER.read_bytes())
    digest.update((TIMERS / "timing.h").read_bytes())
    digest.update(compiler_identity(compiler).encode())
    digest.update(key.encode())
    return cache_root() / "pinocchio" / digest.hexdigest()[:24] / TIMER.stem


def _built(executable: Path, defines: tuple) -> Path:
    """``executable``, compiled with the extra ``defines`` unless it exists; under a lock,
    so that another process waits for this build instead of making its own."""
    if executable.exists():
        return executable
    folder = executable.parent
    folder.mkdir(parents=True, exist_ok=True)
    with _locked(folder / ".lock"):            # one build: another process waits, then finds it
        if not executable.exists():
            compiler, include, link, _ = _timer_command(defines)
            _compile(compiler, [*defines, *include], link, folder, executable, TIMER)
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
    try:
        status, output = run_compiler(command, BUILD_TIMEOUT)
    except BaseException:
        os.unlink(temporary)
        raise
    if status != 0:
        os.unlink(temporary)
        raise RuntimeError("building the Pinocchio C++ timer failed:\n" + output)
    os.replace(temporary, executable)


def time_pinocchio_cpp(model, iterations: int) -> dict:
    """Seconds per call of rnea, crba, computeCoriolisMatrix, computeGeneralizedGravity,
    aba, computeRNEADerivatives and computeABADerivatives from C++ on a fixed-base
    ``model``, keyed ``tau``, ``M``, ``C``, ``g``, ``fd``, ``dtau``, ``dfd``
    (:data:`MANIPULATOR_KEYS`); best of three processes."""
    executable = build_timer(contacts=False)
    only = [word for key in MANIPULATOR_KEYS for word in ("--only", key)]
    with tempfile.TemporaryDirectory(prefix="symdyn-pinocchio-") as work:
        path = Path(work) / "model.txt"
        path.write_text(model_text(model))
        best = {}
        for _ in range(3):                  # separate processes: the best of three runs
            output = subprocess.run([str(executable), str(path), str(iterations), "0",
                                     *only], check=True, capture_output=True, text=True,
                                    timeout=600).stdout
            for line in output.splitlines():
                name, value = line.split()[0], float(line.split()[1]) * 1e-9
                best[name] = min(best.get(name, value), value)
    checked(best, model)
    return best
