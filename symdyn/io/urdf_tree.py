"""Reading a whole URDF kinematic tree into a :class:`~symdyn.model.tree.TreeRobot`, and the
rule that decides what a URDF file gives.

What a URDF gives (:func:`read_urdf`)
-------------------------------------
* ``tip`` given, fixed base: the serial chain base -> tip, a manipulator
  :class:`~symdyn.model.Robot` exactly as :func:`symdyn.io.urdf.robot_from_urdf` reads it
  (joints off the chain locked).
* No ``tip``, fixed base, and the movable joints (not locked) form one chain: the same
  manipulator :class:`~symdyn.model.Robot` (so ``generated/`` stays as it is).
* Otherwise -- the movable joints branch, or ``floating=True`` (``--floating``), or
  ``planar=True`` (``--planar``): a :class:`~symdyn.model.tree.TreeRobot` of the whole tree
  below ``base`` (with ``tip``: of the chain base -> tip only, the rest locked).

How the tree is read
--------------------
The URDF links below ``base`` form a :class:`~symdyn.model.topology.Topology`, numbered
depth first with each link's child joints in the order of their names (urdfdom keeps a
link's child joints in a ``std::map`` by name, so this is Pinocchio's order of joints: q and
v compare with ``pinocchio.buildModelFromUrdf`` entry by entry).  Walking it, each
revolute, continuous (= revolute) or prismatic joint that is not locked starts a body (a
general :class:`~symdyn.model.Link`: the joint's origin composed with the fixed and locked
joints above it since the last body, its unit axis, its limits, ``<dynamics damping
friction>`` as viscous and Coulomb friction).  Fixed joints and locked joints (``locked``,
``--lock JOINT=VALUE``, held at that value) merge their child link into the body it hangs
from, so a locked joint's whole subtree, once rigid, is folded into its parent body
(:func:`symdyn.io.urdf.merged_bodies`: the parallel-axis theorem,
:func:`symdyn.model.inertia.combined_body`).  Every URDF link, merged ones included,
becomes a named :class:`~symdyn.model.joints.Frame` at its place on its body (frame name =
link name, as Pinocchio's BODY frames).

Base
----
* fixed (default): body 0 is the world; the links rigidly fixed to the root are frames on
  it, their mass plays no part.
* ``floating=True``: the root link, with the links fixed to it, is the free-flying base
  body (``TreeRobot.base_body``), Pinocchio's ``JointModelFreeFlyer`` conventions.
* ``planar=True``: a base moving in the world's x-y plane for wheeled robots: three joints
  at the root, ``base_x`` and ``base_y`` (prismatic along the world's x and y, massless
  bodies named as the joints) and ``base_yaw`` (revolute about z, its body named
  ``base_yaw`` carrying the root link and the links fixed to it); q = (x, y, yaw, joints).
  The same model as Pinocchio's root joint
  ``JointModelComposite(JointModelPX(), JointModelPY(), JointModelRZ())``.

URDF ``floating`` and ``planar`` joints below the base and mimic joints that would move
are refused with one clear error (a mimic joint is accepted when it is locked, or when the
joint it mimics is locked: it is then locked at ``multiplier * value + offset``).
"""
from __future__ import annotations

import logging

import sympy

from ..errors import RobotFileError
from ..model.joints import Frame, Origin
from ..model.robot import PRISMATIC, REVOLUTE, Link
from ..model.topology import WORLD, Topology
from ..model.tree import FIXED, FLOATING, RigidBody, TreeRobot
from .urdf import (MOVABLE, _checked_locks, _general_link, _identifier,
                   _matrix, _motion, _path, _Placement, _read_document, _Reader,
                   _subtree, chain_tip, merged_bodies, robot_from_urdf, start_reading)

log = logging.getLogger(__name__)

#: at most this many movable joints in a tree (TIAGo has 48, TIAGo++ about 70)
MAX_TREE_JOINTS = 128
#: the joints of a planar base, in order: (name, joint type, axis)
PLANAR_JOINTS = (("base_x", PRISMATIC, (1, 0, 0)), ("base_y", PRISMATIC, (0, 1, 0)),
                 ("base_yaw", REVOLUTE, (0, 0, 1)))


def read_urdf(text: str, label: str = "<memory>", base: str | None = None,
              tip: str | None = None, locked: dict | None = None, strict: bool = False,
              name: str | None = None, floating: bool = False, planar: bool = False):
    """Read a URDF document: a manipulator :class:`~symdyn.model.Robot` or a
    :class:`~symdyn.model.tree.TreeRobot`, by the rule of the module docstring.

    Parameters are those of :func:`symdyn.io.urdf.robot_from_urdf`, and

    floating : bool
        A free-flying base (the root link): always a tree.
    planar : bool
        A planar base (x, y, yaw): always a tree.

    Raises
    ------
    RobotFileError
        Naming the file and the element of the first problem found.
    """
    _check_base(floating, planar, label)
    locked = _with_mimics(text, label, locked)
    if not (floating or planar):
        if tip is not None or _is_chain(text, label, base, locked):
            return robot_from_urdf(text, label, base=base, tip=tip, locked=locked,
                                   strict=strict, name=name)
    return tree_from_urdf(text, label, base=base, tip=tip, locked=locked, strict=strict,
                          name=name, floating=floating, planar=planar)


