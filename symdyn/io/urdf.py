"""Reading a URDF file into a :class:`~symdyn.model.Robot` of general joint frames.

The chain runs from the root link (or ``base``) to ``tip``.  Along it, each revolute,
continuous or prismatic joint becomes one coordinate (a :class:`~symdyn.model.Link` with
the joint's origin -- fixed joints before it folded in -- and unit axis); fixed joints, and
joints locked at given values (``locked``), are merged into the body they hang from.  Joints
off the chain are locked (at 0 unless ``locked`` gives a value; a mimic joint follows the
joint it mimics) and their links folded into the chain body they hang from, so a gripper's
mass is carried.  Merging moves each link's inertia by its origin (inertial ``rpy`` applied
as R I R^T) and adds the bodies about their common centre of mass (parallel-axis theorem).
A link without ``<inertial>`` is massless; ``<dynamics damping friction>`` become viscous
and Coulomb friction; ``<limit>`` is kept; every link on or folded into the chain is kept
as a named frame (``frame_pose``), and the tip's pose is the tool frame (``fk``).

Visual and collision geometry (meshes, ``package://`` paths) is irrelevant to dynamics and
never read, so no ROS package path is needed.  A mimic joint on the chain that follows a
coordinate of the chain is a :class:`~symdyn.model.mimic.Mimic` link (no coordinate of its
own); one off the chain that follows a chain coordinate is held at its offset, with a
warning.  Clear errors, naming the element: xacro files (expand them first), a mimic joint
on the chain following a joint off it, floating or planar joints on the chain, a tip that
is not a link, a link reached twice, entity declarations.  Numbers are exact decimals, angles and
axes near the special values exact (:mod:`symdyn.model.exact`).  Standard library only
(``xml.etree``; expat refuses entity expansion bombs, and entity declarations, external
DTDs and references to any entity but XML's five are refused outright, so no value is read
silently as something else).
"""
from __future__ import annotations

import functools
import logging
import math
import re
import warnings
from dataclasses import dataclass, field, replace
from xml.etree import ElementTree

import numpy as np
import sympy

from ..errors import InertiaWarning, MimicWarning, RobotFileError
from ..files import MAX_NAME_LENGTH
from ..model.exact import exact_decimal, rational_from_decimal
from ..model.inertia import combined_body, inertia_scale, judge_inertia
from ..model.joints import Frame, Limits, Origin, unit_axis
from ..model.mimic import Mimic
from ..model.robot import GENERAL, PRISMATIC, REVOLUTE, Link, Robot
from ..model.spatial import (axis_rotation, origin_transform, rotation_rpy,
                             rpy_from_rotation, transform)

log = logging.getLogger(__name__)

MOVABLE = ("revolute", "continuous", "prismatic")
_KNOWN_TYPES = (*MOVABLE, "fixed", "floating", "planar")
_XACRO_NAMESPACES = ("http://www.ros.org/wiki/xacro", "http://wiki.ros.org/xacro",
                     "http://ros.org/wiki/xacro")
#: at most this many degrees of freedom (as for robot files)
MAX_JOINTS = 12
#: at most this many links (and joints) in a file; checked before any is read (PR2 has 90,
#: TIAGo++ 100)
MAX_LINKS = 1000


@dataclass
class _UrdfLink:
    name: str
    mass: sympy.Expr = sympy.Integer(0)
    com: tuple = (0, 0, 0)
    inertia: sympy.Matrix = field(default_factory=lambda: sympy.zeros(3, 3))
    has_inertial: bool = False
    tensor: sympy.Matrix | None = None      # as written, in the inertial frame


@dataclass
class _UrdfJoint:
    name: str
    type: str
    parent: str
    child: str
    origin: Origin
    axis: tuple
    limits: Limits
    damping: sympy.Expr
    friction: sympy.Expr
    mimic: tuple | None       # (joint, multiplier, offset)


class _Reader:
    def __init__(self, label: str, strict: bool):
        self.label = label
        self.strict = strict

    def fail(self, message, element=None):
        raise RobotFileError(message, path=self.label, key=element)

    def numbers(self, text, count, where, default=None):
        if text is None:
            if default is None:
                self.fail("missing attribute", where)
            return default
        parts = text.split()
        if len(parts) != count:
            self.fail(f"expected {count} numbers, got {text!r}", where)
        values = []
        for part in parts:
            try:
                value = rational_from_decimal(part)
            except ValueError:
                self.fail(f"expected a number, got {part!r}", where)
            values.append(value)
        return tuple(values)

    def number(self, element, attribute, where, default=None):
        text = None if element is None else element.get(attribute)
        if text is None and default is not None:
            return default
        return self.numbers(text, 1, f"{where}.{attribute}")[0]

    def optional_float(self, element, attribute, where):
        if element is None or element.get(attribute) is None:
            return None
        return float(self.number(element, attribute, where))

    def origin(self, element, where) -> Origin:
        if element is None:
            return Origin()
        xyz = self.numbers(element.get("xyz"), 3, f"{where}.origin.xyz", (0, 0, 0))
        rpy = self.numbers(element.get("rpy"), 3, f"{where}.origin.rpy", (0, 0, 0))
        return Origin(xyz, rpy)


