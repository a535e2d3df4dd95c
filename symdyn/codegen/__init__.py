"""Code generation: function tables of each model kind (:mod:`.functions`), backends (a
config, a printer and a template folder each; :mod:`.backends`), rendering and emission
(:mod:`.emit`).  Imports ``symdyn.programs`` and below."""
from .. import registry
from .backends import BACKENDS
from .emission import TARGETS, OptimisedModule, emit, manifest, preamble, render, render_all
from .functions import (FunctionSpec, manipulator_functions, manipulator_manifest,
                        quadrotor_functions)
from .simulation import SimulationSpec, manipulator_simulation

registry.register("manipulator", functions=manipulator_functions, manifest=manipulator_manifest,
                  simulation=manipulator_simulation)
registry.register("quadrotor", functions=quadrotor_functions)

__all__ = ["BACKENDS", "FunctionSpec", "OptimisedModule", "SimulationSpec", "TARGETS", "emit",
           "manifest", "manipulator_functions", "manipulator_simulation", "preamble",
           "quadrotor_functions", "render", "render_all"]