def _check_base(floating, planar, label):
    if floating and planar:
        raise RobotFileError("a base is floating or planar, not both (--floating, --planar)",
                             path=label)


def _with_mimics(text, label, locked) -> dict:
    """``locked`` and every mimic joint whose joint is locked, at ``multiplier * value +
    offset`` (so a gripper's mimic finger follows a locked finger on a chain too)."""
    reader = _Reader(label, strict=False)
    _, tree = _read_document(text, label)
    locked = _checked_locks(dict(locked or {}), tree.joints, reader)
    for joint in tree.joints.values():
        if joint.mimic is not None and joint.mimic[0] in locked and joint.name not in locked:
            locked[joint.name] = (float(joint.mimic[1]) * locked[joint.mimic[0]]
                                  + float(joint.mimic[2]))
    return locked


def _is_chain(text, label, base, locked) -> bool:
    """Whether the movable joints below ``base`` that are not locked form one chain (or
    there are none: the chain reader then says so)."""
    _, _, tree, locked, base = start_reading(text, label, False, locked, base, None)
    subtree = _subtree(base, tree.children)
    movable = [j for j in tree.joints.values() if j.type in MOVABLE and j.parent in subtree
               and j.name not in locked]
    return not movable or chain_tip(base, subtree, tree.joints, locked) is not None


def tree_from_urdf(text: str, label: str = "<memory>", base: str | None = None,
                   tip: str | None = None, locked: dict | None = None, strict: bool = False,
                   name: str | None = None, floating: bool = False,
                   planar: bool = False) -> TreeRobot:
    """Read the tree of a URDF document below ``base`` (default: the root link) into a
    :class:`~symdyn.model.tree.TreeRobot` (see the module docstring).

    Parameters
    ----------
    text, label, base, locked, strict, name
        As :func:`symdyn.io.urdf.robot_from_urdf`.
    tip : str, optional
        Only the chain ``base -> tip``: every movable joint off it is locked (at 0, or its
        mimic relation, unless ``locked`` gives a value).
    floating, planar : bool
        The base (fixed by default; not both).

    Raises
    ------
    RobotFileError
        Naming the file and the element of the first problem found.
    """
    _check_base(floating, planar, label)
    reader, urdf_name, tree, locked, base = start_reading(text, label, strict, locked, base,
                                                          tip)
    order, topology = link_topology(base, tree.children)
    joints = [None] + [tree.parent_joint[link_name] for link_name in order[1:]]
    on_path = None if tip is None else {j.name for j in _path(base, tip, tree.parent_joint,
                                                              reader)}
    values = _locked_values(joints, locked, on_path, tree.joints, reader)
    _check_tree_size(base, joints, values, reader)
    chain, parents, placements = _place(order, topology, joints, values)
    bodies = merged_bodies(placements, len(chain) + 1, tree.links, reader)
    links = [_general_link(joint, origin, body)
             for (joint, origin), body in zip(chain, bodies[1:])]
    frames = [Frame(link_name, placements[link_name].body, placements[link_name].origin)
              for link_name in order]
    link_names = [joint.child for joint, _ in chain]
    robot_name = name or _identifier(urdf_name or "robot")
    if planar:
        links, parents, frames, link_names = _planar(links, parents, frames, link_names,
                                                     bodies[0])
    base_body = RigidBody(bodies[0][0], bodies[0][1], _six(bodies[0][2])) if floating \
        else RigidBody()
    if not links and not floating:
        reader.fail(f"no movable joint below {base!r}")
    robot = TreeRobot(name=robot_name, links=tuple(links), parents=tuple(parents),
                      base=FLOATING if floating else FIXED, base_body=base_body,
                      frames=tuple(frames), base_name="world" if planar else base,
                      link_names=tuple(link_names), source=label)
    log.debug("read the tree %s from %s: %d joints, %d frames, base %s", robot.name, label,
              robot.dof, len(robot.frames), robot.base)
    return robot


def link_topology(base, children) -> tuple:
    """``(names, topology)``: the URDF links below ``base`` (itself first) numbered depth
    first, each link's child joints taken in the order of their names (Pinocchio's joint
    order), and the :class:`Topology` of those links (``parents[0] = -1``)."""
    names, parents, stack = [], [], [(base, WORLD)]
    while stack:
        link_name, parent = stack.pop()
        index = len(names)
        names.append(link_name)
        parents.append(parent)
        below = sorted(children.get(link_name, ()), key=lambda j: j.name.encode())
        stack.extend((joint.child, index) for joint in reversed(below))
    return tuple(names), Topology(tuple(parents))


