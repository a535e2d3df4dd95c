"""Code generation: function tables of each model kind (:mod:`.functions`, and the batched
simulation's :mod:`.simulation`), backends (a config, a printer and a template folder each,
the folder with one macro library of the special forms; :mod:`.backends`), the shared fast
printer (:mod:`.printers`), blocked kernels (:mod:`.blocked`), the template environment
(:mod:`.templates`), rendering, the manifest and emission (:mod:`.emission`), the operation
counts of the emitted code (:mod:`.counting`), a named robot's folder in the cache
(:mod:`.named`) and the base regressor's module of its own (:mod:`.base_regressor`).
Imports ``symdyn.programs`` and below."""
from .. import registry
from .backends import BACKENDS
from .emission import TARGETS, OptimisedModule, emit, manifest, preamble, render, render_all
from .functions import (FunctionSpec, manipulator_functions, manipulator_manifest,
                        quadrotor_functions)
from .simulation import SimulationSpec, manipulator_simulation
from .tree_functions import tree_functions, tree_manifest

registry.register("manipulator", functions=manipulator_functions, manifest=manipulator_manifest,
                  simulation=manipulator_simulation)
registry.register("quadrotor", functions=quadrotor_functions)
registry.register("tree", functions=tree_functions, manifest=tree_manifest)

__all__ = ["BACKENDS", "FunctionSpec", "OptimisedModule", "SimulationSpec", "TARGETS", "emit",
           "manifest", "manipulator_functions", "manipulator_simulation", "preamble",
           "quadrotor_functions", "render", "render_all", "tree_functions"]
