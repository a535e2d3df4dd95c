"""symdyn's CasADi Functions for both targets ("vm", "c") beside adam-robotics' on the UR5
and the Panda, timed alternating: each round times every row once (the VM: the least of 3
calls of its map), the least over the rounds is kept, so that a change of the machine's
load falls on all rows alike.

    python benchmarks/casadi_targets.py [--robots ur5 panda] [--rounds 7]
                                        [--work /tmp/symdyn-frameworks] [--baseline /work/main]

The rows and their timing are those of :mod:`frameworks` (the VM: a ``Function.map`` over
1000 states with ``casadi.DM`` inputs; compiled: ``generate()`` + ``gcc -O3 -march=native``
timed by its C loop over 1000 states, CPU time); only the order differs: ``frameworks``
times each row's repeats together, one row after another.  Prints per row the least VM µs
and C-loop ns and the ratios adam / symdyn for each target (adam's Functions built with
CasADi's ``cse``, ``frameworks.ADAM_OPTIONS``; its instruction counts without are printed
too).  The Jacobian of fd has two rows: ``J_fd``, CasADi's AD of each library's fd (what
an NLP built on the Function gets by default), and ``dfd``, symdyn's analytic derivative
Function (``casadi_function("dfd")``: its outputs ddq and the three blocks of J_fd, the
same values, checked here to 1e-9) beside adam's J_fd, the only Jacobian adam has.
``--baseline CHECKOUT`` adds the rows of another symdyn checkout (e.g. the old code): its
CasADi module for the same URDF, emitted by that checkout in a child process run from
``work`` (so that the child imports the checkout, not the current folder), timed in the
same rounds.
"""
from __future__ import annotations

import argparse
import hashlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

import frameworks
import symdyn

FUNCTIONS = ("M", "tau", "fd", "J_fd", "dfd")


def compiled(function, work: Path) -> Path:
    """The shared library of ``function``'s ``generate()``d C, by gcc -O3 -march=native."""
    source = work / f"alternating_{function.name()}_{abs(hash(function.serialize())) % 10**8}.c"
    library = source.with_suffix(".so")
    if not library.is_file():
        Path(function.generate(source.name)).replace(source)
        subprocess.run(["gcc", "-O3", "-march=native", "-fPIC", "-shared", str(source), "-o",
                        str(library), "-lm"], check=True, capture_output=True, timeout=1200)
    return library


def _git_output(checkout: Path, command: list) -> str:
    """What ``git -C checkout command`` prints; "" where it fails or git is not installed."""
    try:
        return subprocess.run(["git", "-C", str(checkout), *command], capture_output=True,
                              text=True).stdout
    except OSError:
        return ""


def baseline_module(checkout: Path, work: Path, robot: str = "ur5"):
    """``robot``'s CasADi module emitted by the symdyn of ``checkout`` (a child process
    with ``PYTHONPATH=checkout``, started in ``work``), imported from its file (it imports
    only casadi); the folder is named after the checkout's path, its commit and its
    uncommitted changes (``git rev-parse HEAD``, ``git diff HEAD``, where it is a git
    checkout), so that a changed checkout emits anew."""
    checkout = checkout.resolve()
    state = [_git_output(checkout, command) for command in (["rev-parse", "HEAD"],
                                                             ["diff", "HEAD"])]
    key = hashlib.sha256("\0".join([str(checkout), *state]).encode()).hexdigest()[:12]
    folder = work / f"baseline_{key}_{robot}"
    path, tip = frameworks.URDFS[robot]
    script = ("import sys, symdyn; model = symdyn.load_robot(sys.argv[1], tip=sys.argv[2]); "
              "symdyn.emit(symdyn.derive(model), ('casadi',), sys.argv[3]); "
              "print(symdyn.__file__)")
    if not list(folder.glob("*/manifest.json")):
        output = subprocess.run([sys.executable, "-c", script, str(path), tip, str(folder)],
                                cwd=work, env={**os.environ, "PYTHONPATH": str(checkout)},
                                check=True, capture_output=True, text=True, timeout=1200)
        assert output.stdout.strip().startswith(str(checkout)), output.stdout
    return frameworks.generated_module(next(folder.glob("*/manifest.json")).parent, "casadi")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--work", default="/tmp/symdyn-frameworks")
    parser.add_argument("--baseline", type=Path, default=None,
                        help="another symdyn checkout whose rows are timed alongside")
    parser.add_argument("--robots", nargs="+", default=["ur5"], choices=list(frameworks.URDFS))
    arguments = parser.parse_args(argv)
    work = Path(arguments.work).resolve()
    work.mkdir(parents=True, exist_ok=True)
    for robot in arguments.robots:
        robot_table(robot, arguments, work)


