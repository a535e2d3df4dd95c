"""The flags the runtime compiles generated C with, and the CPU they target.

``-march=native`` lets the compiler use the widest vectors of this CPU for the blocked
entry points; the library is then only good for this CPU, so the CPU's identity joins the
flags (``-DSYMDYN_CPU=<hash>``, a define that changes nothing in the code) and with them
the cache key: a cache shared by different machines holds one library per CPU.  The other
flags preserve every value: ``-fno-math-errno`` (sqrt need not set errno),
``-fno-trapping-math`` (no floating-point traps are relied on) and ``-ffp-contract=off``
(no fused multiply-adds, so results do not depend on the CPU either).  With
``-march=native`` on x86 also ``-mno-fma``: gcc 12's SLP vectoriser turns interleaved
``a*b - c`` / ``a*b + c`` pairs into one ``vfmaddsub`` despite ``-ffp-contract=off``, so
that an entry's rounding depended on the code around it (a function split into pieces
differed from the whole by an ulp); without FMA instructions it cannot.

On a CPU with AVX-512 the FMA instructions are also part of AVX-512F, which ``-mno-fma``
leaves on (the URDF UR5's derivatives unit had one ``vfmaddsub132pd``), and leaving
AVX-512 out (``-mno-avx512f``) costs the blocked kernels, which run on 512-bit vectors, up
to 1.6x (the UR5's fd batch 28.7 -> 45.1 ns per state; 256-bit vectors alone cost as much,
26.5 -> 42.8).  So there each unit built with the default flags gets
what keeps the pairs out of its kind of code (:func:`unit_flags`,
:func:`avx512_unit_flags`): a straight-line unit ``-mno-avx512vl
-mprefer-vector-width=256`` (its basic-block vectoriser then packs 256-bit AVX2 vectors,
which have no FMA once ``-mno-fma`` removes FMA3; scalar code keeps AVX-512's 32
registers; turning that vectoriser off instead cost Solo12's dtau 1.76 -> 2.0-2.8 us), a
vectorised unit ``-fno-tree-slp-vectorize`` (no basic-block vectoriser; its loops are still
vectorised on 512-bit vectors, and the vectoriser's SLP inside them could still pair a
difference and a sum of adjacent stores, which the blocked kernels do not have: they store
each entry's lanes contiguously, so a vector never mixes the two; tests/test_extension.py
compiles generated units of both kinds and finds no FMA).  Flags the caller gives are used
as they are.
"""
from __future__ import annotations

import hashlib
import logging
import os
import platform
import subprocess
import tempfile
from functools import lru_cache
from pathlib import Path

from ..errors import SymdynError
from .compiler import DEFAULT_FLAGS, find_compiler

log = logging.getLogger(__name__)

VECTOR_FLAGS = ("-fno-math-errno", "-fno-trapping-math", "-ffp-contract=off")
#: The optimisation level of the translation units of straight-line single-state code
#: (those the manifest does not mark ``vectorised``) under the default flags: -O3 adds
#: compile time there and no speed (measured for issue 27: the same ns per call within noise,
#: 7 to 13 % less compile time than -O3).
STRAIGHT_LINE_LEVEL = "-O2"
#: gcc analyses a loop for vectorisation only if it has at most
#: ``loop-max-datarefs-for-datadeps`` memory references (default 1000); a blocked kernel
#: is one loop over the lanes with a reference per input entry read and per output
#: stored, so a large function's kernel (Solo12's contact derivatives: 1 323 stores) ran
#: lane by lane, scalar, slower per state than the single-state call (issue 23).  The
#: vectorised units get this limit raised (:func:`loop_flags`, where the compiler takes it).
LOOP_DATAREFS = "--param=loop-max-datarefs-for-datadeps=1000000"


@lru_cache(maxsize=1)
def cpu_identity() -> str:
    """A short hash of this CPU's model and feature flags (``/proc/cpuinfo`` on Linux)."""
    text = platform.machine() + platform.processor()
    try:
        wanted = ("model name", "flags", "Features", "CPU implementer", "CPU part")
        seen = {}
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key = line.split(":", 1)[0].strip()
            if key in wanted and key not in seen:
                seen[key] = line
        text += "\n".join(seen[key] for key in sorted(seen))
    except OSError:
        pass
    return hashlib.sha256(text.encode()).hexdigest()[:12]