def _check_xacro(root, reader, text):
    for element in root.iter():
        tag = element.tag if isinstance(element.tag, str) else ""
        if tag.startswith("{") and tag[1:].split("}")[0] in _XACRO_NAMESPACES:
            reader.fail(f"this is a xacro file (element <xacro:{tag.split('}')[1]}>): expand it "
                        "first, e.g. `xacro arm.urdf.xacro > arm.urdf`, and load the result")
        for key, value in element.attrib.items():
            if "${" in value or "$(" in value:
                reader.fail(f"xacro expression {value!r} in attribute {key!r} of <{tag}>: "
                            "expand the file with xacro first (`xacro arm.urdf.xacro > "
                            "arm.urdf`)")


_DOCTYPE = re.compile(r"<!DOCTYPE\b([^>\[]*)(\[)?", re.IGNORECASE)
#: an entity reference other than XML's five and character references
_OTHER_ENTITY = re.compile(r"&(?!(?:amp|lt|gt|quot|apos);|#[0-9]+;|#x[0-9a-fA-F]+;)"
                           r"([^\s;&<]{0,40});?")


def _parse(text: str, reader: _Reader):
    if re.search(r"<!ENTITY", text):
        reader.fail("entity declarations are not allowed in a URDF file")
    doctype = _DOCTYPE.search(text)
    if doctype is not None and (doctype.group(2) or re.search(r"\b(SYSTEM|PUBLIC)\b",
                                                              doctype.group(1))):
        reader.fail("a <!DOCTYPE> with an external DTD or declarations is not allowed in a "
                    "URDF file (its entities would be read silently as nothing)")
    entity = _OTHER_ENTITY.search(text)
    if entity is not None:
        line = text.count("\n", 0, entity.start()) + 1
        reader.fail(f"entity reference &{entity.group(1)}; on line {line}: only &amp; &lt; "
                    "&gt; &quot; &apos; and character references are allowed in a URDF file")
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as error:
        hint = (" (an unbound 'xacro:' prefix: this is a xacro file, expand it first with "
                "`xacro arm.urdf.xacro > arm.urdf`)" if "xacro" in text and "unbound prefix"
                in str(error) else "")
        reader.fail(f"not valid XML: {error}{hint}")
    _check_xacro(root, reader, text)
    if root.tag != "robot":
        reader.fail(f"expected a <robot> element at the top, got <{root.tag}>")
    return root


def _read_link(element, reader) -> _UrdfLink:
    name = element.get("name")
    if not name:
        reader.fail("a <link> without a name")
    link = _UrdfLink(name)
    inertial = element.find("inertial")
    if inertial is None:
        return link
    where = f"link {name!r}: inertial"
    mass_element = inertial.find("mass")
    mass = reader.number(mass_element, "value", f"{where}.mass") if mass_element is not None \
        else sympy.Integer(0)
    if mass < 0:
        reader.fail(f"mass must not be negative, got {float(mass)}", f"{where}.mass")
    origin = reader.origin(inertial.find("origin"), where)
    tensor_element = inertial.find("inertia")
    values = {}
    for key in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"):
        values[key] = (reader.number(tensor_element, key, f"{where}.inertia")
                       if tensor_element is not None and tensor_element.get(key) is not None
                       else sympy.Integer(0))
    tensor = sympy.Matrix([[values["ixx"], values["ixy"], values["ixz"]],
                           [values["ixy"], values["iyy"], values["iyz"]],
                           [values["ixz"], values["iyz"], values["izz"]]])
    link.mass, link.com, link.has_inertial, link.tensor = mass, origin.xyz, True, tensor
    link.inertia = tensor
    if any(angle != 0 for angle in origin.rpy):
        rotation = rotation_rpy(origin.rpy)
        link.inertia = (rotation * tensor * rotation.T).applyfunc(sympy.expand)
    return link


