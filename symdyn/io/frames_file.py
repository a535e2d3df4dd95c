"""The general-frame keys of a manipulator's robot file: per-link ``origin: {xyz, rpy}``,
``axis`` and ``limits``, and the top-level ``base``, ``tool`` and ``frames``.

    base:  {xyz: [0, 0, 0.5], rpy: [pi, 0, 0]}     # frame 0 in the world frame of gravity
    tool:  {xyz: [0, 0, 0.1], rpy: [0, 0, 0]}      # the tool (fk) frame in the last link frame
    frames:                                         # named frames fixed to links (0: base)
      - {name: camera, link: 3, xyz: [0.05, 0, 0], rpy: [0, pi/2, 0]}
    links:
      - joint: revolute                    # revolute | continuous | prismatic
        origin: {xyz: [0, 0, 0.089], rpy: [0, 0, 0]}   # from the previous link frame
        axis: [0, 1, 0]                    # unit axis in this link's frame (default z)
        limits: {lower: -3.14, upper: 3.14, velocity: 3.15, effort: 150}
        mass: ..., com: ..., inertia: ...  # in this link's (the joint's child) frame

Values are numbers or whitelist expressions as everywhere in robot files; angles and axis
components near the special values are made exact (:mod:`symdyn.model.exact`).
"""
from __future__ import annotations

from ..errors import bounded_repr
from ..model.joints import Frame, Limits, Origin, unit_axis
from .reader import Reader, numeric_value

ORIGIN_KEYS = ("xyz", "rpy")
LIMIT_KEYS = ("lower", "upper", "velocity", "effort")


def read_origin(reader: Reader, raw, link=None, key="origin") -> Origin:
    """An ``{xyz, rpy}`` mapping (each optional, default zeros)."""
    reader.mapping(raw, link, key)
    reader.unknown_keys(raw, set(ORIGIN_KEYS), link=link, prefix=f"{key}.")
    xyz = reader.vector(raw.get("xyz", [0, 0, 0]), 3, link, f"{key}.xyz")
    rpy = reader.vector(raw.get("rpy", [0, 0, 0]), 3, link, f"{key}.rpy")
    return Origin(xyz, rpy)


def read_axis(reader: Reader, raw, link) -> tuple:
    """A numeric joint axis, scaled to unit length."""
    values = reader.vector(raw, 3, link, "axis")
    try:
        return unit_axis(values)
    except ValueError as error:
        reader.fail(str(error), link=link, key="axis")


def read_limits(reader: Reader, raw, link, continuous: bool) -> Limits:
    reader.mapping(raw, link, "limits")
    reader.unknown_keys(raw, set(LIMIT_KEYS), link=link, prefix="limits.")
    values = {}
    for key in LIMIT_KEYS:
        if key not in raw:
            continue
        value = numeric_value(reader.value(raw[key], link, f"limits.{key}"))
        if value is None:
            reader.fail("limits must be numbers", link=link, key=f"limits.{key}")
        if key in ("velocity", "effort") and value < 0:
            reader.fail(f"must not be negative, got {value}", link=link, key=f"limits.{key}")
        values[key] = value
    if continuous and ("lower" in values or "upper" in values):
        reader.fail("a continuous joint has no position limits", link=link, key="limits")
    if values.get("lower", float("-inf")) > values.get("upper", float("inf")):
        reader.fail("lower is above upper", link=link, key="limits")
    return Limits(**values)


def read_frames(reader: Reader, raw, links: int, numbers: dict | None = None) -> tuple:
    """``frames``: a list of ``{name, link, xyz, rpy}`` (link 0 is the base frame);
    ``numbers`` maps the link names a file may give as ``link`` to their numbers (trees)."""
    if not isinstance(raw, list):
        reader.fail(f"expected a list of frames, got {bounded_repr(raw)}", key="frames")
    frames, names = [], set()
    for index, item in enumerate(raw):
        key = f"frames[{index}]"
        reader.mapping(item, None, key)
        reader.unknown_keys(item, {"name", "link", *ORIGIN_KEYS}, prefix=f"{key}.")
        name = item.get("name")
        if not isinstance(name, str) or not name:
            reader.fail("expected a frame name", key=f"{key}.name")
        if name in names:
            reader.fail(f"frame name {name!r} is taken", key=f"{key}.name")
        names.add(name)
        link = item.get("link")
        if numbers is not None and isinstance(link, str) and link in numbers:
            link = numbers[link]
        if not isinstance(link, int) or isinstance(link, bool) or not 0 <= link <= links:
            named = "a link name, base or " if numbers is not None else ""
            reader.fail(f"expected {named}a link number 0..{links}, got {bounded_repr(link)}",
                        key=f"{key}.link")
        origin = read_origin(reader, {k: item[k] for k in ORIGIN_KEYS if k in item}, None, key)
        frames.append(Frame(name, link, origin))
    return tuple(frames)