def robot_table(robot: str, arguments, work: Path) -> None:
    """Times and prints one robot's rows (see the module's docstring)."""
    import casadi
    folder = frameworks.symdyn_folder(robot, work)
    ours = symdyn.runtime.load(folder, backend="casadi")
    reference = symdyn.runtime.load(folder, backend="c")
    q, dq, ddq = np.random.default_rng(1).uniform(-1, 1, (3, ours.n))
    tau = reference.tau(q, dq, ddq)
    adam_urdf, joints = frameworks.adam_robot(robot, work), frameworks.joint_names(folder)
    libraries = {"adam": frameworks.with_friction(frameworks.adam_functions(
        adam_urdf, joints), ours.casadi_function("friction"))}
    without_cse = frameworks.with_friction(frameworks.adam_functions(adam_urdf, joints, {}),
                                           ours.casadi_function("friction"), {})
    without_cse["J_fd"] = frameworks.jacobian_of(without_cse["fd"])
    for target in ("vm", "c"):
        libraries[target] = {name: ours.casadi_function(name, target=target)
                             for name in ("M", "tau", "fd", "dfd")}
    if arguments.baseline is not None:
        old = baseline_module(arguments.baseline, work, robot)
        for target in ("vm", "c"):            # (a checkout from before dfd has none)
            libraries[f"old {target}"] = {name: old.FUNCTIONS[name](target=target)
                                          for name in ("M", "tau", "fd", "dfd")
                                          if name in old.FUNCTIONS}
    for label, functions in libraries.items():
        for name in ("M", "tau", "fd"):
            value = np.concatenate([np.asarray(part).ravel() for part in functions[name].call(
                [q] if name == "M" else [q, dq, ddq if name == "tau" else tau])])
            expected = np.asarray(reference.call(name, *([q] if name == "M" else [
                q, dq, ddq if name == "tau" else tau]))).ravel()
            tolerance = 1e-9 if label == "adam" else 1e-12
            assert np.abs(value - expected).max() <= tolerance * max(1.0, np.abs(expected).max())
    for functions in libraries.values():
        functions["J_fd"] = frameworks.jacobian_of(functions["fd"])
        if "dfd" not in functions:             # adam's (or an old checkout's) only Jacobian
            functions["dfd"] = functions["J_fd"]
            continue
        jacobian = np.asarray(functions["J_fd"](q, dq, tau))
        analytic = np.hstack([np.asarray(part) for part in functions["dfd"](q, dq, tau)[1:]])
        assert np.abs(analytic - jacobian).max() <= 1e-9 * max(1.0, np.abs(jacobian).max())
    inputs = {"M": [q], "tau": [q, dq, ddq], "fd": [q, dq, tau], "J_fd": [q, dq, tau],
              "dfd": [q, dq, tau]}
    count = 1000
    rows = {}
    for library, functions in libraries.items():
        for name in FUNCTIONS:
            if functions[name] is functions["J_fd"] and name != "J_fd":
                rows[(library, name)] = rows[(library, "J_fd")]    # one Function, timed once
                continue
            columns = [casadi.DM(np.tile(np.asarray(a).reshape(-1, 1), (1, count)))
                       for a in inputs[name]]
            rows[(library, name)] = {"function": functions[name].map(count),
                                     "columns": columns, "library": compiled(
                                         functions[name], work),
                                     "symbol": functions[name].name(), "vm": [], "c": []}
    load = os.getloadavg()
    timed = {id(row): row for row in rows.values()}.values()       # each row once
    for _ in range(arguments.rounds):
        for row in timed:
            row["vm"].append(frameworks.best_of(3, lambda: row["function"].call(
                row["columns"])) / count * 1e6)
            row["c"].append(frameworks.c_loop_ns(row["library"], row["symbol"], work))
    print(f"{robot}, least of {arguments.rounds} alternating rounds; load average at the start "
          f"{', '.join(f'{x:.1f}' for x in load)}, at the end "
          f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"{'function':<8s}{'VM vm':>8s}{'VM c':>8s}{'VM adam':>9s}{'adam/vm':>9s}"
          f"{'gcc vm':>9s}{'gcc c':>9s}{'gcc adam':>10s}{'adam/vm':>9s}{'adam/c':>8s}"
          f"{'instructions vm/c/adam':>24s}")
    own = ("M", "tau", "fd", "J_fd")
    print("adam's instructions (M/tau/fd/J_fd) with CasADi's cse "
          f"{'/'.join(str(libraries['adam'][name].n_instructions()) for name in own)}, "
          f"without {'/'.join(str(without_cse[name].n_instructions()) for name in own)}"
          "; its dfd row is its J_fd")
    if arguments.baseline is not None and "dfd" not in old.FUNCTIONS:
        print("the baseline has no dfd: its 'old dfd' row is its J_fd")
    prefixes = [""] + (["old "] if arguments.baseline is not None else [])
    for name in FUNCTIONS:
        best = {library: {kind: min(rows[(library, name)][kind]) for kind in ("vm", "c")}
                for library in libraries}
        for prefix in prefixes:
            vm, c, adam = best[prefix + "vm"], best[prefix + "c"], best["adam"]
            counts = "/".join(str(libraries[label][name].n_instructions())
                              for label in (prefix + "vm", prefix + "c", "adam"))
            print(f"{prefix + name:<8s}{vm['vm']:>8.2f}{c['vm']:>8.2f}{adam['vm']:>9.2f}"
                  f"{adam['vm'] / vm['vm']:>8.2f}x{vm['c']:>9.1f}{c['c']:>9.1f}{adam['c']:>10.1f}"
                  f"{adam['c'] / vm['c']:>8.2f}x{adam['c'] / c['c']:>7.2f}x"
                  f"{counts:>24s}")


if __name__ == "__main__":
    main()
