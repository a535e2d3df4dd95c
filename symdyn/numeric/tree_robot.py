"""A symbolic :class:`~symdyn.model.tree.TreeRobot` as the numeric reference's
:class:`~symdyn.numeric.tree.TreeModel` (float64), so that generated tree functions are
checked against :mod:`symdyn.numeric.tree` (and through it Pinocchio) at the same numbers.
"""
from __future__ import annotations

import numpy as np
import sympy

from ..errors import SymdynError
from .tree import FREE_FLYER, PRISMATIC, REVOLUTE, TreeBody, TreeFrame, TreeModel


def _floats(values, what, shape=None) -> np.ndarray:
    try:
        array = np.array([float(sympy.sympify(value)) for value in np.ravel(values)])
    except TypeError:
        raise SymdynError(f"{what} has free parameters; substitute values first") from None
    return array.reshape(shape) if shape else array


def tree_model(robot) -> TreeModel:
    """The numeric tree of ``robot`` (free parameters must have been substituted).

    Body 0 is the free flyer of a floating base (the base body's inertia); the links follow
    in their order.  Frames on the base body of a fixed tree (the world) have no numeric
    body and are left out.
    """
    bodies = []
    shift = 0
    if robot.floating:
        body = robot.base_body
        bodies.append(TreeBody(robot.base_name, -1, FREE_FLYER, np.eye(3), np.zeros(3),
                               np.array([0.0, 0.0, 1.0]),
                               float(body.mass), _floats(body.com, "base com"),
                               _floats(body.inertia_matrix, "base inertia", (3, 3))))
        shift = 1
    for k, link in enumerate(robot.links):
        name = robot.link_names[k]
        parent = robot.parents[k]
        bodies.append(TreeBody(
            name, parent + shift if parent >= 0 else (0 if shift else -1),
            REVOLUTE if link.is_revolute else PRISMATIC,
            _floats(link.origin.rotation, f"{name} rotation", (3, 3)),
            _floats(link.origin.xyz, f"{name} origin"), _floats(link.axis, f"{name} axis"),
            float(link.mass), _floats(link.com, f"{name} com"),
            _floats(link.inertia_matrix, f"{name} inertia", (3, 3))))
    frames = []
    for frame in robot.frames:
        body = frame.link - 1 + shift
        if body < 0:
            continue
        frames.append(TreeFrame(frame.name, body,
                                _floats(frame.origin.rotation, frame.name, (3, 3)),
                                _floats(frame.origin.xyz, frame.name)))
    return TreeModel(tuple(bodies), tuple(frames), gravity=_floats(robot.gravity, "gravity"))


__all__ = ["tree_model"]