def _read_joint(element, reader, links) -> _UrdfJoint:
    name = element.get("name")
    if not name:
        reader.fail("a <joint> without a name")
    where = f"joint {name!r}"
    kind = element.get("type")
    if kind not in _KNOWN_TYPES:
        reader.fail(f"unknown joint type {kind!r} (URDF types: {', '.join(_KNOWN_TYPES)})",
                    f"{where}.type")
    ends = {}
    for end in ("parent", "child"):
        tag = element.find(end)
        if tag is None or not tag.get("link"):
            reader.fail(f"missing <{end} link=...>", where)
        if tag.get("link") not in links:
            reader.fail(f"{end} link {tag.get('link')!r} is not a <link> of the file", where)
        ends[end] = tag.get("link")
    axis = (1, 0, 0)
    axis_element = element.find("axis")
    if axis_element is not None:
        axis = reader.numbers(axis_element.get("xyz"), 3, f"{where}.axis.xyz", (1, 0, 0))
    if kind in MOVABLE:
        try:
            axis = unit_axis(axis)
        except ValueError as error:
            reader.fail(str(error), f"{where}.axis.xyz")
    limit = element.find("limit")
    limits = Limits(
        lower=None if kind == "continuous" else reader.optional_float(limit, "lower", where),
        upper=None if kind == "continuous" else reader.optional_float(limit, "upper", where),
        velocity=reader.optional_float(limit, "velocity", where),
        effort=reader.optional_float(limit, "effort", where))
    dynamics = element.find("dynamics")
    damping = reader.number(dynamics, "damping", f"{where}.dynamics", sympy.Integer(0))
    friction = reader.number(dynamics, "friction", f"{where}.dynamics", sympy.Integer(0))
    for key, value in (("damping", damping), ("friction", friction)):
        if value < 0:
            reader.fail(f"must not be negative, got {float(value)}", f"{where}.dynamics.{key}")
    mimic_element = element.find("mimic")
    mimic = None
    if mimic_element is not None:
        mimic = (mimic_element.get("joint"),
                 reader.number(mimic_element, "multiplier", f"{where}.mimic", sympy.Integer(1)),
                 reader.number(mimic_element, "offset", f"{where}.mimic", sympy.Integer(0)))
    return _UrdfJoint(name, kind, ends["parent"], ends["child"],
                      reader.origin(element.find("origin"), where), axis, limits, damping,
                      friction, mimic)


def _motion(joint, value) -> sympy.Matrix:
    """X(value) of a movable joint, 4x4: a translation by ``value`` (m, an exact decimal) or
    a rotation by it about the joint's axis (rad, exact at multiples of pi/2); remembered
    (:func:`_remembered`: a URDF read for several tips locks the same joints again)."""
    return _remembered(_MOTIONS, (joint.type, _exact_key(joint.axis), _exact_key(value)),
                       lambda: sympy.ImmutableMatrix(_new_motion(joint, value)))


def _new_motion(joint, value) -> sympy.Matrix:
    if joint.type == "prismatic":
        value = exact_decimal(value)
        return transform(None, [a * value for a in joint.axis])
    return transform(axis_rotation(joint.axis, value))


def robot_from_urdf(text: str, label: str = "<memory>", base: str | None = None,
                    tip: str | None = None, locked: dict | None = None, strict: bool = False,
                    name: str | None = None) -> Robot:
    """Read a URDF document into a :class:`~symdyn.model.Robot` (see the module docstring).

    Parameters
    ----------
    text : str
        The URDF XML.
    label : str
        The file, for error messages.
    base, tip : str, optional
        Link names where the chain starts (default: the root link) and ends (default: the
        child of the last movable joint, when the movable joints form one path).
    locked : dict, optional
        ``{joint name: value}`` (rad or m): joints held at these values and merged.  Joints
        off the chain are locked anyway (at 0, or their mimic relation).
    strict : bool
        Refuse inertia tensors that break the triangle inequality or are indefinite by
        rounding (else one warning each).
    name : str, optional
        The robot's name (default: the URDF ``<robot name>`` made a valid identifier).

    Raises
    ------
    RobotFileError
        Naming the file and the element of the first problem found.
    """
    reader, urdf_name, tree, locked, base = start_reading(text, label, strict, locked, base,
                                                          tip)
    subtree = _subtree(base, tree.children)
    if tip is None:
        tip = _default_tip(base, subtree, tree.joints, locked, reader)
    path = _path(base, tip, tree.parent_joint, reader)
    values = _locked_values(tree.joints, subtree, {joint.name for joint in path}, locked,
                            reader)
    _check_chain_size(base, tip, path, locked, reader)
    chain, bodies, frames, tool = _assemble(base, path, values, tree.children, tree.links,
                                            reader, tree.memory)
    robot = _robot(name or _identifier(urdf_name or "robot"), chain, bodies, frames, tool,
                   label)
    log.debug("read %s from %s: %d joints %s, tip %s", robot.name, label, robot.dof,
              robot.joint_names, tip)
    return robot


def start_reading(text, label, strict, locked, base, tip) -> tuple:
    """``(reader, <robot name>, tree, locked, base)`` of a URDF document, the locks and
    the base and tip links checked; ``base`` defaults to the root link."""
    reader = _Reader(label, strict)
    urdf_name, tree = _read_document(text, label)
    locked = _checked_locks(dict(locked or {}), tree.joints, reader)
    base = base or tree.root
    for role, link_name in (("base", base), ("tip", tip)):
        _check_link_name(role, link_name, tree, reader)
    return reader, urdf_name, tree, locked, base


