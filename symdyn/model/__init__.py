"""The robot models: immutable descriptions of a manipulator (:class:`Robot`, a chain of
:class:`Link`) and of a quadrotor (:class:`Quadrotor`), their inertial quantities and the
spatial helpers.  Imports nothing of symdyn above the base modules."""
from .. import registry
from .quadrotor import STATE_NAMES, Quadrotor
from .joints import Frame, Limits, Origin
from .tree import FIXED, FLOATING, RigidBody, TreeRobot
from .robot import (GENERAL, MODIFIED, PRISMATIC, REVOLUTE, STANDARD, Link, Robot,
                    free_parameters)

registry.register("manipulator", "serial manipulator (Denavit-Hartenberg table or general "
                  "joint frames)",
                  model=Robot)
registry.register("quadrotor", "quadrotor (rigid body, four rotors)", model=Quadrotor)
registry.register("tree", "kinematic tree of bodies on a fixed or floating base (legged robots, "
                  "humanoids, hands, mobile and aerial manipulators)", model=TreeRobot)

__all__ = ["FIXED", "FLOATING", "Frame", "GENERAL", "Limits", "Link", "MODIFIED", "Origin", "PRISMATIC", "Quadrotor", "REVOLUTE", "RigidBody", "Robot", "STANDARD", "STATE_NAMES", "TreeRobot",
           "free_parameters"]
