"""The textbook Euler–Lagrange derivation in plain SymPy: the baseline of derivation speed.

What a user writes from Fu, Gonzalez & Lee (*Robotics: Control, Sensing, Vision and
Intelligence*, 1987, §3.2), with SymPy's own matrix products and nothing of symdyn's
derivation (no shared factors, no frame change, no exact-number rules, no simplification):

    ^{i-1}A_i = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)           (standard DH)
    ^{i-1}A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i + q_i) Tz(d_i)    (modified DH)
    U_ij  = ^0T_{j-1} Q_j ^{j-1}T_i                     (j <= i; zero for j > i)
    U_ijk = ^0T_{j-1} Q_j ^{j-1}T_{k-1} Q_k ^{k-1}T_i   (j <= k <= i; symmetric in j, k)
    M_ij  = sum_{k >= max(i, j)} Tr(U_kj J_k U_ki^T)   (+ rotor inertia G^2 I_m on M_ii)
    h_ikm = sum_{j >= max(i, k, m)} Tr(U_jkm J_j U_ji^T),   C_ik = sum_m h_ikm dq_m
    g_i   = - sum_{j >= i} m_j g0^T U_ji rbar_j

(prismatic joints: q_i adds to d_i, Q_i the translation generator; for modified DH the
joint frame ^0B_j = ^0T_{j-1} Rx(alpha_{j-1}) Tx(a_{j-1}) replaces ^0T_{j-1}).  J_k is the
pseudo-inertia about frame k's origin, g0 = [g; 0], rbar_k the homogeneous centre of mass.
It derives M, C and g only (no τ, code, derivatives): the least a user needs to simulate.
"""
from __future__ import annotations

import sympy

from ..errors import SymdynError
from ..model.robot import Robot


