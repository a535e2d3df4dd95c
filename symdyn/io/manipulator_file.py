"""Reading a manipulator's robot file (a Denavit–Hartenberg table, or general joint frames,
with inertial data).

See docs/DESIGN.md, "Robot file".  Every error names the file, the 1-based link and the key
and says what was expected; unknown keys are errors.  The general-frame keys (``origin``,
``axis``, ``limits``, ``base``, ``tool``, ``frames``) are read by
:mod:`symdyn.io.frames_file`.
"""
from __future__ import annotations

import logging

from ..errors import bounded_repr
from ..model.joints import Limits
from ..model.robot import GENERAL, MODIFIED, PRISMATIC, REVOLUTE, STANDARD, Link, Robot
from .frames_file import read_axis, read_frames, read_limits, read_origin
from .reader import Reader, numeric_value

log = logging.getLogger(__name__)

_TOP_KEYS = {"name", "convention", "gravity", "links", "kind", "description", "source",
             "base", "tool", "frames", "identified"}
_IDENTIFIED_KEYS = {"physically_consistent"}
_DH_KEYS = ("a", "alpha", "d", "theta")
_GENERAL_KEYS = ("origin", "axis")
_LINK_KEYS = {*_DH_KEYS, *_GENERAL_KEYS, "joint", "mass", "com", "inertia", "friction",
              "motor", "name", "limits"}
_REQUIRED_LINK_KEYS = ("joint", "a", "alpha", "d", "mass")
_REQUIRED_GENERAL_KEYS = ("joint", "mass")
CONTINUOUS = "continuous"
_INERTIA_KEYS = ("xx", "yy", "zz", "xy", "xz", "yz")
_FRICTION_KEYS = ("viscous", "coulomb")
_MOTOR_KEYS = ("inertia", "gear_ratio")


def read_link(reader: Reader, raw, index: int) -> Link:
    """Link ``index`` (0-based) of a robot file: a DH row or a general joint frame."""
    number = index + 1
    reader.mapping(raw, number, "links")
    reader.unknown_keys(raw, _LINK_KEYS, link=number)
    general = any(key in raw for key in _GENERAL_KEYS)
    if general:
        for key in _DH_KEYS:
            if key in raw:
                reader.fail("a link with origin/axis (a general joint frame) takes no DH "
                            "parameters", link=number, key=key)
    for key in _REQUIRED_GENERAL_KEYS if general else _REQUIRED_LINK_KEYS:
        if key not in raw:
            reader.fail("missing key", link=number, key=key)
    joint = raw["joint"]
    if joint not in (REVOLUTE, PRISMATIC, CONTINUOUS):
        reader.fail(f"expected 'revolute', 'continuous' or 'prismatic', got "
                    f"{bounded_repr(joint)}", link=number, key="joint")
    continuous = joint == CONTINUOUS
    joint = REVOLUTE if continuous else joint
    values = {"mass": reader.value(raw["mass"], number, "mass")}
    for key in ("a", "alpha", "d", "theta"):
        values[key] = reader.value(raw.get(key, 0), number, key)
    mass = numeric_value(values["mass"])
    if mass is not None and mass < 0:
        reader.physical(f"mass must not be negative, got {mass}", link=number, key="mass")
    com = reader.vector(raw.get("com", [0, 0, 0]), 3, number, "com")
    inertia_raw = reader.mapping(raw.get("inertia", {}), number, "inertia")
    reader.unknown_keys(inertia_raw, set(_INERTIA_KEYS), link=number, prefix="inertia.")
    inertia = tuple(reader.value(inertia_raw.get(k, 0), number, f"inertia.{k}")
                    for k in _INERTIA_KEYS)
    friction = reader.mapping(raw.get("friction", {}), number, "friction")
    reader.unknown_keys(friction, set(_FRICTION_KEYS), link=number, prefix="friction.")
    viscous = reader.value(friction.get("viscous", 0), number, "friction.viscous")
    coulomb = reader.value(friction.get("coulomb", 0), number, "friction.coulomb")
    for key, value in (("friction.viscous", viscous), ("friction.coulomb", coulomb)):
        number_value = numeric_value(value)
        if number_value is not None and number_value < 0:
            reader.physical(f"friction coefficients must not be negative, got "
                            f"{number_value}", link=number, key=key)
    motor = reader.mapping(raw.get("motor", {}), number, "motor")
    reader.unknown_keys(motor, set(_MOTOR_KEYS), link=number, prefix="motor.")
    motor_inertia = reader.value(motor.get("inertia", 0), number, "motor.inertia")
    gear_ratio = reader.value(motor.get("gear_ratio", 1), number, "motor.gear_ratio")
    inertia_value = numeric_value(motor_inertia)
    if inertia_value is not None and inertia_value < 0:
        reader.physical(f"motor inertia must not be negative, got {inertia_value}",
                        link=number, key="motor.inertia")
    name = raw.get("name")
    if name is not None and not isinstance(name, str):
        reader.fail(f"expected a joint name, got {name!r}", link=number, key="name")
    limits = (read_limits(reader, raw["limits"], number, continuous) if "limits" in raw
              else Limits())
    options = dict(viscous=viscous, coulomb=coulomb, motor_inertia=motor_inertia,
                   gear_ratio=gear_ratio, name=name, limits=limits)
    if general:
        origin = read_origin(reader, raw.get("origin", {}), number)
        axis = read_axis(reader, raw.get("axis", [0, 0, 1]), number)
        link = Link.general(joint, origin, axis, values["mass"], com, inertia, **options)
    else:
        link = Link(joint=joint, a=values["a"], alpha=values["alpha"], d=values["d"],
                    theta=values["theta"], mass=values["mass"], com=com, inertia=inertia,
                    **options)
    reader.inertia(link.inertia_matrix, number)
    return link


