"""Writing a manipulator as a robot file (YAML), the form ``symdyn convert`` produces.

The file reads back as the same robot (``load_robot(path) == robot``): exact decimals are
written as numbers (or, beyond 15 significant digits, as quoted decimal strings, which the
expression parser reads exactly), other rationals and multiples of pi as expression strings
(``1/3``, ``pi/2``), free parameters as expressions.  General joint frames are written with
``origin``/``axis``, DH rows with their four parameters.
"""
from __future__ import annotations

import sympy
import yaml

from ..model.robot import GENERAL, Robot
from ..model.mimic import refuse_mimic

_DECIMAL_DIGITS = 15


def _decimal_text(value: sympy.Rational) -> str | None:
    """The exact decimal numeral of a rational whose denominator is 2^a 5^b, else None."""
    q = int(value.q)
    twos = fives = 0
    while q % 2 == 0:
        q //= 2
        twos += 1
    while q % 5 == 0:
        q //= 5
        fives += 1
    if q != 1:
        return None
    places = max(twos, fives)
    scaled = abs(int(value.p)) * 10 ** places // int(value.q)
    digits = str(scaled).rjust(places + 1, "0")
    whole, fraction = digits[:len(digits) - places], digits[len(digits) - places:]
    text = f"{whole}.{fraction}".rstrip("0").rstrip(".") if places else whole
    return ("-" if value < 0 else "") + text


def scalar(value):
    """A YAML scalar for a robot-file value (see the module docstring)."""
    value = sympy.sympify(value)
    if value.is_Integer:
        return int(value)
    if value.is_Float:
        return float(value)
    if value.is_Rational:
        text = _decimal_text(value)
        if text is None:
            return str(value)
        significant = len(text.lstrip("-").replace(".", "").lstrip("0"))
        return float(text) if significant <= _DECIMAL_DIGITS else text
    return str(value)


def _flow(value) -> str:
    text = yaml.safe_dump(value, default_flow_style=True, width=10_000, sort_keys=False).strip()
    return text[:-3].strip() if text.endswith("\n...") else text


def _origin(origin) -> dict:
    return {"xyz": [scalar(v) for v in origin.xyz], "rpy": [scalar(v) for v in origin.rpy]}


def robot_to_yaml(robot: Robot, comment: str = "", identified: dict | None = None) -> str:
    """The robot-file text of ``robot`` (a manipulator), with ``comment`` lines on top and
    the ``identified`` key (``{"physically_consistent": bool}``) when given."""
    refuse_mimic(robot, "writing a robot file")
    lines = [f"# {line}".rstrip() for line in comment.splitlines()]
    lines.append(f"name: {robot.name}")
    if identified is not None:
        lines.append(f"identified: {_flow(identified)}")
    if robot.convention != GENERAL:
        lines.append(f"convention: {robot.convention}")
    lines.append(f"gravity: {_flow([scalar(g) for g in robot.gravity])}")
    if robot.base is not None:
        lines.append(f"base: {_flow(_origin(robot.base))}")
    if robot.tool is not None:
        lines.append(f"tool: {_flow(_origin(robot.tool))}")
    _append_frames(lines, robot.frames)
    lines.append("links:")
    for link in robot.links:
        _append_link(lines, _link_entries(link))
    return "\n".join(lines) + "\n"


def _link_entries(link) -> list:
    """``[(key, value)]`` of one link of a robot file."""
    entries = []
    if link.name is not None:
        entries.append(("name", link.name))
    entries.append(("joint", link.joint))
    if link.is_general:
        entries.append(("origin", _origin(link.origin)))
        entries.append(("axis", [scalar(v) for v in link.axis]))
    else:
        entries += [(key, scalar(getattr(link, key))) for key in ("a", "alpha", "d", "theta")]
    entries.append(("mass", scalar(link.mass)))
    entries.append(("com", [scalar(c) for c in link.com]))
    entries.append(("inertia", _inertia(link.inertia)))
    if link.viscous != 0 or link.coulomb != 0:
        entries.append(("friction", {"viscous": scalar(link.viscous),
                                     "coulomb": scalar(link.coulomb)}))
    if link.motor_inertia != 0 or link.gear_ratio != 1:
        entries.append(("motor", {"inertia": scalar(link.motor_inertia),
                                  "gear_ratio": scalar(link.gear_ratio)}))
    if not link.limits.is_empty:
        entries.append(("limits", link.limits.as_dict()))
    return entries


def _inertia(six) -> dict:
    return dict(zip(("xx", "yy", "zz", "xy", "xz", "yz"), (scalar(v) for v in six)))


def _append_frames(lines, frames):
    if frames:
        lines.append("frames:")
        for frame in frames:
            entry = {"name": frame.name, "link": frame.link, **_origin(frame.origin)}
            lines.append(f"  - {_flow(entry)}")


def _append_link(lines, entries):
    for index, (key, value) in enumerate(entries):
        prefix = "  - " if index == 0 else "    "
        lines.append(f"{prefix}{key}: {_flow(value)}")


def tree_to_yaml(robot, comment: str = "") -> str:
    """The tree-file text (:mod:`symdyn.io.tree_file`) of a
    :class:`~symdyn.model.tree.TreeRobot`, which reads back as the same robot: every link
    with its ``name`` (``joint<k>`` where it has none), ``body`` and ``parent``, frames on
    links by number, rotors on bodies by number, ``kind: tree`` so that a chain stays a
    tree."""
    names = robot.joint_names
    lines = [f"# {line}".rstrip() for line in comment.splitlines()]
    lines += [f"name: {robot.name}", "kind: tree",
              f"gravity: {_flow([scalar(g) for g in robot.gravity])}", f"base: {robot.base}"]
    if robot.floating:
        body = robot.base_body
        entry = {"name": robot.base_name, "mass": scalar(body.mass),
                 "com": [scalar(c) for c in body.com], "inertia": _inertia(body.inertia)}
        lines.append(f"base_body: {_flow(entry)}")
    else:
        lines.append(f"base_body: {_flow({'name': robot.base_name})}")
    _append_frames(lines, robot.frames)
    lines.append("links:")
    for index, (link, parent) in enumerate(zip(robot.links, robot.parents)):
        entries = _link_entries(link)
        if link.name is None:
            entries.insert(0, ("name", names[index]))
        entries[1:1] = [("body", robot.link_names[index]),
                        ("parent", "base" if parent == -1 else names[parent])]
        _append_link(lines, entries)
    _append_rotors(lines, robot.rotors)
    return "\n".join(lines) + "\n"


def _append_rotors(lines, rotors):
    if rotors:
        lines.append("rotors:")
        for rotor in rotors:
            entry = {"name": rotor.name, "link": rotor.body,
                     "xyz": [scalar(v) for v in rotor.position],
                     "axis": [scalar(v) for v in rotor.axis], "spin": rotor.spin,
                     "thrust_coefficient": scalar(rotor.thrust_coefficient),
                     "drag_coefficient": scalar(rotor.drag_coefficient)}
            lines.append(f"  - {_flow(entry)}")