@functools.lru_cache(maxsize=8)
def _read_document(text: str, label: str) -> tuple:
    """``(the <robot name>, the tree)`` of a URDF document, remembered for the last few
    documents: reading one file for several tips (a regression suite, a user trying tips)
    parses it once.  Nothing read here is changed afterwards."""
    reader = _Reader(label, strict=False)
    root = _parse(text, reader)
    return root.get("name"), _read_tree(root, reader)


@dataclass
class _Tree:
    """The links and joints of a URDF file and how they hang together."""

    links: dict
    joints: dict
    parent_joint: dict            # child link name -> the joint above it
    children: dict                # link name -> the joints below it
    root: str
    #: what :func:`_assemble` works out for one tip and the next tip of this file uses
    #: again: placements, origins, placed links, merged bodies, verdicts (keys in
    #: :func:`_placed_after` and :func:`_merged`); one tree per file text, so one file's
    #: results never serve another
    memory: dict = field(default_factory=dict, compare=False, repr=False)


def _read_tree(root, reader) -> _Tree:
    """Every <link> and <joint> of the file, checked to form one tree (one root, each link
    the child of at most one joint, every link reached from the root: no cycles), within
    ``MAX_LINKS`` -- checked before any element is read, so a huge file costs nothing."""
    link_elements, joint_elements = root.findall("link"), root.findall("joint")
    if len(link_elements) > MAX_LINKS or len(joint_elements) > MAX_LINKS:
        reader.fail(f"at most {MAX_LINKS} links and {MAX_LINKS} joints are supported, the "
                    f"file has {len(link_elements)} links and {len(joint_elements)} joints")
    links = {}
    for element in link_elements:
        link = _read_link(element, reader)
        if link.name in links:
            reader.fail(f"link {link.name!r} is defined twice")
        links[link.name] = link
    if not links:
        reader.fail("the file has no <link>")
    joints, parent_joint, children = {}, {}, {}
    for element in joint_elements:
        joint = _read_joint(element, reader, links)
        if joint.name in joints:
            reader.fail(f"joint {joint.name!r} is defined twice")
        if joint.child in parent_joint:
            reader.fail(f"link {joint.child!r} is the child of two joints "
                        f"({parent_joint[joint.child].name!r}, {joint.name!r}): a URDF is a tree")
        joints[joint.name] = joint
        parent_joint[joint.child] = joint
        children.setdefault(joint.parent, []).append(joint)
    roots = [n for n in links if n not in parent_joint]
    if len(roots) != 1:
        reader.fail(f"expected one root link (a link that is no joint's child), found "
                    f"{', '.join(roots) or 'none (a cycle)'}")
    unreached = [n for n in links if n not in _subtree(roots[0], children)]
    if unreached:
        cycle = _cycle_through(unreached[0], parent_joint)
        reader.fail(f"the joints form a cycle ({' -> '.join(cycle)}), not reached from the "
                    f"root link {roots[0]!r}: a URDF is a tree")
    return _Tree(links, joints, parent_joint, children, roots[0])


def _cycle_through(link, parent_joint) -> list:
    """The links of the cycle above ``link`` (a link not reached from the root), in order."""
    seen = []
    while link not in seen:
        seen.append(link)
        link = parent_joint[link].parent
    cycle = seen[seen.index(link):][::-1]
    return [*cycle, cycle[0]]


def _checked_locks(locked, joints, reader) -> dict:
    for joint_name, value in locked.items():
        if joint_name not in joints:
            reader.fail(f"cannot lock joint {joint_name!r}: no such joint (joints: "
                        f"{_listing(joints)})")
        if joints[joint_name].type not in MOVABLE:
            reader.fail(f"cannot lock joint {joint_name!r}: it is a {joints[joint_name].type} "
                        "joint")
        if not isinstance(value, (int, float)) or isinstance(value, bool) \
                or not math.isfinite(value):
            reader.fail(f"the locked value of joint {joint_name!r} must be a finite number, "
                        f"got {value!r}")
    return locked


def _listing(names, most: int = 20) -> str:
    """Names for a message, at most ``most`` of them."""
    names = list(names)
    shown = ", ".join(names[:most])
    return shown if len(names) <= most else f"{shown}, ... ({len(names)} in all)"


def _check_link_name(role, link_name, tree, reader):
    if link_name is None or link_name in tree.links:
        return
    hint = (f"; {link_name!r} is a joint, its child link is {tree.joints[link_name].child!r}"
            if link_name in tree.joints else "")
    reader.fail(f"{role} {link_name!r} is not a link of the file{hint} (links: "
                f"{_listing(tree.links)})")


def _check_chain_size(base, tip, path, locked, reader):
    """The chain's coordinates are bounded before the chain is assembled."""
    count = sum(1 for joint in path if joint.type in MOVABLE and joint.name not in locked)
    if count == 0:
        reader.fail(f"no movable joint between {base!r} and {tip!r}")
    if count > MAX_JOINTS:
        reader.fail(f"at most {MAX_JOINTS} movable joints are supported, the chain "
                    f"{base!r} -> {tip!r} has {count}")


