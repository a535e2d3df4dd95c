"""A rotor fixed to a body of a kinematic tree (aerial manipulators): where it is, which way
it pushes, and its thrust and drag coefficients.

Sign convention
---------------
Rotor i spins at omega_i >= 0 (rad/s) about its unit axis a_i; ``spin = +1`` when its
angular velocity is +omega_i a_i (counter-clockwise seen from the tip of a_i), ``-1`` when
it is -omega_i a_i.  It exerts on its body, at its position p_i, the wrench

    force   f_i = k_f omega_i^2 a_i                        (N)
    moment  n_i = -spin_i k_m omega_i^2 a_i                (N m, the drag reaction)

so a counter-clockwise rotor turns its body clockwise.  The quadrotor kind's
``rotor_directions`` are the signs of the reaction moment about body z
(:mod:`symdyn.model.quadrotor`): ``rotor_directions[i] = -spin_i`` for a rotor with
a_i = e_z.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy

from .exact import exact_numbers
from .joints import unit_axis


@dataclass(frozen=True)
class Rotor:
    """One rotor, fixed to body ``body`` of a tree.

    Attributes
    ----------
    body : int
        The body it is fixed to, as :attr:`symdyn.model.joints.Frame.link`: 0 the base
        body, k link k (1-based).
    position : tuple of 3 sympy.Expr
        Its centre in the body's frame (m).
    axis : tuple of 3 sympy.Expr
        The thrust direction in the body's frame, scaled to unit length as a joint
        axis (:func:`symdyn.model.joints.unit_axis`).
    thrust_coefficient : sympy.Expr
        k_f (N s^2): thrust k_f omega^2.
    drag_coefficient : sympy.Expr
        k_m (N m s^2): reaction moment k_m omega^2.
    spin : int
        +1 or -1 (module docstring).
    name : str
    """

    body: int
    position: tuple
    axis: tuple
    thrust_coefficient: sympy.Expr
    drag_coefficient: sympy.Expr
    spin: int = 1
    name: str = "rotor"

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "body", int(self.body))
        set_(self, "position", tuple(exact_numbers(x) for x in self.position))
        if len(self.axis) != 3:
            raise ValueError(f"rotor {self.name!r}: the axis is a 3-vector")
        axis = tuple(exact_numbers(x) for x in self.axis)
        if sympy.simplify(sum(x * x for x in axis) - 1) != 0:    # exact unit axes stay
            axis = unit_axis(axis)                               # (sin(pi/9), ...)
        set_(self, "axis", axis)
        set_(self, "thrust_coefficient", exact_numbers(self.thrust_coefficient))
        set_(self, "drag_coefficient", exact_numbers(self.drag_coefficient))
        if len(self.position) != 3 or len(self.axis) != 3:
            raise ValueError(f"rotor {self.name!r}: position and axis are 3-vectors")
        if self.spin not in (1, -1):
            raise ValueError(f"rotor {self.name!r}: spin is +1 or -1, not {self.spin!r}")

    def expressions(self) -> tuple:
        return (*self.position, *self.axis, self.thrust_coefficient, self.drag_coefficient)

    def substitute(self, function) -> "Rotor":
        return Rotor(self.body, tuple(function(x) for x in self.position),
                     tuple(function(x) for x in self.axis), function(self.thrust_coefficient),
                     function(self.drag_coefficient), self.spin, self.name)


__all__ = ["Rotor"]
