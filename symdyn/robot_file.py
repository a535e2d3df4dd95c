"""Reading and validating robot files (YAML, ``yaml.safe_load``, whitelist expressions).

See docs/DESIGN.md, "Robot file".  Every error names the file, the 1-based link and the key
and says what was expected; unknown keys are errors.
"""
from __future__ import annotations

import logging
import re
from importlib import resources
from pathlib import Path

import numpy as np
import sympy
import yaml

from .errors import ExpressionError, RobotFileError
from .expressions import to_expression
from .robot import MODIFIED, PRISMATIC, REVOLUTE, STANDARD, Link, Robot

log = logging.getLogger(__name__)

_NAME = re.compile(r"^[a-z][a-z0-9_]*$")
_TOP_KEYS = {"name", "convention", "gravity", "links", "kind", "description", "source"}
_LINK_KEYS = {"joint", "a", "alpha", "d", "theta", "mass", "com", "inertia", "friction",
              "motor", "name"}
_REQUIRED_LINK_KEYS = ("joint", "a", "alpha", "d", "mass")
_INERTIA_KEYS = ("xx", "yy", "zz", "xy", "xz", "yz")
_FRICTION_KEYS = ("viscous", "coulomb")
_MOTOR_KEYS = ("inertia", "gear_ratio")
_MAX_FILE_BYTES = 1_000_000


def bundled_robot_names() -> list[str]:
    """Names of the robot files shipped inside the package, sorted."""
    folder = resources.files("symdyn") / "robots"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml"))


def bundled_robot_path(name: str):
    """The path of the bundled robot file ``name`` (a Traversable)."""
    return resources.files("symdyn") / "robots" / f"{name}.yaml"


def resolve_robot_source(name_or_path) -> tuple[str, str]:
    """Find a robot file: a bundled name or a path.  Returns ``(label, text)``."""
    text_path = str(name_or_path)
    candidate = Path(text_path)
    if candidate.suffix in (".yaml", ".yml") or candidate.exists() or "/" in text_path:
        if not candidate.is_file():
            raise RobotFileError(f"no such robot file (bundled robots: "
                                 f"{', '.join(bundled_robot_names())})", path=text_path)
        if candidate.stat().st_size > _MAX_FILE_BYTES:
            raise RobotFileError("file is larger than 1 MB", path=text_path)
        try:
            return text_path, candidate.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as error:
            raise RobotFileError(f"cannot read the file: {error}", path=text_path) from None
    if text_path in bundled_robot_names():
        resource = bundled_robot_path(text_path)
        return f"{text_path} ({resource})", resource.read_text(encoding="utf-8")
    raise RobotFileError(
        f"unknown robot {text_path!r}: not a file and not a bundled robot "
        f"({', '.join(bundled_robot_names())})")


def load_document(name_or_path) -> tuple[str, dict]:
    """Read and YAML-parse a robot file; returns ``(label, mapping)``."""
    label, text = resolve_robot_source(name_or_path)
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise RobotFileError(f"not valid YAML: {error}", path=label) from None
    if not isinstance(document, dict):
        raise RobotFileError("expected a mapping with keys name, convention, gravity, links",
                             path=label)
    return label, document


def load_robot(name_or_path):
    """Load a robot from a bundled name (``"puma560"``) or a YAML file path.

    Parameters
    ----------
    name_or_path : str or os.PathLike

    Returns
    -------
    Robot or symdyn.quadrotor.Quadrotor
        A manipulator, or a quadrotor for files with ``kind: quadrotor``.

    Raises
    ------
    RobotFileError
        Naming the file, the link and the key of the first problem found.
    """
    label, document = load_document(name_or_path)
    kind = document.get("kind", "manipulator")
    if kind == "quadrotor":
        try:
            from .quadrotor import quadrotor_from_document
        except ImportError:
            raise RobotFileError("quadrotor files are not supported by this version",
                                 path=label, key="kind") from None
        return quadrotor_from_document(document, label)
    if kind != "manipulator":
        raise RobotFileError(f"expected 'manipulator' or 'quadrotor', got {kind!r}",
                             path=label, key="kind")
    return robot_from_document(document, label)


class _Reader:
    """Reads values with errors that carry the file, link and key."""

    def __init__(self, path: str):
        self.path = path

    def fail(self, message, link=None, key=None):
        raise RobotFileError(message, path=self.path, link=link, key=key)

    def unknown_keys(self, mapping, allowed, link=None, prefix=""):
        for key in mapping:
            if key not in allowed:
                self.fail(f"unknown key (allowed: {', '.join(sorted(allowed))})",
                          link=link, key=f"{prefix}{key}")

    def value(self, raw, link=None, key=None):
        try:
            expression = to_expression(raw)
        except ExpressionError as error:
            self.fail(f"bad expression: {error}", link=link, key=key)
        if expression.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
            self.fail("the value is not finite", link=link, key=key)
        return expression

    def vector(self, raw, length, link=None, key=None):
        if not isinstance(raw, (list, tuple)) or len(raw) != length:
            self.fail(f"expected a list of {length} values, got {raw!r}", link=link, key=key)
        return tuple(self.value(v, link, f"{key}[{i}]") for i, v in enumerate(raw))

    def mapping(self, raw, link, key):
        if not isinstance(raw, dict):
            self.fail(f"expected a mapping, got {raw!r}", link=link, key=key)
        return raw