#: The flag that keeps fused multiply-add instructions out of code built for this CPU
#: (x86 compilers; see the module's docstring), where the compiler takes it.
NO_FMA = "-mno-fma"
#: The same for AMD's four-operand FMA4, which ``-march=native`` turns on on the CPUs
#: that have it and ``-mno-fma`` leaves on (added where ``__FMA4__`` is defined).
NO_FMA4 = "-mno-fma4"
#: With AVX-512F on (whose FMA instructions ``-mno-fma`` leaves on), what keeps gcc's
#: vectorisers from pairing products and sums into them, by the kind of unit (vectorised
#: or not; the module's docstring).
AVX512_UNIT_FLAGS = {False: ("-mno-avx512vl", "-mprefer-vector-width=256"),
                     True: ("-fno-tree-slp-vectorize",)}


def _probe(compiler_path: str, arguments: tuple) -> str | None:
    """The standard output of the compiler run with ``arguments`` on an empty C file read
    from its standard input, None where it fails.  The probes write no file but a temporary
    one (:func:`loop_flags`): no ``-o /dev/null`` or ``-o -``, which a compiler wrapper that
    rewrites its output file would replace or create."""
    try:
        result = subprocess.run([compiler_path, *arguments, "-x", "c", "-"], input="",
                                capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.SubprocessError):
        return None
    return result.stdout if result.returncode == 0 else None


def _accepts(compiler_path: str, flags: tuple) -> bool:
    """Whether the compiler preprocesses an empty C file with ``flags`` without error."""
    return _probe(compiler_path, (*flags, "-E")) is not None


def _defines(compiler_path: str, flags: tuple) -> str:
    """The compiler's predefined macros under ``flags`` (``-dM -E``), "" where it fails."""
    return _probe(compiler_path, (*flags, "-dM", "-E")) or ""


@lru_cache(maxsize=8)
def _native_defines(compiler_path: str) -> str:
    """The predefined macros of ``-march=native -mno-fma`` (``-mno-fma`` leaves both
    ``__FMA4__`` and ``__AVX512F__`` defined where the CPU has them), "" where the
    compiler refuses those flags."""
    return _defines(compiler_path, ("-march=native", NO_FMA))


@lru_cache(maxsize=8)
def native_flags(compiler_path: str) -> tuple:
    """``("-march=native", "-mno-fma", "-DSYMDYN_CPU=...")`` if the compiler takes
    ``-march=native`` (``-mno-fma`` where it takes that too: x86), else ``()``."""
    if not _accepts(compiler_path, ("-march=native",)):
        log.info("%s does not take -march=native; building for the generic CPU",
                 compiler_path)
        return ()
    no_fma = (NO_FMA,) if _accepts(compiler_path, ("-march=native", "-Werror", NO_FMA)) \
        else ()
    if no_fma and "__FMA4__" in _native_defines(compiler_path) \
            and _accepts(compiler_path, ("-march=native", "-Werror", NO_FMA4)):
        no_fma += (NO_FMA4,)                       # AMD's FMA4 (Bulldozer to Excavator)
    return ("-march=native", *no_fma, f"-DSYMDYN_CPU={cpu_identity()}")


def targets_this_cpu(flag: str) -> bool:
    """Whether ``flag`` is one of those that build for this CPU (:func:`native_flags`):
    ``-march=``, the CPU key ``-DSYMDYN_CPU=`` and the :data:`NO_FMA` and :data:`NO_FMA4`
    that go with ``-march=native``."""
    return flag.startswith(("-march=", "-DSYMDYN_CPU=")) or flag in (NO_FMA, NO_FMA4)


@lru_cache(maxsize=16)
def avx512_unit_flags(compiler_path: str, vectorised: bool) -> tuple:
    """:data:`AVX512_UNIT_FLAGS` of a unit of this kind where ``-march=native -mno-fma``
    leaves AVX-512F on (``__AVX512F__`` defined) and the compiler takes them, else ``()``."""
    extra = AVX512_UNIT_FLAGS[vectorised]
    if "__AVX512F__" not in _native_defines(compiler_path):
        return ()
    if not _accepts(compiler_path, ("-march=native", NO_FMA, "-Werror", *extra)):
        log.warning("%s does not take %s: code built for this AVX-512 CPU may contain fused "
                    "multiply-adds", compiler_path, " ".join(extra))
        return ()
    return extra


@lru_cache(maxsize=8)
def loop_flags(compiler_path: str) -> tuple:
    """``(LOOP_DATAREFS,)`` if the compiler takes it (gcc), else ``()`` (compiled, the
    object in a temporary folder: :func:`_probe`)."""
    with tempfile.TemporaryDirectory(prefix="symdyn-probe-") as folder:
        output = _probe(compiler_path, ("-Werror", LOOP_DATAREFS, "-c", "-o",
                                        os.path.join(folder, "probe.o")))
    return (LOOP_DATAREFS,) if output is not None else ()


