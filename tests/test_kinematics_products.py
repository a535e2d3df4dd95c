"""The chain's transforms by symbolic.products.matrix_product equal SymPy's matrix products."""
from __future__ import annotations

import sympy

from symdyn.io import load_robot
from symdyn.model.random_robots import random_robot
from symdyn.symbolic.conventions import joint_symbols
from symdyn.symbolic.jacobian import potential_energy
from symdyn.symbolic.kinematics import centre_of_mass_positions, chain_kinematics


def _by_sympy(robot, q):
    """link_frames and joint_frames from ChainKinematics' factors by SymPy's ``*``."""
    chain = chain_kinematics(robot, q)
    link_frames, joint_frames = [sympy.eye(4)], []
    for i in range(robot.dof):
        joint_frames.append(link_frames[-1] * chain.fixed_before[i])
        link_frames.append(link_frames[-1] * (chain.fixed_before[i] * chain.motion[i]
                                              * chain.fixed_after[i]))
    return link_frames, joint_frames


def test_chain_frames_identical_to_sympys_products():
    robots = [load_robot("puma560"), load_robot("ur5_urdf"),
              random_robot(3, dof=4, convention="modified")]
    for robot in robots:
        q, _, _ = joint_symbols(robot.dof)
        chain = chain_kinematics(robot, q)
        link_frames, joint_frames = _by_sympy(robot, q)
        for ours, theirs in zip(chain.link_frames + chain.joint_frames,
                                link_frames + joint_frames):
            assert sympy.srepr(ours) == sympy.srepr(theirs), robot.name
        positions = centre_of_mass_positions(robot, chain)
        for link, ours, frame in zip(robot.links, positions, link_frames[1:]):
            theirs = (frame * sympy.Matrix([*link.com, 1]))[:3, 0]
            assert sympy.srepr(ours) == sympy.srepr(theirs), robot.name
        gravity = sympy.Matrix(robot.gravity)
        expected = -sum((link.mass * gravity.dot(p) for link, p in zip(robot.links, positions)),
                        sympy.Integer(0))
        assert sympy.srepr(potential_energy(robot, chain)) == sympy.srepr(expected)
