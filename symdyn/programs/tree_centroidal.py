"""Centroidal quantities of a floating-base tree as straight-line programs, in Pinocchio's
conventions (``computeCentroidalMap``, ``computeCentroidalMapTimeVariation``, ``ccrba``):
rows (linear, angular), about the centre of mass G, in world axes.

From the base rows of M
-----------------------
On a floating base the first six rows of the joint-space inertia M (CRBA,
:func:`symdyn.programs.tree_dynamics.crba_program`) are the spatial momentum of the whole
tree about the base origin in base axes: (l, n) = M[0:6, :] v (Wensing & Orin, 2016).
With the base composite's first moment h = M[3:6, 0:3] read off its skew block and the
total mass m = M[0, 0], the centre of mass in base axes is c = h / m, and the momentum
about G in world axes is

    A_G = [[R, 0], [0, R]] [[1, 0], [-[c]x, 1]] M[0:6, :]          (6, nv)

with R the base rotation (quaternion).  The rate of that momentum at a = 0 without
gravity, the drift A'_G v, is the same transform applied to the base wrench of the RNEA at
(q, v, a = 0) without gravity or friction (the total wrench needed to move every body at
a = 0, about the base origin in base axes): one wrench is carried by the instantaneous
transform.  The centroidal inertia (``data.Ig``) is [[m 1, 0], [0, R J_G R^T]] with
J_G = M[3:6, 3:6] - (|h|^2 1 - h h^T) / m, the rotational inertia about G.  Exact zeros
of M (the base block's, two branches') fold away.

A fixed base is not handled (its momentum about the world origin needs the CRBA's
transmission carried past the root links): :func:`centroidal_map_program` refuses it.
"""
from __future__ import annotations

import sympy

from ..errors import SymdynError
from .body_frames import NamedVectors
from .program import Program
from .tree_bodies import tree_bodies
from .tree_dynamics import rnea_program

ZERO = sympy.Integer(0)


class _BaseToCentroid:
    """The rotation R, the centre of mass c (base axes) and 1/m of a floating tree, named
    in ``program`` from the entries of M, and the force transform of a base wrench to G
    in world axes."""

    def __init__(self, robot, q, mass_matrix, program: Program):
        if not robot.floating:
            raise SymdynError(f"{robot.name}: the centroidal quantities are emitted for a "
                              "floating base only (a fixed base is not yet supported)")
        self.vectors = NamedVectors(program)
        self.program = program
        rotation = tree_bodies(robot, q).base_rotation
        self.rotation = [program.vector(list(rotation[a, :])) for a in range(3)]
        self.mass = mass_matrix[0, 0]
        self.inverse_mass = program.name(1 / self.mass)
        self.moment = [mass_matrix[5, 1], mass_matrix[3, 2], mass_matrix[4, 0]]
        self.center = program.vector([x * self.inverse_mass for x in self.moment])

    def turn(self, vector) -> list:
        return self.vectors.name([sum((self.rotation[a][c] * vector[c] for c in range(3)),
                                      ZERO) for a in range(3)])

    def wrench(self, force, moment) -> list:
        """(R f, R (n - c x f)): a wrench about the base origin in base axes, about G in
        world axes."""
        shifted = self.vectors.add(moment, [-x for x in self.vectors.cross(self.center,
                                                                            force)])
        return [*self.turn(force), *self.turn(shifted)]


def centroidal_map_program(robot, q, mass_matrix, program: Program):
    """A_G(q) (6 x nv, row-major) from M (the CRBA's, named in its own program).

    Returns
    -------
    list of sympy.Expr
        6 nv entries, rows (linear momentum, angular momentum about G), world axes.
    """
    transform = _BaseToCentroid(robot, q, mass_matrix, program)
    columns = [transform.wrench([mass_matrix[i, j] for i in range(3)],
                                [mass_matrix[i, j] for i in range(3, 6)])
               for j in range(robot.nv)]
    return [columns[j][i] for i in range(6) for j in range(robot.nv)]


def centroidal_drift_program(robot, q, v, mass_matrix, program: Program):
    """A'_G(q, v) v (6 entries): the base wrench of the RNEA at a = 0 without gravity or
    friction, about G in world axes."""
    transform = _BaseToCentroid(robot, q, mass_matrix, program)
    _, torques = rnea_program(robot, q, v, [ZERO] * robot.nv, with_gravity=False,
                              with_friction=False, program=program)
    return transform.wrench(torques[0:3], torques[3:6])


def centroidal_inertia_program(robot, q, mass_matrix, program: Program):
    """I_G(q) (6 x 6, row-major): [[m 1, 0], [0, R J_G R^T]], J_G about G."""
    transform = _BaseToCentroid(robot, q, mass_matrix, program)
    h, inverse = transform.moment, transform.inverse_mass
    square = sum((x * x for x in h), ZERO)
    about_center = [[program.name(mass_matrix[3 + a, 3 + b]
                                  - ((square if a == b else ZERO) - h[a] * h[b]) * inverse)
                     for b in range(3)] for a in range(3)]
    rotation = transform.rotation
    turned = [[program.name(sum((rotation[a][c] * about_center[c][b] for c in range(3)),
                                ZERO)) for b in range(3)] for a in range(3)]
    world = [[program.name(sum((turned[a][c] * rotation[b][c] for c in range(3)), ZERO))
              for b in range(3)] for a in range(3)]
    matrix = [[ZERO] * 6 for _ in range(6)]
    for a in range(3):
        matrix[a][a] = transform.mass
        for b in range(3):
            matrix[3 + a][3 + b] = world[min(a, b)][max(a, b)]
    return [entry for row in matrix for entry in row]


__all__ = ["centroidal_drift_program", "centroidal_inertia_program",
           "centroidal_map_program"]