def _locked_values(joints, locked, on_path, all_joints, reader) -> dict:
    """The value of each joint of the tree that is held fixed: those in ``locked``, and,
    for a chain cut out of the tree (``on_path``, the joints base -> tip), every movable
    joint off it (at 0 or its mimic relation).  Floating and planar joints are refused, and
    so is a mimic joint that would move."""
    values = {}
    for joint in joints[1:]:
        if joint.type in ("floating", "planar"):
            reader.fail(f"joint {joint.name!r} is {joint.type}: symdyn reads a tree on one "
                        f"fixed, floating (--floating) or planar (--planar) base; a "
                        f"{joint.type} joint below the base is not supported (choose base= "
                        "below it)")
        if joint.type not in MOVABLE:
            continue
        if joint.name in locked:
            values[joint.name] = locked[joint.name]
        elif on_path is not None and joint.name not in on_path:
            values[joint.name] = None
        elif joint.mimic is not None and joint.mimic[0] not in locked:
            reader.fail(f"joint {joint.name!r} mimics {joint.mimic[0]!r}: mimic joints are not "
                        f"supported in a tree; lock {joint.mimic[0]!r} (--lock "
                        f"{joint.mimic[0]}=VALUE: {joint.name!r} follows it) or "
                        f"{joint.name!r} itself, or name a tip link (tip=..., --tip) to cut "
                        "one chain out of the tree")
        elif joint.mimic is not None:
            values[joint.name] = None
    for joint_name, value in list(values.items()):
        if value is not None:
            continue
        mimic = all_joints[joint_name].mimic
        if mimic is None:
            values[joint_name] = 0
            continue
        if on_path is not None and mimic[0] in on_path and mimic[0] not in locked:
            reader.fail(f"joint {joint_name!r} mimics {mimic[0]!r}, a coordinate of the "
                        f"chain: not supported; lock it (--lock {joint_name}=VALUE)")
        values[joint_name] = float(mimic[1]) * locked.get(mimic[0], 0) + float(mimic[2])
    return values


def _check_tree_size(base, joints, values, reader):
    count = sum(1 for joint in joints[1:] if joint.type in MOVABLE and joint.name not in values)
    if count > MAX_TREE_JOINTS:
        reader.fail(f"at most {MAX_TREE_JOINTS} movable joints are supported in a tree, the "
                    f"tree below {base!r} has {count}")


def _place(order, topology, joints, values) -> tuple:
    """Walk the links in ``order`` (parents first): ``(chain, parents, placements)`` with
    ``chain`` the movable joints ``[(joint, origin in the parent body)]`` in the bodies'
    order, ``parents[k]`` the index among them of body k+1's parent (-1 the base body), and
    ``placements`` link name -> :class:`symdyn.io.urdf._Placement` (body 0 = base)."""
    chain, parents = [], []
    placements = {order[0]: _Placement(0, sympy.eye(4))}
    for index in range(1, len(order)):
        joint = joints[index]
        above = placements[order[topology.parent(index)]]
        if joint.type in MOVABLE and joint.name not in values:
            chain.append((joint, above.then(_matrix(joint.origin), joint.origin).origin))
            parents.append(above.body - 1)
            placements[order[index]] = _Placement(len(chain), sympy.eye(4))
        elif joint.type in MOVABLE:
            step = _matrix(joint.origin) * _motion(joint, values[joint.name])
            placements[order[index]] = above.then(step, None)
        else:
            placements[order[index]] = above.then(_matrix(joint.origin), joint.origin)
    return chain, parents, placements


def _six(tensor) -> tuple:
    """(xx, yy, zz, xy, xz, yz) of a 3x3 tensor."""
    return (tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2],
            tensor[1, 2])


def _planar(links, parents, frames, link_names, root_body) -> tuple:
    """Put the planar base's three joints (:data:`PLANAR_JOINTS`) at the root: base_x and
    base_y massless, base_yaw carrying ``root_body`` (the root link's merged body)."""
    zero = (0, 0, 0)
    added = []
    for index, (joint_name, joint_type, axis) in enumerate(PLANAR_JOINTS):
        mass, com, inertia = root_body if index == 2 else (0, zero, sympy.zeros(3, 3))
        added.append(Link.general(joint_type, Origin(), axis, mass, com, _six(inertia),
                                  name=joint_name))
    shift = len(added)
    parents = [index - 1 for index in range(shift)] + [
        shift - 1 if parent == WORLD else parent + shift for parent in parents]
    frames = [Frame(f.name, f.link + shift, f.origin) for f in frames]
    link_names = [joint_name for joint_name, _, _ in PLANAR_JOINTS] + list(link_names)
    return [*added, *links], parents, frames, link_names


__all__ = ["MAX_TREE_JOINTS", "PLANAR_JOINTS", "link_topology", "read_urdf",
           "tree_from_urdf"]