def _general_link(joint, origin, body, mimic=None) -> Link:
    """The :class:`Link` of a movable URDF joint at ``origin`` (in its parent body's frame)
    carrying ``body`` = (mass, com, inertia 3x3 about the com) in the joint's child frame."""
    mass, com, inertia = body
    return Link.general(
        PRISMATIC if joint.type == "prismatic" else REVOLUTE, origin, joint.axis, mass, com,
        (inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2],
         inertia[1, 2]), viscous=joint.damping, coulomb=joint.friction, name=joint.name,
        limits=joint.limits, mimic=mimic)


def _robot(name, chain, bodies, frames, tool, label) -> Robot:
    links = [_general_link(joint, origin, body, mimic=_link_mimic(joint, chain))
             for (joint, origin), body in zip(chain, bodies[1:])]
    return Robot(name=name, convention=GENERAL, gravity=(0, 0, sympy.Rational(-981, 100)),
                 links=tuple(links), source=label, tool=tool, frames=tuple(frames))


def _identifier(text: str) -> str:
    """A model name (``[a-z][a-z0-9_]*``, at most ``MAX_NAME_LENGTH`` characters) made from a
    URDF robot's name."""
    name = re.sub(r"[^a-z0-9_]", "_", text[:4 * MAX_NAME_LENGTH].lower()).strip("_") or "robot"
    name = name if name[0].isalpha() else f"robot_{name}"
    return name[:MAX_NAME_LENGTH].rstrip("_")


def _subtree(base, children) -> set:
    """Names of the links below ``base`` (itself included)."""
    found, stack = set(), [base]
    while stack:
        link = stack.pop()
        if link in found:
            continue
        found.add(link)
        stack.extend(joint.child for joint in children.get(link, ()))
    return found


def _default_tip(base, subtree, joints, locked, reader) -> str:
    tip = chain_tip(base, subtree, joints, locked)
    if tip is not None:
        return tip
    movable = [j for j in joints.values() if j.type in MOVABLE and j.parent in subtree
               and j.name not in locked]
    if not movable:
        reader.fail(f"no movable joint below {base!r}")
    parents = {}
    for joint in movable:
        parents.setdefault(joint.parent, []).append(joint.name)
    branches = [f"{link}: {', '.join(names)}" for link, names in parents.items() if len(names) > 1]
    where = f" (they branch at {'; '.join(branches)})" if branches else ""
    reader.fail(f"the movable joints below {base!r} do not form one chain{where}: name the tip "
                "link (tip=..., --tip); joints off the chain are then locked (at 0 or the "
                "values of locked=..., --lock JOINT=VALUE)")


def chain_tip(base, subtree, joints, locked) -> str | None:
    """The child link of the last movable joint below ``base`` when the movable joints not
    in ``locked`` form one path (a chain), else None (none, or they branch: a tree)."""
    movable = [j for j in joints.values() if j.type in MOVABLE and j.parent in subtree
               and j.name not in locked]
    children_of = {j.child: j for j in joints.values()}

    def ancestors(joint):
        names, link = set(), joint.parent
        while link in children_of and link != base:
            names.add(children_of[link].name)
            link = children_of[link].parent
        return names

    for last in movable:
        above = ancestors(last)
        if all(j.name == last.name or j.name in above for j in movable):
            return last.child
    return None


def _path(base, tip, parent_joint, reader) -> list:
    path, link = [], tip
    while link != base:
        joint = parent_joint.get(link)
        if joint is None:
            reader.fail(f"tip {tip!r} is not below base {base!r}")
        path.append(joint)
        link = joint.parent
    return path[::-1]


def _locked_values(joints, subtree, on_path, locked, reader) -> dict:
    """The value of every joint that is held fixed: off the chain, or named in ``locked``."""
    values = {}
    for joint in joints.values():
        if joint.parent not in subtree or joint.type not in MOVABLE:
            if joint.parent in subtree and joint.type in ("floating", "planar"):
                where = "on the chain" if joint.name in on_path else "below the base"
                reader.fail(f"joint {joint.name!r} is {joint.type}: symdyn models a fixed-base "
                            f"chain; a {joint.type} joint {where} cannot be a coordinate or be "
                            "locked (choose base= below it)")
            continue
        if joint.name in locked:
            values[joint.name] = locked[joint.name]
        elif joint.name in on_path:
            if joint.mimic is not None:
                value = _chain_mimic_value(joint, joints, on_path, locked, reader)
                if value is not None:
                    values[joint.name] = value
        else:
            values[joint.name] = None                 # locked at 0 or by its mimic relation
    for joint_name, value in list(values.items()):
        mimic = joints[joint_name].mimic
        if value is not None:
            continue
        if mimic is None:
            values[joint_name] = 0
            continue
        if mimic[0] in on_path and mimic[0] not in locked:
            values[joint_name] = _off_chain_mimic_value(joint_name, mimic, reader)
            continue
        source = locked.get(mimic[0], 0)
        values[joint_name] = float(mimic[1]) * source + float(mimic[2])
    return values