def _numeric(expression) -> float | None:
    if expression.free_symbols:
        return None
    return float(expression)


def check_inertia(reader: _Reader, inertia: sympy.Matrix, link: int) -> None:
    """Reject an inertia tensor that is not PSD or breaks the triangle inequality.

    Only numeric tensors can be checked; a tensor with free symbols is accepted as is.
    """
    if any(e.free_symbols for e in inertia):
        return
    matrix = np.array(inertia.tolist(), dtype=float)
    scale = max(1.0, float(np.abs(matrix).max()))
    tolerance = 1e-12 * scale
    principal = np.linalg.eigvalsh(matrix)
    if principal.min() < -tolerance:
        reader.fail(f"inertia tensor is not positive semidefinite (principal moments "
                    f"{principal.tolist()})", link=link, key="inertia")
    a, b, c = principal
    for first, second, third in ((a, b, c), (b, c, a), (c, a, b)):
        if first + second < third - tolerance:
            reader.fail(f"inertia breaks the triangle inequality (principal moments "
                        f"{principal.tolist()}: each must be at most the sum of the other two)",
                        link=link, key="inertia")


def _read_link(reader: _Reader, raw, index: int) -> Link:
    number = index + 1
    reader.mapping(raw, number, "links")
    reader.unknown_keys(raw, _LINK_KEYS, link=number)
    for key in _REQUIRED_LINK_KEYS:
        if key not in raw:
            reader.fail("missing key", link=number, key=key)
    joint = raw["joint"]
    if joint not in (REVOLUTE, PRISMATIC):
        reader.fail(f"expected 'revolute' or 'prismatic', got {joint!r}", link=number,
                    key="joint")
    values = {key: reader.value(raw[key], number, key) for key in ("a", "alpha", "d", "mass")}
    values["theta"] = reader.value(raw.get("theta", 0), number, "theta")
    mass = _numeric(values["mass"])
    if mass is not None and mass < 0:
        reader.fail(f"mass must not be negative, got {mass}", link=number, key="mass")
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
        number_value = _numeric(value)
        if number_value is not None and number_value < 0:
            reader.fail(f"friction coefficients must not be negative, got {number_value}",
                        link=number, key=key)
    motor = reader.mapping(raw.get("motor", {}), number, "motor")
    reader.unknown_keys(motor, set(_MOTOR_KEYS), link=number, prefix="motor.")
    motor_inertia = reader.value(motor.get("inertia", 0), number, "motor.inertia")
    gear_ratio = reader.value(motor.get("gear_ratio", 1), number, "motor.gear_ratio")
    inertia_value = _numeric(motor_inertia)
    if inertia_value is not None and inertia_value < 0:
        reader.fail(f"motor inertia must not be negative, got {inertia_value}", link=number,
                    key="motor.inertia")
    link = Link(joint=joint, a=values["a"], alpha=values["alpha"], d=values["d"],
                theta=values["theta"], mass=values["mass"], com=com, inertia=inertia,
                viscous=viscous, coulomb=coulomb, motor_inertia=motor_inertia,
                gear_ratio=gear_ratio)
    check_inertia(reader, link.inertia_matrix, number)
    return link


def robot_from_document(document: dict, path: str = "<memory>") -> Robot:
    """Validate a parsed robot mapping and build the :class:`Robot`."""
    reader = _Reader(path)
    reader.unknown_keys(document, _TOP_KEYS)
    for key in ("name", "convention", "links"):
        if key not in document:
            reader.fail("missing key", key=key)
    name = document["name"]
    if not isinstance(name, str) or not _NAME.match(name):
        reader.fail(f"expected a name matching [a-z][a-z0-9_]*, got {name!r}", key="name")
    convention = document["convention"]
    if convention not in (STANDARD, MODIFIED):
        reader.fail(f"expected 'standard' or 'modified', got {convention!r}", key="convention")
    gravity = reader.vector(document.get("gravity", [0, 0, -9.81]), 3, key="gravity")
    links_raw = document["links"]
    if not isinstance(links_raw, list) or not links_raw:
        reader.fail("expected a non-empty list of links", key="links")
    if len(links_raw) > 12:
        reader.fail(f"at most 12 links are supported, got {len(links_raw)}", key="links")
    links = tuple(_read_link(reader, raw, i) for i, raw in enumerate(links_raw))
    robot = Robot(name=name, convention=convention, gravity=gravity, links=links, source=path)
    log.debug("loaded %s: %d links, parameters %s", name, robot.dof, robot.parameter_names)
    return robot
