"""Reading a kinematic tree's robot file (YAML) into a :class:`~symdyn.model.tree.TreeRobot`.

A manipulator file (:mod:`symdyn.io.manipulator_file`, general joint frames) becomes a tree
file with a ``parent`` per link or a floating base::

    name: walker
    base: floating                  # fixed (default) | floating
    base_body: {name: torso, mass: 10, com: [0, 0, 0], inertia: {xx: 0.1, yy: 0.1, zz: 0.1}}
                                    # (a fixed base, the world, takes only a name)
    frames:                         # optional: link by name (or number; 0/base: the base body)
      - {name: left_foot, link: left_knee, xyz: [0, 0, -0.4]}
    rotors:                         # optional (aerial manipulators): symdyn.io.rotor_file
      - {name: front, link: base, xyz: [0.1, 0, 0], axis: [0, 0, 1], spin: 1,
         thrust_coefficient: 3e-8, drag_coefficient: 7e-10}
    links:
      - name: left_hip              # the joint's name, which ``parent`` refers to
        body: left_thigh            # optional: the body's name (default link<k>)
        parent: base                # a link's name; absent or base: the base body
        joint: revolute             # and every key of a general-frame link
        origin: {xyz: [0, 0.1, 0]}  # in the parent body's frame
        axis: [0, 1, 0]
        mass: 1
        ...

In a file where no link has ``parent`` the links form a chain (each on the one before); once
any link has one, a link without ``parent`` hangs from the base body.  Links are listed
parents first (q and v follow the file's order).  ``base: floating`` needs ``base_body``
(its mass, centre of mass and inertia in the base frame): Pinocchio's free flyer
(:mod:`symdyn.model.tree`).  A file whose links form a chain on a fixed base is an ordinary
manipulator (``symdyn.io.manipulator_file`` reads it as today).  Errors name the file, the
link and the key: an unknown parent, a link that is its own parent, a cycle of parents, a
parent listed after its child, a floating base without ``base_body``.
"""
from __future__ import annotations

import logging
from dataclasses import replace

from ..errors import bounded_repr
from ..model.robot import GENERAL, Robot
from ..model.tree import BASES, FIXED, FLOATING, RigidBody, TreeRobot
from .frames_file import read_frames
from .manipulator_file import read_link, robot_from_document
from .reader import Reader, numeric_value
from .rotor_file import read_rotors, rotor_places

log = logging.getLogger(__name__)

#: at most this many links in a tree file (as for URDF trees)
MAX_TREE_LINKS = 128
#: the parent name of a link on the base body
BASE = "base"
TREE_KEYS = {"parent", "body"}
_TOP_KEYS = {"name", "gravity", "links", "kind", "description", "source", "base",
             "base_body", "frames", "convention", "rotors"}
_BODY_KEYS = {"name", "mass", "com", "inertia"}
_INERTIA_KEYS = ("xx", "yy", "zz", "xy", "xz", "yz")


def is_tree_document(document) -> bool:
    """Whether a parsed robot file is a tree: ``kind: tree``, a floating base or a
    ``parent`` key on any link."""
    if not isinstance(document, dict):
        return False
    links = document.get("links")
    return (document.get("kind") == "tree" or document.get("base") == FLOATING
            or (isinstance(links, list)
                and any(isinstance(raw, dict) and "parent" in raw for raw in links)))


def robot_or_tree_from_document(document: dict, path: str = "<memory>",
                                strict: bool = False):
    """The reader of a robot file without ``kind`` (or ``kind: manipulator``): a
    manipulator (:func:`symdyn.io.manipulator_file.robot_from_document`, as always) unless
    the file is a tree (:func:`is_tree_document`) whose links do not form a chain on a
    fixed base; then the :class:`TreeRobot`."""
    if not is_tree_document(document):
        return robot_from_document(document, path, strict)
    robot = tree_from_document(document, path, strict)
    if robot.floating or not robot.is_chain or document.get("kind") == "tree":
        return robot
    return Robot(name=robot.name, convention=GENERAL, gravity=robot.gravity,
                 links=robot.links, source=path, frames=robot.frames)