def _rotation(axis: str, angle) -> sympy.Matrix:
    c, s = sympy.cos(angle), sympy.sin(angle)
    if axis == "x":
        return sympy.Matrix([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])
    return sympy.Matrix([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def _translation(axis: str, length) -> sympy.Matrix:
    matrix = sympy.eye(4)
    matrix["xyz".index(axis), 3] = length
    return matrix


def _pseudo_inertia(link) -> sympy.Matrix:
    """J = [[tr(I_o)/2 E - I_o, m r], [m r^T, m]] with I_o the inertia about the frame's
    origin (parallel axes from the tensor about the centre of mass)."""
    xx, yy, zz, xy, xz, yz = link.inertia
    centre = sympy.Matrix(link.com)
    about_origin = (sympy.Matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
                    + link.mass * ((centre.T * centre)[0, 0] * sympy.eye(3)
                                   - centre * centre.T))
    upper = about_origin.trace() / 2 * sympy.eye(3) - about_origin
    moment = link.mass * centre
    return sympy.Matrix(sympy.BlockMatrix([[upper, moment],
                                           [moment.T, sympy.Matrix([[link.mass]])]]))


def _check(robot) -> None:
    if not isinstance(robot, Robot):
        raise SymdynError(f"{robot.name}: the textbook Lagrangian is for DH manipulators")
    for number, link in enumerate(robot.links, 1):
        if link.is_general or link.mimic is not None:
            raise SymdynError(f"{robot.name}: link {number} is a general joint frame or a "
                              "mimic joint; the textbook Lagrangian takes DH rows only")
    if robot.base is not None or robot.tool is not None:
        raise SymdynError(f"{robot.name}: base/tool transforms are not in the textbook form")


def _link_transforms(robot, q) -> tuple:
    """Per link: A_i (^{i-1}T_i), F_i (the fixed part before the joint in modified DH, else
    I) and F_i^-1."""
    modified = robot.convention == "modified"
    local, before, undo = [], [], []
    for link, angle in zip(robot.links, q):
        theta = link.theta + (angle if link.is_revolute else 0)
        d = link.d + (0 if link.is_revolute else angle)
        motion = _rotation("z", theta) * _translation("z", d)
        fixed = _translation("x", link.a) * _rotation("x", link.alpha)
        before.append(fixed if modified else sympy.eye(4))
        undo.append(_rotation("x", -link.alpha) * _translation("x", -link.a) if modified
                    else sympy.eye(4))
        local.append(fixed * motion if modified else motion * fixed)
    return local, before, undo


def _generators(robot) -> list:
    """Q_j per joint: the derivative of its motion by its variable, as a left factor."""
    generators = []
    for link in robot.links:
        generator = sympy.zeros(4, 4)
        if link.is_revolute:
            generator[0, 1], generator[1, 0] = -1, 1
        else:
            generator[2, 3] = 1
        generators.append(generator)
    return generators


def _frame_derivatives(robot, q) -> tuple:
    """U_ij = d ^0T_i / dq_j and U_ijk = d^2 ^0T_i / dq_j dq_k (dicts keyed by (i, j) and
    (i, j, k), links 1-based, joints 0-based)."""
    n = robot.dof
    local, before, undo = _link_transforms(robot, q)
    frames = [sympy.eye(4)]                        # ^0T_i
    for matrix in local:
        frames.append(frames[-1] * matrix)

    def between(j, i):                             # ^jT_i
        product = sympy.eye(4)
        for matrix in local[j:i]:
            product = product * matrix
        return product

    generators = _generators(robot)
    joint = [frames[j] * before[j] for j in range(n)]          # ^0B_{j+1}
    # joint j (0-based) moves the frames after it: ^0T_i = ^0B_j Z_j P_j ^jT_i
    # and ^0B_j^-1 ^0T_i = F_j^-1 ^{j-1}T_i (i >= j), so U_ij = ^0B_j Q_j F_j^-1 ^{j-1}T_i
    rest = [[undo[j] * between(j, i) if i >= j else None for i in range(n + 1)]
            for j in range(n)]
    derivative = {(i, j): joint[j] * generators[j] * rest[j][i]
                  for i in range(1, n + 1) for j in range(i)}
    second = {}
    for i in range(1, n + 1):
        for j in range(i):
            for k in range(j, i):
                value = (joint[j] * generators[j] * rest[j][k] * before[k] * generators[k]
                         * rest[k][i])
                second[(i, j, k)] = second[(i, k, j)] = value
    return derivative, second


def _mass_matrix(robot, derivative, pseudo) -> sympy.Matrix:
    """M_ij = sum_k tr(U_kj J_k U_ki^T), plus the motors' reflected inertia."""
    n = robot.dof
    mass = sympy.zeros(n, n)
    for i in range(n):
        for j in range(i, n):
            mass[i, j] = mass[j, i] = sum(
                ((derivative[(k, j)] * pseudo[k - 1] * derivative[(k, i)].T).trace()
                 for k in range(max(i, j) + 1, n + 1)), sympy.Integer(0))
        link = robot.links[i]
        mass[i, i] += link.motor_inertia * link.gear_ratio ** 2
    return mass


def _coriolis_matrix(robot, dq, derivative, second, pseudo) -> sympy.Matrix:
    """C_ik = sum_m dq_m sum_j tr(U_jkm J_j U_ji^T)."""
    n = robot.dof
    coriolis = sympy.zeros(n, n)
    for i in range(n):
        for k in range(n):
            coriolis[i, k] = sum(
                (dq[m] * (second[(j, k, m)] * pseudo[j - 1] * derivative[(j, i)].T).trace()
                 for m in range(n) for j in range(max(i, k, m) + 1, n + 1)),
                sympy.Integer(0))
    return coriolis


def _gravity_vector(robot, derivative) -> sympy.Matrix:
    """g_i = -sum_j m_j g^T U_ji r_j."""
    n = robot.dof
    gravity_vector = sympy.Matrix([*robot.gravity, 0]).T
    gravity = sympy.zeros(n, 1)
    for i in range(n):
        gravity[i] = -sum(((robot.links[j - 1].mass * gravity_vector * derivative[(j, i)]
                            * sympy.Matrix([*robot.links[j - 1].com, 1]))[0, 0]
                           for j in range(i + 1, n + 1)), sympy.Integer(0))
    return gravity


def naive_lagrangian(robot, real: bool = True) -> dict:
    """M (n x n), C (n x n, Christoffel form) and g (n x 1) of a DH manipulator by the
    textbook U_ij sums above, as SymPy matrices in ``q1..qn``, ``dq1..dqn``.

    ``real``: the joint symbols are declared real, as symdyn's are; plain
    ``sympy.symbols`` (``real=False``) give the same expressions, entry for entry, about
    three times slower (SymPy's assumption queries on symbols it knows nothing of, measured
    on the Puma 560: 8.4 against 2.8 CPU s).

    Returns
    -------
    dict
        ``{"q": [...], "dq": [...], "M": Matrix, "C": Matrix, "g": Matrix}``.
    """
    _check(robot)
    n = robot.dof
    assumptions = {"real": True} if real else {}
    q = sympy.symbols(f"q1:{n + 1}", **assumptions)
    dq = sympy.symbols(f"dq1:{n + 1}", **assumptions)
    derivative, second = _frame_derivatives(robot, q)
    pseudo = [_pseudo_inertia(link) for link in robot.links]
    return {"q": list(q), "dq": list(dq), "M": _mass_matrix(robot, derivative, pseudo),
            "C": _coriolis_matrix(robot, dq, derivative, second, pseudo),
            "g": _gravity_vector(robot, derivative)}
