"""The Euler–Lagrange M(q) and g(q) as straight-line programs, by composite pseudo-inertias.

The matrix form sums over links, M_ij = sum_{k >= max(i,j)} Tr(U_kj J_k U_ki^T) and
g_i = -sum_{j >= i} m_j g0^T U_ji rbar_j.  Written in the body frames of
:mod:`symdyn.derivation.newton_euler_program` (body frame j moves with joint j about or
along its z axis, ^0T_k = W_j ^jT_k, dW_j/dq_j = W_j Q_j), every term of a column shares
the factor Q_j ^jT_k, so the sums over k collapse into *composite* pseudo-inertias

    P^C_j = J_j + T_{j+1} P^C_{j+1} T_{j+1}^T        (links j..n, body frame j),

and, since a trace against a matrix with a zero last row ignores the leading W_i,

    M_ij = Tr(^iT_j Q_j P^C_j ^iT_j^T Q_i^T)          (i <= j).

Only the antisymmetric part K = F - F^T of F = Q_j P^C_j enters, and K transforms like a
spatial force (moment w, force u): u' = R u, w' = R w + p x R u for each step
^{i}T_{i+1} = (R, p) down the chain; M_ij is then w_z (revolute i) or u_z (prismatic i).
Starting values: revolute j, w = J^C e_z (J^C the composite inertia about the origin) and
u = e_z x h^C; prismatic j, w = h^C x e_z and u = m^C e_z, with h^C the composite first
moment and m^C the composite mass (the last column of P^C).  Likewise

    g_i = -gamma_i^T (Q_i [h^C_i; m^C_i])_{1..3},   gamma_i = ^0R_i^T g0,

i.e. g_i = gamma_x h_y - gamma_y h_x (revolute) or -gamma_z m (prismatic).  This is the
composite-rigid-body algorithm in the Lagrangian's own objects; its entries are checked
against the closed-form Lagrange M and g (1e-12) by the backend checks.
"""
from __future__ import annotations

import sympy

from ..codegen.program import Program
from .newton_euler_program import _Vectors, body_frames


class _Composite:
    """Composite pseudo-inertia of links k..n in body frame k: second moments ``sigma``
    (3x3 symmetric, nested lists), first moment ``moment`` (3) and ``mass``."""

    def __init__(self, sigma, moment, mass):
        self.sigma, self.moment, self.mass = sigma, moment, mass


def _sigma_of(inertia):
    """Second moments Sigma = tr(J)/2 1 - J of an inertia J about the origin."""
    half = inertia.trace() / 2
    return [[(half if a == b else 0) - inertia[a, b] for b in range(3)] for a in range(3)]


def _to_parent(vectors, frames, k, composite, second_moments=True):
    """T P T^T for T = ^{k-1}T_k: the composite of links k..n moved into frame k-1."""
    program = vectors.program
    mass = composite.mass
    moment = vectors.to_parent(frames, k, composite.moment)
    offset = frames.offsets[k]
    moved = vectors.add(moment, [mass * x for x in offset])
    if not second_moments:
        return _Composite(None, moved, mass)
    sigma = composite.sigma
    joint = frames.joint[k]
    if joint is not None:                        # Rz(q) Sigma Rz(q)^T, upper triangle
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
    return _Composite(result, moved, mass)


def _add(vectors, first, second):
    program = vectors.program
    sigma = None
    if first.sigma is not None:
        sigma = [[None] * 3 for _ in range(3)]
        for a in range(3):
            for b in range(a, 3):
                sigma[a][b] = sigma[b][a] = program.name(first.sigma[a][b]
                                                         + second.sigma[a][b])
    return _Composite(sigma, vectors.add(first.moment, second.moment),
                      program.name(first.mass + second.mass))


def _composites(robot, frames, vectors, second_moments=True):
    """P^C_k for k = n..1 (returned first to last)."""
    n = robot.dof
    composites = [None] * n
    for k in reversed(range(n)):
        own = _Composite(_sigma_of(frames.inertias[k]) if second_moments else None,
                         list(frames.first_moments[k]), frames.masses[k])
        if k + 1 < n:
            own = _add(vectors, own, _to_parent(vectors, frames, k + 1, composites[k + 1],
                                                second_moments))
        composites[k] = own
    return composites


def mass_matrix_program(robot, q, program: Program | None = None):
    """M(q) as a program.

    Returns
    -------
    program : Program
    entries : sympy.Matrix
        (n, n) symmetric, in terms of the program's symbols, motor inertia included.
    """
    n = robot.dof
    program = program or Program(reserved=list(q))
    vectors = _Vectors(program)
    frames = body_frames(robot, q)
    composites = _composites(robot, frames, vectors)
    matrix = sympy.zeros(n, n)
    for j in range(n):
        composite = composites[j]
        sigma, h, mass = composite.sigma, composite.moment, composite.mass
        if robot.links[j].is_revolute:
            moment = [-sigma[0][2], -sigma[1][2], sigma[0][0] + sigma[1][1]]
            force = [-h[1], h[0], sympy.Integer(0)]
        else:
            moment = [h[1], -h[0], sympy.Integer(0)]
            force = [sympy.Integer(0), sympy.Integer(0), mass]
        moment, force = vectors.name(moment), vectors.name(force)
        matrix[j, j] = (moment if robot.links[j].is_revolute else force)[2] \
            + robot.links[j].reflected_motor_inertia
        for i in reversed(range(j)):
            force_parent = vectors.to_parent(frames, i + 1, force)
            moment = vectors.add(vectors.to_parent(frames, i + 1, moment),
                                 vectors.cross(frames.offsets[i + 1], force_parent))
            force = force_parent
            value = (moment if robot.links[i].is_revolute else force)[2]
            matrix[i, j] = matrix[j, i] = value
    return program, matrix


def gravity_program(robot, q, program: Program | None = None):
    """g(q) = dV/dq as a program; returns the program and the n entries."""
    n = robot.dof
    program = program or Program(reserved=list(q))
    vectors = _Vectors(program)
    frames = body_frames(robot, q)
    composites = _composites(robot, frames, vectors, second_moments=False)
    gravity = list(robot.gravity)
    torques = []
    for i in range(n):
        gravity = vectors.to_child(frames, i, gravity)
        h, mass = composites[i].moment, composites[i].mass
        if robot.links[i].is_revolute:
            torques.append(gravity[0] * h[1] - gravity[1] * h[0])
        else:
            torques.append(-gravity[2] * mass)
    return program, torques
