"""Building the C timers of generated code with the flags the runtime compiles it with.

One flag set decides the machine code on both sides of a benchmark:
:func:`symdyn.runtime.flags.code_flags` (``-O3``, the value-preserving vectorisation flags,
``-march=native`` where the compiler takes it).  The generated module is compiled unit by
unit as :func:`symdyn.runtime.load` compiles it (each unit of the manifest's ``units`` with
:func:`~symdyn.runtime.flags.unit_flags` of those flags: the straight-line single-state
units at ``-O2``, the vectorised blocked kernels at ``-O3``), the timer's own file with the
flags themselves, and Pinocchio's C++ timer (:mod:`.pinocchio_timer`) with the same flags.
"""
from __future__ import annotations

import os
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from ..errors import SymdynError
from ..runtime.compiler import end_compilers, run_compiler
from ..runtime.flags import code_flags, unit_flags
from ..runtime.manifest import read_manifest

TIMERS = Path(__file__).resolve().parent / "timers"


def best_of_runs(commands: dict, runs: int = 3, scale: float = 1e-9) -> dict:
    """``{name: {key: value}}``: the least of ``runs`` processes of each command (a timer
    printing "key ns" lines), each value times ``scale`` (1e-9: seconds; 1: ns), the
    commands run in turns so that each sees the same (shared, noisy) machine."""
    best = {name: {} for name in commands}
    for _ in range(runs):
        for name, command in commands.items():
            output = subprocess.run(command, check=True, capture_output=True, text=True,
                                    timeout=1800).stdout
            for line in output.splitlines():
                key, value = line.split()[0], float(line.split()[1]) * scale
                best[name][key] = min(best[name].get(key, value), value)
    return best


def c_compiler() -> str:
    """The C compiler of the timers: ``$CC``, else ``cc``."""
    compiler = shutil.which(os.environ.get("CC", "cc"))
    if compiler is None:
        raise SymdynError("no C compiler (set CC)")
    return compiler


def timer_flags() -> tuple:
    """The flags both timers are compiled with (:func:`~symdyn.runtime.flags.code_flags`
    of the C compiler)."""
    return code_flags(c_compiler())


def _units(folder: Path, manifest: dict) -> list:
    """``(source, vectorised)`` of each translation unit of the generated C module (one
    unit, the whole file, for a manifest without ``units``), the pieces of a split function
    (the unit's ``parts``, :mod:`symdyn.codegen.splitting`) after their unit."""
    listed = (manifest.get("units") or {}).get("c")
    if not listed:
        return [(folder / manifest["targets"]["c"][0], True)]      # the file that includes all
    return [(folder / file, bool(unit["vectorised"])) for unit in listed
            for file in (unit["file"], *unit.get("parts", ()))]


def build_c_timer(timer: str, folder: Path, defines, work: Path) -> Path:
    """Compile ``timers/<timer>`` with the generated module of ``folder`` into ``work``:
    each unit into an object of its own (in parallel, flags as the runtime's), then the
    timer with :func:`timer_flags`, linked.  Returns the executable."""
    folder, work = Path(folder), Path(work)
    manifest = read_manifest(folder)
    compiler = c_compiler()
    flags = timer_flags()
    include = ["-I", str(folder), "-I", str(TIMERS)]
    jobs = []
    for index, (source, vectorised) in enumerate(_units(folder, manifest)):
        target = work / f"unit{index}.o"
        command = [compiler, *unit_flags(flags, vectorised, True, compiler), "-std=c99", *include,
                   "-c", str(source), "-o", str(target)]
        jobs.append((target, command))
    program = work / Path(timer).stem
    main = work / "timer.o"
    jobs.append((main, [compiler, *flags, "-std=c99", *defines, *include, "-c",
                        str(TIMERS / timer), "-o", str(main)]))
    commands = [command for _, command in jobs]
    failures = [f"{' '.join(command[:8])} ...:\n{output[-2000:]}"
                for command, (status, output) in zip(commands, run_compilers(commands))
                if status != 0]
    if failures:
        raise SymdynError("compiling the C timer failed:\n" + "\n".join(failures))
    status, output = run_compiler([compiler, *flags, *(str(target) for target, _ in jobs),
                                   "-lm", "-o", str(program)])
    if status != 0:
        raise SymdynError("linking the C timer failed:\n" + output[-2000:])
    return program


def run_compilers(commands, timeout: float | None = None) -> list:
    """``(exit status, output)`` of each compiler command, all run at once, each through
    :func:`symdyn.runtime.compiler.run_compiler`: in a process group of its own, ended
    whole at the time limit (``timeout``, default the runtime's), on an interrupt and at
    exit, so that no ``cc1`` outlives the build (an interrupt here ends every compiler of
    this process, :func:`~symdyn.runtime.compiler.end_compilers`)."""
    commands = list(commands)
    if not commands:
        return []
    pool = ThreadPoolExecutor(max_workers=len(commands))
    try:
        return list(pool.map(lambda command: run_compiler(command, timeout), commands))
    except BaseException:
        end_compilers()
        raise
    finally:
        pool.shutdown(wait=False, cancel_futures=True)


__all__ = ["build_c_timer", "c_compiler", "run_compilers", "timer_flags"]