def tree_from_document(document: dict, path: str = "<memory>",
                       strict: bool = False) -> TreeRobot:
    """Validate a parsed tree file and build the :class:`TreeRobot` (module docstring).

    Raises
    ------
    RobotFileError
        Naming the file, the 1-based link and the key of the first problem found.
    """
    reader = Reader(path, strict)
    reader.unknown_keys(document, _TOP_KEYS)
    for key in ("name", "links"):
        if key not in document:
            reader.fail("missing key", key=key)
    name = reader.name(document["name"])
    if document.get("convention", "general") != "general":
        reader.fail("a tree's links are general joint frames (origin, axis): no "
                    "convention", key="convention")
    gravity = reader.vector(document.get("gravity", [0, 0, -9.81]), 3, key="gravity")
    base = _read_base(reader, document)
    links_raw = document["links"]
    if not isinstance(links_raw, list) or not links_raw:
        reader.fail("expected a non-empty list of links", key="links")
    if len(links_raw) > MAX_TREE_LINKS:
        reader.fail(f"at most {MAX_TREE_LINKS} links are supported, got {len(links_raw)}",
                    key="links")
    links, body_names = [], []
    for index, raw in enumerate(links_raw):
        reader.mapping(raw, index + 1, "links")
        link = read_link(reader, {k: v for k, v in raw.items() if k not in TREE_KEYS}, index)
        if not link.is_general:
            reader.fail("a tree's links are general joint frames: give origin and axis, "
                        "not DH parameters", link=index + 1, key="origin")
        links.append(link)
        body = raw.get("body", f"link{index + 1}")
        if not isinstance(body, str) or not body:
            reader.fail(f"expected a body name, got {bounded_repr(body)}", link=index + 1,
                        key="body")
        body_names.append(body)
    parents = _read_parents(reader, links_raw, links)
    if base == FLOATING:
        base_body, base_name = _read_base_body(reader, document["base_body"])
    else:
        base_body, base_name = RigidBody(), _body_name(reader, document.get("base_body", {}))
    frames = (_read_tree_frames(reader, document["frames"], links)
              if "frames" in document else ())
    robot = TreeRobot(name=name, links=tuple(links), parents=parents, base=base,
                      base_body=base_body, gravity=gravity, frames=frames,
                      base_name=base_name, link_names=tuple(body_names), source=path)
    if "rotors" in document:
        robot = replace(robot, rotors=read_rotors(reader, document["rotors"], rotor_places(
            robot, _link_numbers(links))))
    reader.warn_unphysical()
    log.debug("loaded the tree %s: %d links, base %s", name, robot.dof, robot.base)
    return robot


def _read_base(reader, document) -> str:
    base = document.get("base", FIXED)
    if base not in BASES:
        reader.fail(f"a tree's base is {' or '.join(repr(b) for b in BASES)}, got "
                    f"{bounded_repr(base)} (a mounting transform is not supported for "
                    "trees)", key="base")
    if base == FLOATING and "base_body" not in document:
        reader.fail("missing key: a floating base needs its body's mass, com and inertia "
                    "(base_body: {mass: ..., com: [...], inertia: {...}})", key="base_body")
    if base != FLOATING and "base_body" in document and (
            not isinstance(document["base_body"], dict) or set(document["base_body"]) - {"name"}):
        reader.fail("a fixed base is the world: its base_body takes only a name (mass, com "
                    "and inertia are those of a floating base, base: floating)",
                    key="base_body")
    return base


