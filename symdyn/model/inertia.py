"""Inertial quantities of a link: inertia about the frame origin and the pseudo-inertia.

Inertia tensors are given about the COM in link-frame axes; everything here is formed from
them by the parallel-axis theorem.
"""
from __future__ import annotations

import numpy as np
import sympy


def parallel_axis(inertia, mass, offset) -> sympy.Matrix:
    """I_p = I_c + m (r^T r E - r r^T): a body's inertia about the point p from its inertia
    I_c about its centre of mass (3x3, kg m^2), its mass m (kg) and r = c - p (m, 3)."""
    r = sympy.Matrix(list(offset))
    if mass == 0 or not any(r):
        return sympy.Matrix(inertia)
    return sympy.Matrix(inertia) + mass * ((r.T * r)[0, 0] * sympy.eye(3) - r * r.T)


def inertia_about_origin(link) -> sympy.Matrix:
    """I_o = I_c + m (r^T r E - r r^T), the inertia about the link frame's origin (3x3)."""
    return parallel_axis(link.inertia_matrix, link.mass, link.com)


def combined_body(parts) -> tuple:
    """(mass, com, inertia about the com) of rigidly joined bodies, all in one frame.

    ``parts`` are ``(mass, com, inertia)`` with com a 3x1 matrix (m) and inertia about that
    com in the frame's axes (kg m^2):  m = sum m_k,  c = sum m_k c_k / m,
    I = sum (I_k + m_k (r_k^T r_k E - r_k r_k^T)) with r_k = c_k - c (parallel-axis theorem).
    Entries are expanded; a massless set has its com at the origin and its tensors summed.
    """
    mass = sum((m for m, _, _ in parts), sympy.Integer(0))
    if mass == 0:
        return mass, (0, 0, 0), sum((t for _, _, t in parts),
                                    sympy.zeros(3, 3)).applyfunc(sympy.expand)
    centre = sum((m * c for m, c, _ in parts), sympy.zeros(3, 1)) / mass
    total = sympy.zeros(3, 3)
    for m, c, tensor in parts:
        total += parallel_axis(tensor, m, c - centre)
    return mass, tuple(sympy.expand(v) for v in centre), total.applyfunc(sympy.expand)


def pseudo_inertia(link) -> sympy.Matrix:
    """The 4x4 pseudo-inertia J = ∫ rbar rbar^T dm about the link frame origin.

    J = [[tr(I_o)/2 E - I_o, m r], [m r^T, m]], so that the kinetic energy of the link is
    1/2 Tr(dT J dT^T) with dT the time derivative of ^0T_i.  Entries are expanded, so
    parameters written in terms of first moments and origin inertias (c = MX/M, ...) come
    back as those symbols, free of divisions.
    """
    origin = inertia_about_origin(link)
    first_moment = link.mass * sympy.Matrix(link.com)
    upper = origin.trace() / 2 * sympy.eye(3) - origin
    matrix = upper.row_join(first_moment).col_join(first_moment.T.row_join(
        sympy.Matrix([[link.mass]])))          # SymPy's BlockMatrix: the same, slowly
    return matrix.applyfunc(sympy.expand)


def _numeric_tensor(inertia) -> np.ndarray | None:
    """The float 3x3 array of a tensor without free symbols, or None."""
    entries = list(inertia) if not isinstance(inertia, (list, tuple)) else \
        [e for row in inertia for e in row]
    try:
        return np.array([float(e) for e in entries], dtype=float).reshape(3, 3)
    except TypeError:                      # free symbols: it cannot be judged
        if any(sympy.sympify(e).free_symbols for e in entries):
            return None
        raise


def inertia_problem(inertia: sympy.Matrix) -> str | None:
    """Why a numeric 3x3 inertia tensor about the COM cannot be a body's, or None: the
    error of :func:`judge_inertia` (no symmetry to 1e-12 of its largest entry, or a
    principal moment clearly negative).  A tensor with free symbols gives None."""
    return judge_inertia(inertia)[0]


#: a tensor indefinite by at most this fraction of the scale of the body it belongs to
#: (rounding in a file: TIAGo's antenna has moments -3.5e-8 kg m^2 on a base of about 1) is
#: loaded with a warning; beyond it, it is an error
NEARLY_SEMIDEFINITE = 1e-6