def _chain_mimic_value(joint, joints, on_path, locked, reader):
    """A mimic joint on the chain: None when it follows a coordinate of the chain (a
    :class:`~symdyn.model.mimic.Mimic` link), its locked value when the joint it mimics is
    locked; refused when that joint is off the chain, unknown or a mimic joint itself."""
    source, multiplier, offset = joint.mimic
    driver = joints.get(source)
    if driver is None or driver.type not in MOVABLE:
        reader.fail(f"joint {joint.name!r} mimics {source!r}, which is not a movable joint "
                    "of the file", f"joint {joint.name!r}.mimic")
    if source in locked:
        return float(multiplier) * locked[source] + float(offset)
    if source not in on_path:
        reader.fail(f"joint {joint.name!r} on the chain mimics {source!r}, which is off the "
                    f"chain: its branch would move with the chain (a tree, not a chain); "
                    f"lock {source!r} (--lock {source}=VALUE, the mimic follows) or "
                    f"{joint.name!r} (--lock {joint.name}=VALUE)")
    if driver.mimic is not None:
        reader.fail(f"joint {joint.name!r} mimics {source!r}, itself a mimic joint (of "
                    f"{driver.mimic[0]!r}): a mimic joint must follow a coordinate")
    return None


def _off_chain_mimic_value(joint_name, mimic, reader) -> float:
    """A joint off the chain that mimics a coordinate of the chain is held where the
    relation puts it at that coordinate's zero (its offset), as every joint off the chain
    is held (and as Pinocchio's reduced model holds it); one warning, since its branch
    really moves with the chain (a tree; ``--lock`` chooses another value)."""
    source, _, offset = mimic
    message = (f"{reader.label}: joint {joint_name!r}, off the chain, mimics {source!r}, a "
               f"coordinate of the chain: held at {float(offset):g} (its value at {source} = "
               "0) like every joint off the chain, though it moves with the chain; "
               f"--lock {joint_name}=VALUE holds it elsewhere")
    log.warning(message)
    warnings.warn(message, MimicWarning, stacklevel=5)
    return float(offset)


def _link_mimic(joint, chain):
    """The :class:`~symdyn.model.mimic.Mimic` of a chain joint that follows another
    coordinate of the chain, or None."""
    if joint.mimic is None:
        return None
    names = [coordinate.name for coordinate, _ in chain]
    source, multiplier, offset = joint.mimic
    return Mimic(names.index(source), multiplier, offset, source)


@dataclass(frozen=True)
class _Placement:
    """Where a link sits: on chain body ``body``, at ``matrix`` (4x4) in that body's frame;
    ``given`` is the URDF origin that is this placement on its own (no composition), else
    None."""

    body: int
    matrix: sympy.Matrix
    given: Origin | None = None
    #: within one file, what determines the placement: where its body starts and the
    #: joints (with their locked values) walked from there (:func:`_placed_after`); None
    #: when not known
    key: tuple | None = field(default=None, compare=False)

    def then(self, step: sympy.Matrix, origin: Origin | None) -> "_Placement":
        """This placement followed by ``step`` (the joint ``origin``'s matrix, or that and a
        locked motion when ``origin`` is None); the product remembered
        (:func:`_remembered`)."""
        given = origin if self.matrix == sympy.eye(4) else None
        product = _remembered(_PRODUCTS, (_exact_key(self.matrix), _exact_key(step)),
                              lambda: sympy.ImmutableMatrix(self.matrix * step))
        return _Placement(self.body, product, given)

    @property
    def origin(self) -> Origin:
        """The placement as an :class:`Origin`: the URDF's own origin when it is one, so a
        given rpy is never re-read; else the composed transform, read back in 50-digit
        arithmetic (:func:`symdyn.model.spatial.rpy_from_rotation`; remembered)."""
        if self.given is not None:
            return self.given
        if self.matrix == sympy.eye(4):
            return Origin()
        return _remembered(_ORIGINS, _exact_key(self.matrix), lambda: Origin(
            tuple(_translation(self.matrix[i, 3]) for i in range(3)),
            rpy_from_rotation(self.matrix[:3, :3])))


#: what :func:`_remembered` keeps: products of placements, locked motions, origins read
#: back from composed transforms, the bodies merged from placed links and the verdicts on
#: link inertias
_PRODUCTS, _MOTIONS, _ORIGINS, _BODIES, _VERDICTS = {}, {}, {}, {}, {}
#: at most this many values in each of them (then it starts again)
_REMEMBERED = 20000


