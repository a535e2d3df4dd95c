"""SymPyBotics, the peer of the symbolic workload, run side by side in the same benchmark.

SymPyBotics (C. D. Sousa, BSD licence) is not on the package index.  It is looked for in
``$SYMPYBOTICS_PATH`` (a folder holding the ``sympybotics`` package) and then in
``shared/peers`` beside the checkout this module runs from (``<checkout>/../shared/peers``,
where the project keeps an unmodified copy).  It runs in a child process of its own, so that
neither SymPy's caches nor anything it changes touches the symdyn measurement; the child
reports seconds and, counted by symdyn's own counter
(:meth:`symdyn.programs.optimisation.Block.operation_counts`), the operations of each code
it produced, so that both columns are counted the same way.

The workload is the Puma 560's standard DH geometry as numbers and its 78 dynamic
parameters as symbols (the inertia about each link frame, first moments, mass, viscous and
Coulomb friction, rotor inertia: ``driveinertiamodel = "simplified"``), what
``benchmarks/puma560_symbolic_inertia.yaml`` gives symdyn: ``RobotDynCode`` derives and
collects common subexpressions of τ, g, c = C q̇, C, M and the regressor H.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

#: SymPyBotics' code names → the names of symdyn's symbolic benchmark.
CODES = {"invdyn_code": "tau", "M_code": "M", "g_code": "g", "c_code": "c", "C_code": "C",
         "H_code": "regressor"}

_CHILD = r"""
import json, sys, time
import sympy
import sympybotics
from symdyn.programs.optimisation import Block

pi = sympy.pi
q = sympybotics.robotdef.q
table = [(pi / 2, 0, 0, q), (0, 0.4318, 0, q), (-pi / 2, 0.0203, 0.15005, q),
         (pi / 2, 0, 0.4318, q), (-pi / 2, 0, 0, q), (0, 0, 0, q)]
definition = sympybotics.RobotDef("Puma 560", table, dh_convention="standard")
definition.frictionmodel = {"viscous", "Coulomb"}
definition.driveinertiamodel = "simplified"
began, cpu = time.perf_counter(), time.process_time()
robot = sympybotics.RobotDynCode(definition)
seconds, cpu_seconds = time.perf_counter() - began, time.process_time() - cpu


def flat(outputs):
    for entry in outputs:
        if getattr(entry, "is_Matrix", False):
            yield from entry
        else:
            yield entry


counts = {}
for attribute, name in json.loads(sys.argv[1]).items():
    assignments, outputs = getattr(robot, attribute)
    counts[name] = Block(tuple(assignments), tuple(flat(outputs))).operation_counts()
print(json.dumps({"seconds": seconds, "cpu_seconds": cpu_seconds, "parameters": len(definition.dynparms()),
                  "operation_counts": counts}))
"""


def sympybotics_folder() -> Path | None:
    """The folder to put on ``sys.path`` for ``import sympybotics``, or None."""
    candidates = []
    if os.environ.get("SYMPYBOTICS_PATH"):
        candidates.append(Path(os.environ["SYMPYBOTICS_PATH"]))
    checkout = Path(__file__).resolve().parents[2]
    candidates.append(checkout.parent / "shared" / "peers")
    for folder in candidates:
        if (folder / "sympybotics" / "__init__.py").is_file():
            return folder
    return None


def run_sympybotics(timeout: float = 600.0) -> dict | None:
    """SymPyBotics' seconds and operation counts on the Puma 560 workload, measured now in
    a child process; None where SymPyBotics is not found.

    Returns
    -------
    dict or None
        ``{"seconds": s, "cpu_seconds": s, "parameters": 78, "operation_counts": {name: counts}, "folder":
        str}``, or ``{"error": "..."}`` when it is found but fails.
    """
    folder = sympybotics_folder()
    if folder is None:
        return None
    symdyn_root = str(Path(__file__).resolve().parents[2])
    environment = dict(os.environ)
    environment["PYTHONPATH"] = os.pathsep.join(
        [str(folder), symdyn_root, *filter(None, [environment.get("PYTHONPATH")])])
    try:
        result = subprocess.run([sys.executable, "-c", _CHILD, json.dumps(CODES)],
                                capture_output=True, text=True, timeout=timeout,
                                env=environment, check=False)
    except subprocess.TimeoutExpired:
        return {"error": f"SymPyBotics did not finish in {timeout:.0f} s"}
    if result.returncode != 0:
        last = (result.stderr.strip().splitlines() or ["(no output)"])[-1]
        return {"error": f"SymPyBotics failed: {last}"}
    report = json.loads(result.stdout.strip().splitlines()[-1])
    report["folder"] = str(folder)
    return report