def inertia_scale(inertia) -> float:
    """The largest principal moment of a numeric tensor (kg m^2), 0 for a symbolic one."""
    matrix = _numeric_tensor(inertia)
    if matrix is None:
        return 0.0
    return float(max(0.0, np.linalg.eigvalsh((matrix + matrix.T) / 2).max()))


def judge_inertia(inertia, body_scale: float | None = None) -> tuple:
    """Whether a numeric 3x3 inertia tensor about the COM can be a body's: the one place
    where the readers' inertia checks live.

    Returns ``(error, warning)``, each a one-line message or None:

    - not symmetric (1e-12 of its largest entry), or with a principal moment below
      -1e-6 of ``scale``: an *error* (clearly not a body);
    - indefinite by less than that (rounding in the file): a *warning* saying by how much;
    - breaking the triangle inequality (:func:`triangle_excess`; published data sets do):
      a *warning*.

    ``scale`` is the larger of the tensor's own largest principal moment and
    ``body_scale``, the largest principal moment of the body it is folded into (kg m^2;
    a URDF link merged into a chain body), so a nearly massless part may be indefinite by
    round-off of the body it belongs to, not of itself.  A tensor with free symbols cannot
    be judged: ``(None, None)``.

    Raises
    ------
    ValueError
        When the entries are too large to be checked in doubles.
    """
    matrix = _numeric_tensor(inertia)
    if matrix is None:
        return None, None
    if not np.isfinite(matrix).all():
        raise ValueError("inertia entries beyond the range of doubles")
    tolerance = 1e-12 * max(1.0, float(np.abs(matrix).max()))
    if np.abs(matrix - matrix.T).max() > tolerance:
        return f"inertia tensor is not symmetric ({matrix.tolist()})", None
    principal = np.linalg.eigvalsh(matrix)
    if principal.min() >= -tolerance:
        excess = triangle_excess(inertia)
        return None, None if excess is None else triangle_message(*excess)
    scale = max(float(principal.max()), body_scale or 0.0)
    moments = ", ".join(f"{p:.6g}" for p in principal)
    if principal.min() < -NEARLY_SEMIDEFINITE * scale:
        ratio = (f", the smallest {principal.min() / scale:.3g} times {scale:.3g} kg m^2, "
                 f"the largest moment of it or of its body (rounding allows "
                 f"-{NEARLY_SEMIDEFINITE:g} times)" if scale > 0 else "")
        return (f"inertia tensor is not positive semidefinite: principal moments {moments} "
                f"kg m^2{ratio}: not a body's"), None
    return None, (f"inertia tensor is indefinite by {-principal.min():.3g} kg m^2 (principal "
                  f"moments {moments}), within {NEARLY_SEMIDEFINITE:g} of the body's largest "
                  f"moment {scale:.3g} kg m^2: rounding in the file")


def triangle_excess(inertia: sympy.Matrix) -> tuple | None:
    """How far a numeric inertia tensor about the COM breaks the triangle inequality.

    A rigid body's principal moments satisfy I_a <= I_b + I_c for each of them (I_a =
    ∫ (y^2 + z^2) dm and so on); published parameter sets do not always (Corke's Puma 560
    link 1 has only I_yy = 0.35 kg m^2).  Slack: 1e-12 of the largest entry.

    Returns
    -------
    tuple or None
        ``(excess, principal)``: the amount (kg m^2) by which the largest principal moment
        exceeds the sum of the other two, and the principal moments in ascending order; None
        when the inequality holds or the tensor has free symbols.
    """
    matrix = _numeric_tensor(inertia)
    if matrix is None:
        return None
    scale = max(1.0, float(np.abs(matrix).max()))
    principal = np.linalg.eigvalsh((matrix + matrix.T) / 2)
    excess = float(principal[2] - principal[0] - principal[1])
    if excess <= 1e-12 * scale:
        return None
    return excess, tuple(float(p) for p in principal)


def triangle_message(excess: float, principal: tuple) -> str:
    """One line saying how far a tensor breaks the triangle inequality."""
    moments = ", ".join(f"{p:.6g}" for p in principal)
    share = excess / principal[2] if principal[2] > 0 else 1.0
    return (f"inertia breaks the triangle inequality: principal moments ({moments}) kg m^2, "
            f"the largest exceeds the sum of the other two by {excess:.6g} kg m^2 "
            f"({100 * share:.3g} % of it)")