def _exact_key(value):
    """A key that is equal for two values only when they are the same expressions with
    the same numbers: rationals by numerator and denominator, Floats by their binary form
    and precision (which ``==`` and ``hash`` of SymPy numbers leave out), Python floats by
    their hex form (-0.0 apart from 0.0), matrices and sequences entry by entry, any other
    expression by ``sympy.srepr``."""
    if isinstance(value, sympy.Rational):
        return value.p, value.q
    if isinstance(value, sympy.Float):
        return "F", value._mpf_, value._prec
    if isinstance(value, sympy.MatrixBase):
        return "M", value.shape, tuple(_exact_key(entry) for entry in value.flat())
    if isinstance(value, (list, tuple)):
        return "S", tuple(_exact_key(entry) for entry in value)
    if isinstance(value, float):
        return "f", value.hex()
    if isinstance(value, (int, str)) or value is None:
        return type(value).__name__, value
    return "E", sympy.srepr(value)


def _remembered(memory: dict, key, compute):
    """``memory[key]``, computed by ``compute()`` the first time: the placements, motions,
    origins and merged bodies of a URDF read for several tips (a regression suite, a user
    trying tips) are the same computations again, on the same exact numbers, so they give
    the same expressions; nothing remembered is changed afterwards."""
    try:
        return memory[key]
    except KeyError:
        pass
    if len(memory) >= _REMEMBERED:
        memory.clear()
    memory[key] = value = compute()
    return value


@functools.lru_cache(maxsize=4096)
def _matrix(origin: Origin) -> sympy.ImmutableMatrix:
    """The 4x4 transform of a URDF origin, no rotation entry snapped on its own
    (:func:`symdyn.model.spatial.origin_transform`)."""
    return sympy.ImmutableMatrix(origin_transform(origin.xyz, origin.rpy))


def _translation(value):
    value = sympy.sympify(value)
    return value if value.is_Rational else value.evalf(30)


def _assemble(base, path, values, children, links, reader, memory=None):
    """The chain's coordinates ``[(joint, origin)]``, the bodies ``[(mass, com, inertia)]``
    (body 0 the base, its data unused), the named frames and the tool origin.  ``memory``
    (the file's :attr:`_Tree.memory`) keeps the placements, origins and bodies for the
    file's next tip: the same joints walked with the same locked values from the same
    body start give the same expressions, so they are worked out once per file."""
    memory = {} if memory is None else memory
    chain, placements = [], {base: _Placement(0, sympy.eye(4), key=("base", base))}
    current = placements[base]
    for joint in path:
        if joint.name in values:
            current = _placed_after(current, joint, values[joint.name], memory)
        elif joint.type in MOVABLE:
            chain.append((joint, _origin(_placed_after(current, joint, None, memory),
                                         memory)))
            current = _Placement(len(chain), sympy.eye(4), key=("after", joint.name,
                                                                 len(chain)))
        else:
            current = _placed_after(current, joint, None, memory)
        placements[joint.child] = current
    _place_off_chain(placements, children, values, memory)
    frames = [Frame(name, placement.body, _origin(placement, memory))
              for name, placement in sorted(placements.items(),
                                            key=lambda item: (item[1].body, item[0]))]
    tip = placements[path[-1].child] if path else placements[base]
    tool = _origin(tip, memory) if tip.body == len(chain) else None
    bodies = merged_bodies(placements, len(chain) + 1, links, reader, judged_only=(0,),
                           memory=memory)
    return chain, bodies, frames, tool


def _placed_after(placement, joint, value, memory) -> _Placement:
    """``placement`` followed by ``joint``'s origin and, unless ``value`` is None, its
    motion locked at ``value``; remembered in ``memory`` by the placement's key, the joint's
    name and the value's exact key (:func:`_exact_key`: 0 and 0.0 apart), which within one
    file determine the product."""
    key = (placement.key, joint.name, None if value is None else _exact_key(value))

    def compute():
        if value is None:
            placed = placement.then(_matrix(joint.origin), joint.origin)
        else:
            placed = placement.then(_matrix(joint.origin) * _motion(joint, value), None)
        return replace(placed, key=key)
    if placement.key is None:
        return compute()
    return _remembered(memory, ("placement", key), compute)


def _origin(placement, memory) -> Origin:
    """``placement.origin``, remembered in ``memory`` by the placement's key."""
    if placement.key is None:
        return placement.origin
    return _remembered(memory, ("origin", placement.key), lambda: placement.origin)


def merged_bodies(placements, count, links, reader, judged_only=(), memory=None) -> list:
    """``(mass, com, inertia)`` of each of ``count`` bodies, every URDF link with inertial
    data folded into the body it is placed on (``placements``: link name -> _Placement).
    The bodies in ``judged_only`` (whose data the caller does not use: a chain's base)
    are None: their links are judged, the body merged only where a verdict needs its
    scale.  ``memory``: the file's (:func:`_assemble`), or None."""
    bodies = [[] for _ in range(count)]
    for link_name, placement in placements.items():
        link = links[link_name]
        if link.has_inertial and link.mass != 0 or link.inertia != sympy.zeros(3, 3):
            bodies[placement.body].append((link, placement))
        elif not link.has_inertial:
            log.info("%s: link %r has no <inertial>: massless", reader.label, link_name)
    return [_merged(parts, reader, index not in judged_only, memory)
            for index, parts in enumerate(bodies)]