def _physically_consistent(reader: Reader, raw) -> bool:
    """The ``identified`` key (written by ``symdyn identify``): ``{physically_consistent:
    true|false}``; false lets the set's physical problems load with one warning."""
    reader.mapping(raw, None, "identified")
    reader.unknown_keys(raw, _IDENTIFIED_KEYS, prefix="identified.")
    value = raw.get("physically_consistent")
    if not isinstance(value, bool):
        reader.fail(f"expected true or false, got {bounded_repr(value)}",
                    key="identified.physically_consistent")
    return value


def robot_from_document(document: dict, path: str = "<memory>", strict: bool = False) -> Robot:
    """Validate a parsed robot mapping and build the :class:`Robot`.

    ``strict``: refuse inertia tensors that break the triangle inequality (by default they
    load with an :class:`~symdyn.errors.InertiaWarning` per link)."""
    reader = Reader(path, strict)
    reader.unknown_keys(document, _TOP_KEYS)
    if "identified" in document:
        reader.unphysical_allowed = not _physically_consistent(reader, document["identified"])
    for key in ("name", "links"):
        if key not in document:
            reader.fail("missing key", key=key)
    name = reader.name(document["name"])
    links_raw = document["links"]
    dh_rows = isinstance(links_raw, list) and any(
        isinstance(raw, dict) and not any(k in raw for k in _GENERAL_KEYS) for raw in links_raw)
    if "convention" not in document and dh_rows:
        reader.fail("missing key (the links have DH parameters)", key="convention")
    convention = document.get("convention", GENERAL)
    if convention not in (STANDARD, MODIFIED, GENERAL) or (convention == GENERAL and dh_rows):
        reader.fail(f"expected 'standard' or 'modified'{'' if dh_rows else ' or general'}, "
                    f"got {bounded_repr(convention)}", key="convention")
    gravity = reader.vector(document.get("gravity", [0, 0, -9.81]), 3, key="gravity")
    links_raw = document["links"]
    if not isinstance(links_raw, list) or not links_raw:
        reader.fail("expected a non-empty list of links", key="links")
    if len(links_raw) > 12:
        reader.fail(f"at most 12 links are supported, got {len(links_raw)}", key="links")
    links = tuple(read_link(reader, raw, i) for i, raw in enumerate(links_raw))
    base = read_origin(reader, document["base"], key="base") if "base" in document else None
    tool = read_origin(reader, document["tool"], key="tool") if "tool" in document else None
    frames = read_frames(reader, document["frames"], len(links)) if "frames" in document else ()
    robot = Robot(name=name, convention=convention, gravity=gravity, links=links, source=path,
                  base=base, tool=tool, frames=frames)
    reader.warn_unphysical()
    log.debug("loaded %s: %d links, parameters %s", name, robot.dof, robot.parameter_names)
    return robot
