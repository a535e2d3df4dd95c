"""Composite pseudo-inertias as straight-line program values, shared by the chain's
composite programs (:mod:`symdyn.programs.composite`) and the tree's CRBA
(:mod:`symdyn.programs.tree_dynamics`).

A composite of bodies in one frame is kept as its second moments
Sigma = tr(J)/2 1 - J about the frame's origin (3x3 symmetric, nested lists), its first
moment h = m c (3) and its mass m: the pseudo-inertia [[Sigma, h], [h^T, m]].  Moving it by
T = (R, p) gives T P T^T: Sigma' = R Sigma R^T + R h p^T + p (R h)^T + m p p^T,
h' = R h + m p; composites in one frame add entry by entry.
"""
from __future__ import annotations

import sympy


class Composite:
    """Composite pseudo-inertia of links k..n in body frame k: second moments ``sigma``
    (3x3 symmetric, nested lists), first moment ``moment`` (3) and ``mass``."""

    def __init__(self, sigma, moment, mass):
        self.sigma, self.moment, self.mass = sigma, moment, mass


def second_moments_of(inertia):
    """Second moments Sigma = tr(J)/2 1 - J of an inertia J about the origin."""
    half = inertia.trace() / 2
    return [[(half if a == b else 0) - inertia[a, b] for b in range(3)] for a in range(3)]


def double_angle_rotation(program, joint, sigma):
    """Rz(q) Sigma Rz(q)^T by the double angle (cos 2q, sin 2q): with a = (S_xx + S_yy)/2,
    d = (S_xx - S_yy)/2 and e = d cos 2q - S_xy sin 2q, S'_xx = a + e, S'_yy = a - e,
    S'_xy = d sin 2q + S_xy cos 2q, (S'_xz, S'_yz) = Rz(q) (S_xz, S_yz): 10
    multiplications and 8 additions instead of 18 and 9 (the sums and halves of a constant
    Sigma fold)."""
    c, s = joint
    double_cos = program.name(c * c - s * s)
    double_sin = program.name(2 * c * s)
    half_sum = program.name((sigma[0][0] + sigma[1][1]) / 2)
    half_difference = program.name((sigma[0][0] - sigma[1][1]) / 2)
    excess = program.name(half_difference * double_cos - sigma[0][1] * double_sin)
    xy = program.name(half_difference * double_sin + sigma[0][1] * double_cos)
    xz = program.name(c * sigma[0][2] - s * sigma[1][2])
    yz = program.name(s * sigma[0][2] + c * sigma[1][2])
    return [[program.name(half_sum + excess), xy, xz],
            [xy, program.name(half_sum - excess), yz],
            [xz, yz, sigma[2][2]]]


def composite_to_parent(vectors, frames, k, composite, second_moments=True, double_angle=False):
    """T P T^T for T = ^{k-1}T_k: the composite of links k..n moved into frame k-1 (the
    joint's rotation of Sigma by :func:`double_angle_rotation` with ``double_angle``)."""
    program = vectors.program
    mass = composite.mass
    moment = vectors.to_parent(frames, k, composite.moment)
    offset = frames.offsets[k]
    moved = vectors.add(moment, [mass * x for x in offset])
    if not second_moments:
        return Composite(None, moved, mass)
    sigma = composite.sigma
    joint = frames.joint[k]
    if joint is not None and double_angle:
        sigma = double_angle_rotation(program, joint, sigma)
    elif joint is not None:                      # Rz(q) Sigma Rz(q)^T, upper triangle
        c, s = joint
        first = [[program.name(c * sigma[0][b] - s * sigma[1][b]) for b in range(3)],
                 [program.name(s * sigma[0][b] + c * sigma[1][b]) for b in range(3)],
                 list(sigma[2])]
        rotated = [[None] * 3 for _ in range(3)]
        for a in range(3):
            rotated[a][0] = first[a][0] * c - first[a][1] * s
            rotated[a][1] = first[a][0] * s + first[a][1] * c
            rotated[a][2] = first[a][2]
        sigma = [[program.name(rotated[min(a, b)][max(a, b)]) for b in range(3)]
                 for a in range(3)]
    rotation = frames.rotations[k]
    constant = [[program.name(sum((rotation[a, c] * sigma[c][d] for c in range(3)),
                                  sympy.Integer(0))) for d in range(3)] for a in range(3)]
    result = [[None] * 3 for _ in range(3)]
    for a in range(3):
        for b in range(a, 3):
            value = sum((constant[a][d] * rotation[b, d] for d in range(3)), sympy.Integer(0))
            value += moment[a] * offset[b] + offset[a] * moment[b] + mass * offset[a] * offset[b]
            result[a][b] = result[b][a] = program.name(value)
    return Composite(result, moved, mass)


def add_composites(vectors, first, second):
    """The composite of two composites (all in one frame): second moments, first moments
    and masses add."""
    program = vectors.program
    sigma = None
    if first.sigma is not None:
        sigma = [[None] * 3 for _ in range(3)]
        for a in range(3):
            for b in range(a, 3):
                sigma[a][b] = sigma[b][a] = program.name(first.sigma[a][b]
                                                         + second.sigma[a][b])
    return Composite(sigma, vectors.add(first.moment, second.moment),
                      program.name(first.mass + second.mass))


def inertia_of_second_moments(sigma):
    """J = tr(Sigma) 1 - Sigma (nested lists), diagonal entries as sums of two moments."""
    inertia = [[-sigma[a][b] for b in range(3)] for a in range(3)]
    inertia[0][0] = sigma[1][1] + sigma[2][2]
    inertia[1][1] = sigma[0][0] + sigma[2][2]
    inertia[2][2] = sigma[0][0] + sigma[1][1]
    return inertia