def _place_off_chain(placements, children, values, memory):
    """Place the links hanging off the chain's links (joints locked at ``values``), walking
    the tree with a stack (a URDF may be deep); ``memory`` as for :func:`_placed_after`."""
    stack = list(placements)
    while stack:
        link_name = stack.pop()
        for joint in children.get(link_name, ()):
            if joint.child in placements:
                continue
            value = values[joint.name] if joint.type in MOVABLE else None
            placements[joint.child] = _placed_after(placements[link_name], joint, value,
                                                    memory)
            stack.append(joint.child)


def _merged(parts, reader, used: bool = True, memory=None):
    """(mass, com, inertia about the com) of rigidly joined links ``[(link, placement)]``,
    in the body's frame (:func:`symdyn.model.inertia.combined_body`), each link's tensor
    judged against the body it is folded into (:func:`symdyn.model.inertia.judge_inertia`);
    the body and its scale remembered (:func:`_remembered`): in the file's ``memory`` by
    the links' names and placements' keys when all are known, and by the exact numbers.
    Not ``used``: None, the body merged only if a verdict depends on its scale."""
    named = memory is not None and all(placement.key is not None for _, placement in parts)

    def placed(link, placement):
        if not named:
            return _placed_link(link, placement.matrix)
        return _remembered(memory, ("placed", link.name, placement.key),
                           lambda: _placed_link(link, placement.matrix))

    def by_numbers():
        key = _exact_key([(link.mass, link.com, link.inertia, placement.matrix)
                          for link, placement in parts])
        return _remembered(_BODIES, key, lambda: _combined_and_scale(
            [placed(link, placement) for link, placement in parts]))

    def body_and_scale():
        if not named:
            return by_numbers()
        return _remembered(memory, ("body", tuple((link.name, placement.key)
                                                  for link, placement in parts)), by_numbers)
    for link, _ in parts:
        _judge(link, lambda: body_and_scale()[1], reader, memory if named else None)
    return body_and_scale()[0] if used else None


def _placed_link(link, placement) -> tuple:
    """(mass, com, inertia about the com) of a link at ``placement`` (4x4) in its body's
    frame: the com moved, the tensor turned as R I R^T."""
    rotation = placement[:3, :3]
    if rotation == sympy.eye(3):
        return link.mass, sympy.Matrix(link.com) + placement[:3, 3], link.inertia
    return (link.mass, rotation * sympy.Matrix(link.com) + placement[:3, 3],
            rotation * link.inertia * rotation.T)


def _combined_and_scale(placed) -> tuple:
    """(the body of the ``placed`` links, its largest principal moment or 0)."""
    body = combined_body(placed)
    try:
        scale = inertia_scale(body[2])
    except (ValueError, TypeError, ArithmeticError, np.linalg.LinAlgError):
        scale = 0.0
    return body, scale


def _verdict(tensor, body_scale, memory=None, name=None):
    """``judge_inertia(tensor, body_scale())``, with ``body_scale`` called only when the
    verdict depends on it: the scale enters only the verdict on an indefinite tensor,
    whose message states it, so the verdicts at scale 0 and at an infinite scale are the
    same exactly when no scale changes it.  The verdicts are remembered by the tensor's
    exact numbers (:func:`_remembered`), and in a file's ``memory`` by its link's ``name``
    as well; a tensor that cannot be checked raises as ``judge_inertia`` does."""
    def judged(scale):
        def by_numbers():
            return _remembered(_VERDICTS, (_exact_key(tensor), scale),
                               lambda: judge_inertia(tensor, scale))
        if memory is None:
            return by_numbers()
        return _remembered(memory, ("verdict", name, scale), by_numbers)
    verdict = judged(0.0)
    if verdict == judged(math.inf):
        return verdict
    return judged(body_scale())


def _judge(link, body_scale, reader, memory=None):
    """One error or warning about a link's inertia tensor, naming the link
    (``body_scale()``: the largest principal moment of the body it is folded into)."""
    if link.tensor is None:
        return
    where = f"link {link.name!r}, <inertial><inertia>"
    try:
        problem, message = _verdict(link.tensor, body_scale, memory, link.name)
    except (ValueError, TypeError, ArithmeticError, np.linalg.LinAlgError):
        problem, message = "the inertia tensor cannot be checked numerically", None
    if problem is not None:
        reader.fail(f"{where}: {problem}")
    if message is None:
        return
    message = f"link {link.name!r}: {message}"
    if reader.strict:
        reader.fail(f"{message} (refused: strict)")
    warnings.warn(f"{reader.label}: {message}; loaded anyway (strict=True or --strict "
                  "refuses it)", InertiaWarning, stacklevel=6)
