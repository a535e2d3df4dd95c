"""symdyn: symbolic equations of motion for robots, and fast C / numba code from them.

The package root is the composition root: its public names are loaded on first use
(PEP 562), so ``import symdyn.runtime`` in a controller imports neither SymPy nor jinja2;
it also gives the runtime the way to turn a robot name into generated code.

>>> import symdyn
>>> robot = symdyn.load_robot("planar2r")
>>> robot.dof
2
"""
from __future__ import annotations

import importlib
import logging

from . import registry
from ._version import __version__
from .errors import (CheckFailed, CompilationError, ExpressionError, InputShapeError,
                     OutputError, RobotFileError, SymdynError)

logging.getLogger(__name__).addHandler(logging.NullHandler())

#: Public name -> module that defines it (imported when the name is first used).
_LAZY = {
    "EquationsOfMotion": "symdyn.symbolic.equations",
    "METHODS": "symdyn.symbolic.derivation",
    "derive": "symdyn.symbolic.derivation",
    "Link": "symdyn.model.robot",
    "Robot": "symdyn.model.robot",
    "Quadrotor": "symdyn.model.quadrotor",
    "TreeRobot": "symdyn.model.tree",
    "bundled_robot_names": "symdyn.io.bundled",
    "load_robot": "symdyn.io.load",
    "emit": "symdyn.codegen.emission",
    "base_parameters": "symdyn.programs.base_parameters",
    "emit_base_regressor": "symdyn.codegen.base_regressor",
    "excite": "symdyn.identification.excitation",
    "identify": "symdyn.identification.identify",
    "rnea": "symdyn.numeric.rnea",
    "SimulationError": "symdyn.sim.simulation",
    "Trajectory": "symdyn.sim.simulation",
    "energy": "symdyn.sim.simulation",
    "simulate": "symdyn.sim.simulation",
    "show": "symdyn.view",
}
_SUBPACKAGES = ("model", "io", "symbolic", "programs", "codegen", "runtime", "numeric",
                "checks", "sim", "latex", "identification", "view", "bench", "cli")


def _generated_folder(name_or_path):
    """A robot name or file -> its generated folder (derived and emitted into the cache)."""
    from .codegen.named import generated_folder
    return generated_folder(name_or_path)


registry.HOOKS["generated_folder"] = _generated_folder


def __getattr__(name):
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    if name in _SUBPACKAGES:
        return importlib.import_module(f"symdyn.{name}")
    raise AttributeError(f"module 'symdyn' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY) | set(_SUBPACKAGES))


__all__ = [
    "CheckFailed", "CompilationError", "EquationsOfMotion", "ExpressionError",
    "InputShapeError", "Link", "METHODS", "OutputError", "Quadrotor", "Robot", "TreeRobot",
    "RobotFileError", "SymdynError", "SimulationError", "Trajectory", "base_parameters",
    "bundled_robot_names", "derive", "emit", "emit_base_regressor", "energy", "excite",
    "identify", "load_robot", "rnea", "runtime", "show", "simulate", "__version__",
]
