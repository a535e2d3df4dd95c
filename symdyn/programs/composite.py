"""The Euler–Lagrange M(q) and g(q) as straight-line programs, by composite pseudo-inertias.

The matrix form sums over links, M_ij = sum_{k >= max(i,j)} Tr(U_kj J_k U_ki^T) and
g_i = -sum_{j >= i} m_j g0^T U_ji rbar_j.  Written in the body frames of
:mod:`symdyn.programs.body_frames` (body frame j moves with joint j about or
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

from ..model.mimic import coupling
from .body_frames import NamedVectors, body_frames
from .composite_inertia import (Composite, add_composites, composite_to_parent,
                                inertia_of_second_moments, second_moments_of)
from .program import Program


def _composites(robot, frames, vectors, second_moments=True):
    """P^C_k for k = n..1 (returned first to last)."""
    n = robot.dof
    composites = [None] * n
    for k in reversed(range(n)):
        own = Composite(second_moments_of(frames.inertias[k]) if second_moments else None,
                        list(frames.first_moments[k]), frames.masses[k])
        if k + 1 < n:
            moved = composite_to_parent(vectors, frames, k + 1, composites[k + 1],
                                        second_moments)
            own = add_composites(vectors, own, moved)
        composites[k] = own
    return composites


def mass_matrix_program(robot, q, program: Program | None = None):
    """M(q) as a program.

    Returns
    -------
    program : Program
    entries : sympy.Matrix
        (n, n) symmetric, in terms of the program's symbols, motor inertia included
        (mimic joints: G^T M G of the chain at q_full, :mod:`symdyn.model.mimic`).
    """
    program = program or Program(reserved=list(q))
    coupled = coupling(robot)
    if coupled is not None:
        program, matrix = mass_matrix_program(coupled.full, coupled.positions(q), program)
        return program, coupled.reduce_matrix(matrix)
    n = robot.dof
    vectors = NamedVectors(program)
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
    """g(q) = dV/dq as a program; returns the program and the n entries (mimic joints:
    G^T g of the chain at q_full)."""
    program = program or Program(reserved=list(q))
    coupled = coupling(robot)
    if coupled is not None:
        program, torques = gravity_program(coupled.full, coupled.positions(q), program)
        return program, list(coupled.reduce_vector(torques))
    n = robot.dof
    vectors = NamedVectors(program)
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


def _dot(u, v):
    return sum((a * b for a, b in zip(u, v)), sympy.Integer(0))


def _cross(u, v):
    return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]


def coriolis_program(robot, q, dq, program: Program | None = None):
    """C(q, dq) from the Christoffel symbols, as a program in world-frame spatial terms.

    With J_i(r) = dp/dq_i the velocity field of joint i at a point p of body j, the
    Christoffel sums Gamma_ikm = sum_j Tr(U_jkm J_j U_ji^T) give

        C_ik = sum_m Gamma_ikm dq_m = sum_{j >= max(i,k)} int J_i(r) . d/dt J_k(r) dm,

    and d/dt J_k(r) = (dS_k/dt field)(r) + s_k x dp/dt, with S_k = (s_k, o_k x s_k) the
    joint's unit twist at the world origin and dS_k/dt = V_k x S_k.  Per body j (mass m,
    first moment h and second moments Sigma about the world origin, twist V_j = (w, v)):

        int J_i . (Sdot field) dm = S_i^T I_j Sdot_k      (I_j the spatial inertia),
        int J_i . (c x dp/dt) dm  = S_i^T L_j c,
        L_j c = ( h x (c x v) - w x (Sigma c),  -(l x c) ),   l = m v + w x h,

    so both sums over bodies are *composite* (plain sums in the world frame), and, with
    F1 = I^C_m Sdot_m + L^C_m s_m, F2 = I^C_m S_m, F3 = L^C_m^T S_m for the composites of
    bodies m..n (Echeandia & Wensing's arrangement):

        C_im = S_i . F1 (i <= m),    C_mk = F2 . Sdot_k + F3 . s_k (k < m).

    The regrouped inertial parameters of the body frames are used (they leave M, hence
    C, unchanged).  Checked against the closed-form Christoffel C to 1e-12 by the tests.
    Mimic joints: G^T C(q_full, G dq) G (:mod:`symdyn.model.mimic`).
    """
    program = program or Program(reserved=[*q, *dq])
    coupled = coupling(robot)
    if coupled is not None:
        program, matrix = coriolis_program(coupled.full, coupled.positions(q),
                                           coupled.rates(dq), program)
        return program, coupled.reduce_matrix(matrix)
    motion = _world_motion(program, robot, body_frames(robot, q), dq)
    return program, _coriolis_matrix(program, robot.dof, *motion)


def _named(program: Program):
    def named(entries):
        return [program.name(e) for e in entries]
    return named


def _world_motion(program: Program, robot, frames, dq):
    """Forward pass in the world frame: per joint its axis s_k, unit twist S_k = (s_k,
    o_k x s_k) (revolute) or (0, s_k) (prismatic) and its rate dS_k/dt = V_k x S_k, and
    per body its world-frame body data (:func:`_world_body`); returns the four lists."""
    name, named = program.name, _named(program)
    zero = [sympy.Integer(0)] * 3
    rotation = [[sympy.Integer(int(a == b)) for b in range(3)] for a in range(3)]
    position = zero
    omega, velocity = zero, zero
    axes, twists, rates = [], [], []
    bodies = []
    for j, link in enumerate(robot.links):
        constant = frames.rotations[j]
        offset = frames.offsets[j]
        position = named([position[a] + _dot(rotation[a], offset) for a in range(3)])
        turned = [named([_dot(rotation[a], [constant[c, b] for c in range(3)])
                         for b in range(3)]) for a in range(3)]
        joint = frames.joint[j]
        if joint is not None:
            c, s = joint
            rotation = [[name(row[0] * c + row[1] * s), name(row[1] * c - row[0] * s), row[2]]
                        for row in turned]
        else:
            rotation = turned
        axis = [rotation[a][2] for a in range(3)]
        if link.is_revolute:
            twist = (axis, named(_cross(position, axis)))
        else:
            twist = (zero, axis)
        rate = (named(_cross(omega, twist[0])),
                named([x + y for x, y in zip(_cross(omega, twist[1]),
                                             _cross(velocity, twist[0]))]))
        omega = named([w + t * dq[j] for w, t in zip(omega, twist[0])])
        velocity = named([v + t * dq[j] for v, t in zip(velocity, twist[1])])
        axes.append(twist[0])
        twists.append(twist)
        rates.append(rate)
        bodies.append(_world_body(program, frames, j, rotation, position, omega, velocity))
    return axes, twists, rates, bodies


def _coriolis_matrix(program: Program, n: int, axes, twists, rates, bodies) -> sympy.Matrix:
    """Backward pass over the composites of bodies m..n: C_im = S_i . F1 (i <= m) and
    C_mk = F2 . Sdot_k + F3 . s_k (k < m), as in :func:`coriolis_program`."""
    named = _named(program)
    matrix = sympy.zeros(n, n)
    composite = None
    for m in reversed(range(n)):
        composite = bodies[m] if composite is None else _sum_bodies(program, composite,
                                                                     bodies[m])
        sigma, moment, mass, transfer, momentum = composite
        inertia = inertia_of_second_moments(sigma)

        def spatial_inertia(x, y):
            return (named([_dot(inertia[a], x) + c for a, c in enumerate(_cross(moment, y))]),
                    named([mass * y[a] + c for a, c in enumerate(_cross(x, moment))]))

        def transfer_map(c):
            return (named([_dot(transfer[a], c) for a in range(3)]),
                    named(_cross(c, momentum)))

        first = spatial_inertia(*rates[m])
        extra = transfer_map(axes[m])
        first = (named([x + y for x, y in zip(first[0], extra[0])]),
                 named([x + y for x, y in zip(first[1], extra[1])]))
        second = spatial_inertia(*twists[m])
        angular, linear = twists[m]
        third = named([sum((transfer[b][a] * angular[b] for b in range(3)),
                           sympy.Integer(0)) + c
                       for a, c in enumerate(_cross(momentum, linear))])
        for i in range(m + 1):
            matrix[i, m] = _dot(twists[i][0], first[0]) + _dot(twists[i][1], first[1])
        for k in range(m):
            matrix[m, k] = (_dot(second[0], rates[k][0]) + _dot(second[1], rates[k][1])
                            + _dot(third, axes[k]))
    return matrix


def _world_body(program, frames, j, rotation, position, omega, velocity):
    """(Sigma, h, m, T, l) of body j in world axes about the world origin: second and
    first moments, mass, T = (h.v) 1 - v h^T - [w x] Sigma and momentum l = m v + w x h."""
    name = program.name
    mass = frames.masses[j]
    local = second_moments_of(frames.inertias[j])
    turned = [[name(_dot(rotation[a], [local[c][b] for c in range(3)])) for b in range(3)]
              for a in range(3)]
    rotated_moment = [name(_dot(rotation[a], frames.first_moments[j])) for a in range(3)]
    sigma = [[None] * 3 for _ in range(3)]
    for a in range(3):
        for b in range(a, 3):
            value = (_dot(turned[a], rotation[b]) + rotated_moment[a] * position[b]
                     + position[a] * rotated_moment[b] + mass * position[a] * position[b])
            sigma[a][b] = sigma[b][a] = name(value)
    moment = [name(rotated_moment[a] + mass * position[a]) for a in range(3)]
    projection = name(_dot(moment, velocity))
    spin = [_cross(omega, [sigma[0][b], sigma[1][b], sigma[2][b]]) for b in range(3)]
    transfer = [[name((projection if a == b else 0) - velocity[a] * moment[b] - spin[b][a])
                 for b in range(3)] for a in range(3)]
    momentum = [name(mass * velocity[a] + c) for a, c in enumerate(_cross(omega, moment))]
    return sigma, moment, mass, transfer, momentum


def _sum_bodies(program, first, second):
    name = program.name
    sigma = [[name(first[0][a][b] + second[0][a][b]) for b in range(3)] for a in range(3)]
    moment = [name(x + y) for x, y in zip(first[1], second[1])]
    mass = name(first[2] + second[2])
    transfer = [[name(first[3][a][b] + second[3][a][b]) for b in range(3)] for a in range(3)]
    momentum = [name(x + y) for x, y in zip(first[4], second[4])]
    return sigma, moment, mass, transfer, momentum
