"""The ``symdyn`` command line (click): one thin module per command, each calling library
functions; what differs between model kinds (a robot's one-line description, the derive
report, eval, bench, the simulation scenario) is registered in :mod:`symdyn.registry`.

Exit status: 0 on success, 1 when a check fails, 2 on bad input.  Errors are one line on
stderr, never a traceback.
"""
from . import (bench, convert, derive, emit, evaluate, excite, identify, latex,  # noqa: F401
               regressor, robots, show, simulate, verify)
from .common import main

__all__ = ["main"]