def runtime_flags(compiler: str | None = None) -> tuple:
    """The default flags of :func:`symdyn.runtime.load`: ``DEFAULT_FLAGS``, the
    vectorisation flags and, where the compiler takes it, ``-march=native``."""
    return DEFAULT_FLAGS + VECTOR_FLAGS + native_flags(find_compiler(compiler))


#: The flags of the language and of the shared-library form, which :func:`code_flags` drops.
FORM_FLAGS = ("-std=c99", "-fPIC", "-shared")


def code_flags(compiler: str | None = None) -> tuple:
    """The flags that decide the machine code, the one source of them: the runtime's
    (:func:`runtime_flags`) without those of the language and the library form
    (:data:`FORM_FLAGS`), e.g. ``("-O3", "-fno-math-errno", "-fno-trapping-math",
    "-ffp-contract=off", "-march=native", "-DSYMDYN_CPU=...")``.  ``symdyn bench``
    compiles both sides with them: the C timer of the generated code (whose units get
    :func:`unit_flags` of them, as the runtime compiles them) and the C++ timer of Pinocchio's
    algorithms."""
    return tuple(flag for flag in runtime_flags(compiler) if flag not in FORM_FLAGS)


def with_cpu_key(flags: tuple) -> tuple:
    """``flags`` plus the CPU's identity if they target the native CPU and lack it."""
    native = any(flag.endswith("=native") for flag in flags)
    if native and not any(flag.startswith("-DSYMDYN_CPU=") for flag in flags):
        return tuple(flags) + (f"-DSYMDYN_CPU={cpu_identity()}",)
    return tuple(flags)


#: The environment variable that gives every translation unit built with the default flags
#: one optimisation level instead of :data:`STRAIGHT_LINE_LEVEL` and the vectorised units'
#: ``-O3`` (:func:`optimisation_level`): ``SYMDYN_UNIT_LEVEL=-O0`` compiles Solo12's module
#: in some 5 CPU s instead of 49 (gcc 12), for a test suite that compiles many large modules
#: and calls each on a few hundred states (tests/conftest.py sets it).  Every level of gcc
#: computes the same values: none reassociates or contracts under these flags
#: (``-ffp-contract=off``, no ``-ffast-math``), which only change the speed.  The level is
#: one of the flags, so it is part of the compile cache's key.
LEVEL_VARIABLE = "SYMDYN_UNIT_LEVEL"
#: The levels :data:`LEVEL_VARIABLE` (and the C++ timer's
#: ``symdyn.bench.pinocchio_timer.LEVEL_VARIABLE``) take.
LEVELS = ("-O0", "-O1", "-O2", "-O3", "-Os", "-Og")


def optimisation_level(variable: str = LEVEL_VARIABLE) -> str | None:
    """``$variable`` (one of :data:`LEVELS`), or None where it is unset or empty; one
    SymdynError naming the variable for another value."""
    value = os.environ.get(variable, "").strip()
    if not value:
        return None
    if value not in LEVELS:
        raise SymdynError(f"{variable}={value!r}: expected one of {', '.join(LEVELS)} (an "
                          "optimisation level instead of the default one), or unset")
    return value


def unit_flags(flags: tuple, vectorised: bool, default: bool,
               compiler: str | None = None) -> tuple:
    """The flags of one translation unit: flags the caller chose (``default`` False) as
    they are; the default flags of a vectorised unit plus :func:`loop_flags` of
    ``compiler`` (:func:`~symdyn.runtime.compiler.find_compiler`'s), those of a
    straight-line unit with their optimisation level replaced by
    :data:`STRAIGHT_LINE_LEVEL`; with :data:`LEVEL_VARIABLE` set, every unit's default
    flags at that level (:func:`optimisation_level`); built for an AVX-512 CPU, either
    kind plus its :func:`avx512_unit_flags`."""
    if not default:
        return tuple(flags)
    level = optimisation_level()
    compiler_path = find_compiler(compiler)
    extra = avx512_unit_flags(compiler_path, vectorised) \
        if "-march=native" in flags and NO_FMA in flags else ()
    if vectorised:
        return at_level(flags, level) + loop_flags(compiler_path) + extra
    return at_level(flags, level or STRAIGHT_LINE_LEVEL) + extra


def at_level(flags: tuple, level: str | None) -> tuple:
    """``flags`` with their optimisation level replaced by ``level`` (None: as they are)."""
    return tuple(level if level and flag.startswith("-O") else flag for flag in flags)
