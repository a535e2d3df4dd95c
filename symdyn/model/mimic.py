"""Mimic joints: a joint whose position follows another joint of the chain,

    q_k = m_k q_j + o_k          (URDF ``<mimic joint="J" multiplier="m" offset="o"/>``),

so the robot has fewer generalised coordinates than joints.  A :class:`Link` with a
``mimic`` (:class:`Mimic`: the index of the driving link, multiplier and offset, exact
numbers) is such a joint; every other link is a coordinate.  Everything is reduced by one
affine map of the n independent coordinates q onto the N joints of the chain,

    q_full = G q + b,      v_full = G v,      a_full = G a        (G: N x n, b: N),

with G's row of a coordinate a unit row and the row of a mimic joint m_k e_j.  Because G
is constant, the reduced system is the projection of the full one (the robot with every
joint independent, :attr:`Coupling.full`):

    M_r = G^T M G,   h_r = G^T h,   g_r = G^T g,   tau_r = G^T tau_full,   C_r = G^T C G,

the last since the Christoffel symbols of M_r are those of M contracted with G in each
index, c^r_ijk = G_ai G_bj G_lk c_abl.  Forward kinematics is that of the full chain at
q_full.  :func:`coupling` gives the map; :func:`refuse_mimic` is the one line of the
functions that do not support mimic joints yet.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
import sympy

from ..errors import SymdynError
from .exact import exact_numbers


@dataclass(frozen=True)
class Mimic:
    """The relation q_k = multiplier q_joint + offset of a mimic joint.

    Attributes
    ----------
    joint : int
        Index (0-based, in ``robot.links``) of the driving link, itself a coordinate.
    multiplier : sympy.Expr
        Dimensionless (rad/rad, m/m, or m/rad between joint types).
    offset : sympy.Expr
        rad (revolute) or m (prismatic).
    name : str or None
        The driving joint's name, for messages.
    """

    joint: int
    multiplier: sympy.Expr = sympy.Integer(1)
    offset: sympy.Expr = sympy.Integer(0)
    name: str | None = None

    def __post_init__(self):
        if isinstance(self.joint, bool) or not isinstance(self.joint, int) or self.joint < 0:
            raise ValueError(f"a mimic joint's driving link must be a link index, got "
                             f"{self.joint!r}")
        object.__setattr__(self, "multiplier", exact_numbers(self.multiplier))
        object.__setattr__(self, "offset", exact_numbers(self.offset))

    def expressions(self) -> tuple:
        return (self.multiplier, self.offset)

    def substitute(self, function) -> "Mimic":
        return replace(self, multiplier=function(self.multiplier),
                       offset=function(self.offset))


def check_mimics(links) -> None:
    """Raise ValueError unless every mimic link follows an earlier or later link of
    ``links`` that is a coordinate (not a mimic joint itself, not the link itself)."""
    for index, link in enumerate(links):
        mimic = link.mimic
        if mimic is None:
            continue
        label = link.name or f"joint{index + 1}"
        if mimic.joint >= len(links) or mimic.joint == index:
            raise ValueError(f"joint {label!r} mimics link {mimic.joint + 1}, which is not "
                             "another link of the chain")
        if links[mimic.joint].mimic is not None:
            raise ValueError(f"joint {label!r} mimics "
                             f"{links[mimic.joint].name or mimic.joint + 1!r}, itself a "
                             "mimic joint (a mimic joint follows a coordinate)")


def coordinate_indices(links) -> tuple:
    """The indices of the links that are coordinates (no ``mimic``), in chain order."""
    return tuple(i for i, link in enumerate(links) if link.mimic is None)


@dataclass(frozen=True)
class Coupling:
    """The map q_full = G q + b of a robot with mimic joints (see the module docstring).

    Attributes
    ----------
    full : Robot
        The same chain with every joint independent (no ``mimic``): N coordinates.
    matrix : sympy.ImmutableMatrix
        G, (N, n), exact.
    offset : sympy.ImmutableMatrix
        b, (N, 1), exact (rad or m).
    """

    full: object
    matrix: sympy.ImmutableMatrix
    offset: sympy.ImmutableMatrix

    @property
    def numeric_matrix(self) -> np.ndarray:
        """G as float64, (N, n)."""
        return np.array(self.matrix.evalf(30).tolist(), dtype=float).reshape(self.matrix.shape)

    @property
    def numeric_offset(self) -> np.ndarray:
        """b as float64, (N,)."""
        return np.array(self.offset.evalf(30).tolist(), dtype=float).reshape(-1)

    def positions(self, q) -> list:
        """q_full = G q + b (SymPy), N entries."""
        return list(self.matrix * sympy.Matrix(list(q)) + self.offset)

    def rates(self, v) -> list:
        """v_full = G v (velocities or accelerations; SymPy), N entries."""
        return list(self.matrix * sympy.Matrix(list(v)))

    def reduce_vector(self, vector) -> sympy.Matrix:
        """G^T x of an N-vector (torques, h, g, friction): n x 1."""
        vector, g = list(vector), self.matrix
        return sympy.Matrix([sympy.Add(*(_scaled(g[a, i], vector[a]) for a in range(g.rows)
                                         if g[a, i] != 0)) for i in range(g.cols)])

    def reduce_matrix(self, matrix) -> sympy.Matrix:
        """G^T A G of an (N, N) matrix (M, C): n x n."""
        matrix, g = sympy.Matrix(matrix), self.matrix
        columns = [[(a, g[a, i]) for a in range(g.rows) if g[a, i] != 0]
                   for i in range(g.cols)]
        return sympy.Matrix(g.cols, g.cols, lambda i, j: sympy.Add(*(
            _scaled(wa * wb, matrix[a, b]) for a, wa in columns[i] for b, wb in columns[j])))

    def reduce_christoffel(self, symbols) -> list:
        """c^r_ijk = sum G_ai G_bj G_lk c_abl of Christoffel symbols ``symbols[a][b][l]``
        (nested lists, N^3), n^3 nested lists."""
        g = self.matrix
        full, reduced = g.shape
        pairs = [[(a, g[a, i]) for a in range(full) if g[a, i] != 0] for i in range(reduced)]
        result = []
        for i in range(reduced):
            rows = []
            for j in range(reduced):
                rows.append([sympy.Add(*(
                    _scaled(wa * wb * wl, symbols[a][b][l]) for a, wa in pairs[i]
                    for b, wb in pairs[j] for l, wl in pairs[k])) for k in range(reduced)])
            result.append(rows)
        return result

    def numeric_states(self, q, *rates):
        """(q_full, *rates_full) of numeric states (n,) or (count, n): G q + b, G v, ..."""
        g, b = self.numeric_matrix, self.numeric_offset
        q = np.asarray(q, dtype=float)
        return (q @ g.T + b, *(np.asarray(r, dtype=float) @ g.T for r in rates))


def _scaled(weight, expression):
    """weight * expression without distributing a number over a large sum (SymPy would
    expand -25/2 (a + b + ...) term by term)."""
    if weight == 1:
        return expression
    if expression.is_Add:
        return sympy.Mul(weight, expression, evaluate=False)
    return weight * expression


def coupling(robot) -> Coupling | None:
    """The :class:`Coupling` of a robot with mimic joints, or None when it has none
    (remembered for the last robots: it is asked for on every numeric call)."""
    if all(getattr(link, "mimic", None) is None for link in robot.links):
        return None
    return _coupling(robot)


@lru_cache(maxsize=64)
def _coupling(robot) -> Coupling:
    links = robot.links
    columns = {index: column for column, index in enumerate(coordinate_indices(links))}
    matrix = sympy.zeros(len(links), len(columns))
    offset = sympy.zeros(len(links), 1)
    for index, link in enumerate(links):
        if link.mimic is None:
            matrix[index, columns[index]] = 1
        else:
            matrix[index, columns[link.mimic.joint]] = link.mimic.multiplier
            offset[index] = link.mimic.offset
    full = replace(robot, links=tuple(replace(link, mimic=None) for link in links))
    return Coupling(full, sympy.ImmutableMatrix(matrix), sympy.ImmutableMatrix(offset))


def mimic_summary(robot) -> str:
    """``"'b' mimics 'a'"`` for each mimic joint, for messages."""
    pieces = []
    for index, link in enumerate(robot.links):
        if link.mimic is not None:
            driver = robot.links[link.mimic.joint]
            pieces.append(f"{link.name or f'joint{index + 1}'!r} mimics "
                          f"{driver.name or f'joint{link.mimic.joint + 1}'!r}")
    return ", ".join(pieces)


def refuse_mimic(robot, what: str) -> None:
    """Raise one clear :class:`SymdynError` when ``robot`` has mimic joints, which ``what``
    (a function or command) does not support yet."""
    if getattr(robot, "links", None) is None or coupling_free(robot):
        return
    raise SymdynError(f"{robot.name}: {what} does not support mimic joints yet "
                      f"({mimic_summary(robot)}); lock them (--lock JOINT=VALUE) to use it")


def coupling_free(robot) -> bool:
    """True when no link of ``robot`` is a mimic joint."""
    return all(getattr(link, "mimic", None) is None for link in robot.links)