def _read_base_body(reader, raw) -> tuple:
    """``(RigidBody, name)`` of ``base_body``."""
    reader.mapping(raw, None, "base_body")
    reader.unknown_keys(raw, _BODY_KEYS, prefix="base_body.")
    if "mass" not in raw:
        reader.fail("missing key: the floating base's mass", key="base_body.mass")
    mass = reader.value(raw["mass"], None, "base_body.mass")
    value = numeric_value(mass)
    if value is not None and value <= 0:
        reader.physical(f"a floating base needs a positive mass, got {value}",
                        key="base_body.mass")
    com = reader.vector(raw.get("com", [0, 0, 0]), 3, None, "base_body.com")
    inertia_raw = reader.mapping(raw.get("inertia", {}), None, "base_body.inertia")
    reader.unknown_keys(inertia_raw, set(_INERTIA_KEYS), prefix="base_body.inertia.")
    inertia = tuple(reader.value(inertia_raw.get(k, 0), None, f"base_body.inertia.{k}")
                    for k in _INERTIA_KEYS)
    body = RigidBody(mass, com, inertia)
    reader.inertia(body.inertia_matrix, None, "base_body.inertia")
    return body, _body_name(reader, raw)


def _body_name(reader, raw) -> str:
    name = raw.get("name", BASE)
    if not isinstance(name, str) or not name:
        reader.fail(f"expected a body name, got {bounded_repr(name)}", key="base_body.name")
    return name


def _read_parents(reader, links_raw, links) -> tuple:
    """``parents[k]``: the index of link k's parent, -1 for the base body; the links'
    order checked (parents first) after cycles, so that a cycle is named as one."""
    count = len(links)
    if not any("parent" in raw for raw in links_raw):
        return tuple(range(-1, count - 1))
    index_of = {}
    for index, link in enumerate(links):
        if link.name is not None:
            if link.name in index_of or link.name == BASE:
                reader.fail(f"link name {link.name!r} is taken"
                            + (" (base is the base body)" if link.name == BASE else ""),
                            link=index + 1, key="name")
            index_of[link.name] = index
    parents = []
    for index, raw in enumerate(links_raw):
        parent = raw.get("parent", BASE)
        if not isinstance(parent, str):
            reader.fail(f"expected the name of a link or base, got {bounded_repr(parent)}",
                        link=index + 1, key="parent")
        if parent == BASE:
            parents.append(-1)
            continue
        if parent not in index_of:
            names = ", ".join(list(index_of)[:20])
            reader.fail(f"no link named {bounded_repr(parent)} (links: {names or 'none named'};"
                        f" base: the base body)", link=index + 1, key="parent")
        if index_of[parent] == index:
            reader.fail(f"link {parent!r} is its own parent", link=index + 1, key="parent")
        parents.append(index_of[parent])
    for start in range(count):
        seen, body = [], start
        while body != -1 and body not in seen:
            seen.append(body)
            body = parents[body]
        if body == start:
            cycle = " -> ".join(links[b].name for b in [*seen, start])
            reader.fail(f"the parents form a cycle ({cycle}): no link of it reaches the base",
                        link=start + 1, key="parent")
    for index, parent in enumerate(parents):
        if parent > index:
            reader.fail(f"parent {links[parent].name!r} is listed after this link: list "
                        "parents before their children (q follows the file's order)",
                        link=index + 1, key="parent")
    return tuple(parents)


def _link_numbers(links) -> dict:
    """{name: number} of the names a file gives bodies by: the links' (joint) names, k
    for link k, and ``base``, 0."""
    numbers = {link.name: index + 1 for index, link in enumerate(links) if link.name}
    numbers[BASE] = 0
    return numbers


def _read_tree_frames(reader, raw, links) -> tuple:
    """``frames``: ``{name, link, xyz, rpy}``, ``link`` a link's name, ``base`` or a
    number (0 the base body, k link k)."""
    return read_frames(reader, raw, len(links), _link_numbers(links))


__all__ = ["MAX_TREE_LINKS", "is_tree_document", "robot_or_tree_from_document",
           "tree_from_document"]
