"""symdyn: symbolic equations of motion for robots, and fast C / numba code from them.

>>> import symdyn
>>> robot = symdyn.load_robot("planar2r")
>>> robot.dof
2
"""
from __future__ import annotations

import logging

from ._version import __version__
from .derivation import METHODS, derive
from .errors import (CheckFailed, CompilationError, ExpressionError, InputShapeError,
                     RobotFileError, SymdynError)
from .equations import EquationsOfMotion
from .numeric_rnea import rnea
from .robot import Link, Robot
from .robot_file import bundled_robot_names, load_robot
from .codegen import emit
from . import runtime
from .simulation import SimulationError, Trajectory, energy, simulate


logging.getLogger(__name__).addHandler(logging.NullHandler())

__all__ = [
    "CheckFailed", "CompilationError", "EquationsOfMotion", "ExpressionError",
    "InputShapeError", "Link", "METHODS", "Robot", "RobotFileError", "SymdynError",
    "SimulationError", "Trajectory", "bundled_robot_names", "derive", "emit", "energy",
    "load_robot", "rnea", "runtime", "simulate", "__version__",
]
