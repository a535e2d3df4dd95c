"""Symbolic equations of motion: DH kinematics, the three manipulator derivations
(matrix Euler–Lagrange, Jacobian Lagrangian, Newton–Euler), the quadrotor's Newton–Euler
model, exact trigonometric rewriting and fast differentiation of expression DAGs.
Imports ``symdyn.model``.

Importing it installs :mod:`.float_facts` (a new SymPy ``Float`` gets its facts from a
table instead of deducing them; nothing computed changes)."""
from .. import registry
from . import float_facts
from .derivation import METHODS, derive, derive_manipulator
from .equations import EquationsOfMotion
from .quadrotor import QuadrotorModel, derive_quadrotor
from .tree import TreeEquations, derive_tree


def _derive_quadrotor(model, method="lagrange", show_progress=False):
    """The quadrotor is derived by Newton–Euler on its body whatever ``method`` says."""
    return derive_quadrotor(model)


float_facts.install()
registry.register("manipulator", derive=derive_manipulator)
registry.register("quadrotor", derive=_derive_quadrotor)
registry.register("tree", derive=derive_tree)

__all__ = ["EquationsOfMotion", "METHODS", "QuadrotorModel", "TreeEquations", "derive", "derive_manipulator",
           "derive_quadrotor", "derive_tree"]
