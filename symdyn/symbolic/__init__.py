"""Symbolic equations of motion: DH kinematics, the three manipulator derivations
(matrix Euler–Lagrange, Jacobian Lagrangian, Newton–Euler), the quadrotor's Newton–Euler
model, exact trigonometric rewriting and fast differentiation of expression DAGs.
Imports ``symdyn.model``.

While symdyn derives, optimises and emits, :mod:`.scope` holds :mod:`.float_facts` in
place (a new SymPy ``Float`` gets its facts from a table instead of deducing them) and
:mod:`.collection`'s thresholds (the garbage collector's youngest generation examined less
often); nothing computed changes, and importing them changes nothing."""
from .. import registry
from .derivation import METHODS, derive, derive_manipulator
from .equations import EquationsOfMotion
from .quadrotor import QuadrotorModel, derive_quadrotor
from .tree import TreeEquations, derive_tree


def _derive_quadrotor(model, method="lagrange", show_progress=False):
    """The quadrotor is derived by Newton–Euler on its body whatever ``method`` says."""
    return derive_quadrotor(model)


registry.register("manipulator", derive=derive_manipulator)
registry.register("quadrotor", derive=_derive_quadrotor)
registry.register("tree", derive=derive_tree)

__all__ = ["EquationsOfMotion", "METHODS", "QuadrotorModel", "TreeEquations", "derive", "derive_manipulator",
           "derive_quadrotor", "derive_tree"]
