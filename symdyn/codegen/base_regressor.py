"""The base regressor Y_b(q, dq, ddq) (tau = Y_b beta_b) and the standard regressor Y as a
generated module of their own, ``<out_dir>/<robot>_regressor/``.

They are emitted apart from a robot's dynamics module on purpose: only identification and
adaptive control need them, they are large (the Puma 560's Y has 6 x 78 entries), and every
robot's default module (and ``generated/``) stays as it is.  The folder has the same form
as any generated module (C source and header, numba module, ``manifest.json``), so
``symdyn.runtime.load(folder)`` loads it and ``dyn.call("Yb", q, dq, ddq)`` evaluates one
state, shape (n,) -> (n, r), or a batch, (N, n) -> (N, n, r); ``base_parameters.json``
beside it names the columns (the base parameters and their expressions).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

from ..errors import SymdynError
from ..files import replace_folder
from ..programs.base_parameters import BaseParameters
from .backends import ALL_TARGETS, BACKENDS
from .emission import OptimisedModule, manifest, render
from .functions import FunctionSpec


@dataclass(frozen=True, eq=False)
class RegressorModel:
    """What the emitter needs of a model, for the regressor module of ``base``."""

    base: BaseParameters

    kind = "manipulator"
    method = "newton-euler"

    @property
    def robot(self):
        robot = self.base.robot
        return replace(robot, name=f"{robot.name}_regressor")

    @property
    def q(self):
        return self.base.q

    @property
    def dq(self):
        return self.base.dq

    @property
    def ddq(self):
        return self.base.ddq

    @property
    def params(self):
        return self.base.parameters

    @property
    def dof(self) -> int:
        return len(self.base.q)

    @property
    def input_symbols(self) -> dict:
        return {"q": self.q, "dq": self.dq, "ddq": self.ddq, "tau": (), "params": self.params}


def regressor_functions(base: BaseParameters) -> list:
    """``Yb`` (n, r) and ``Y`` (n, P): the base and standard regressors as functions of
    q, dq, ddq (row-major), one straight-line program shared."""
    n = base.standard.dof
    sizes = (n, n, n)
    return [
        FunctionSpec("Yb", ("q", "dq", "ddq"), (n, base.count),
                     tuple(base.base_regressor),
                     f"base regressor Y_b(q, dq, ddq), tau = Y_b beta_b, ({n}, {base.count}); "
                     f"columns: {', '.join(base.names)}",
                     sizes=sizes, assignments=base.assignments),
        FunctionSpec("Y", ("q", "dq", "ddq"), (n, base.standard.count),
                     tuple(base.regressor),
                     f"standard regressor Y(q, dq, ddq), tau = Y beta, ({n}, "
                     f"{base.standard.count}); columns: {', '.join(base.standard.names)}",
                     sizes=sizes, assignments=base.assignments),
    ]


def base_parameters_document(base: BaseParameters) -> dict:
    """The names and expressions of the columns, JSON-ready."""
    return {"robot": base.robot.name, "count": base.count, "rank": base.rank,
            "exact": base.exact, "base_parameters": list(base.names),
            "expressions": list(base.formatted()),
            "standard_parameters": list(base.standard.names),
            "free_parameters": [p.name for p in base.parameters]}


def emit_base_regressor(base: BaseParameters, target: str = "c", out_dir="generated") -> list:
    """Write ``out_dir/<robot>_regressor/`` with ``Yb`` and ``Y`` for ``target`` ("c",
    "numba" or "all"), ``manifest.json`` and ``base_parameters.json``.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    targets = ALL_TARGETS if target == "all" else (target,)
    for item in targets:
        if item not in BACKENDS:
            raise SymdynError(f"unknown target {item!r}; expected {', '.join(BACKENDS)} "
                              "or all")
    model = RegressorModel(base)
    optimised = OptimisedModule(model, regressor_functions(base))
    files = {}
    for item in targets:
        files.update(render(model, item, optimised))
    files["manifest.json"] = manifest(model, optimised, files)
    files["base_parameters.json"] = json.dumps(base_parameters_document(base), indent=1) + "\n"
    folder = Path(out_dir) / model.robot.name
    replace_folder(folder, files)
    return [folder / name for name in sorted(files)]
