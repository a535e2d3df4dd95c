"""Reading a tree's rotors (aerial manipulators): the ``rotors`` key of a tree file, or a
small rotor file written beside a URDF (``symdyn ... robot.urdf --floating --rotors
rotors.yaml``, ``load_robot(path, floating=True, rotors="rotors.yaml")``)::

    thrust_coefficient: 5.84e-6       # optional defaults for every rotor: k_f (N s^2)
    drag_coefficient: 3.504e-7        # k_m (N m s^2)
    rotors:
      - name: rotor1
        link: base_link               # a body, or a link/frame fixed to one (URDF link name)
        xyz: [0.2, 0, 0.05]           # the rotor's centre in that link's frame (m)
        axis: [0, 0, 1]               # its thrust direction in that link's frame (made unit)
        spin: 1                       # +1: spins counter-clockwise about axis, -1: clockwise
        thrust_coefficient: 5.84e-6   # optional here when given above
        drag_coefficient: 3.504e-7

Rotor i pushes with k_f u_i^2 along its axis and turns its body by -spin k_m u_i^2 about
it (:mod:`symdyn.model.rotor`), u_i its speed (rad/s).  ``link`` is resolved to the body it
is fixed to (a link merged into its parent by a fixed joint is a frame of that body), and
``xyz`` / ``axis`` carried into the body's frame.  Errors name the file and the key.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import sympy
import yaml

from ..errors import RobotFileError, bounded_repr
from ..model.rotor import Rotor
from ..model.tree import TreeRobot
from .reader import Reader, numeric_value
from .yaml_loader import YamlLimitError, describe_yaml_error, load_yaml

ROTOR_KEYS = {"name", "link", "xyz", "axis", "spin", "thrust_coefficient",
              "drag_coefficient"}
FILE_KEYS = {"rotors", "thrust_coefficient", "drag_coefficient", "description", "robot"}
#: at most this many rotors on one robot
MAX_ROTORS = 64


def rotor_places(robot, numbers: dict | None = None) -> dict:
    """{name: (body, rotation, translation)}: where a rotor's ``link`` may be — the
    robot's frames (each fixed to a body), its body names, its body numbers (0 the base
    body, k link k) and ``numbers`` (names a tree file gives its links by, ``base``), all
    but the frames with the identity placement."""
    identity, zero = sympy.eye(3), sympy.zeros(3, 1)
    places = {body: (body, identity, zero) for body in range(robot.dof + 1)}
    for name, body in {**{n: k for k, n in enumerate(robot.body_names)},
                       **(numbers or {})}.items():
        places[name] = (body, identity, zero)
    for frame in robot.frames:
        places.setdefault(frame.name, (frame.link, frame.origin.rotation,
                                       sympy.Matrix(frame.origin.xyz)))
    return places


def read_rotors(reader: Reader, raw, places: dict, defaults: dict | None = None) -> tuple:
    """The :class:`Rotor` values of a ``rotors`` list (module docstring)."""
    defaults = defaults or {}
    if not isinstance(raw, list) or not raw:
        reader.fail(f"expected a non-empty list of rotors, got {bounded_repr(raw)}",
                    key="rotors")
    if len(raw) > MAX_ROTORS:
        reader.fail(f"at most {MAX_ROTORS} rotors are supported, got {len(raw)}",
                    key="rotors")
    rotors, names = [], set()
    for index, item in enumerate(raw):
        key = f"rotors[{index}]"
        reader.mapping(item, None, key)
        reader.unknown_keys(item, ROTOR_KEYS, prefix=f"{key}.")
        name = item.get("name", f"rotor{index + 1}")
        if not isinstance(name, str) or not name or name in names:
            reader.fail(f"expected a new rotor name, got {bounded_repr(name)}",
                        key=f"{key}.name")
        names.add(name)
        link = item.get("link")
        if not isinstance(link, (str, int)) or isinstance(link, bool) or link not in places:
            known = ", ".join(str(n) for n in list(places)[:20])
            reader.fail(f"no body or frame named {bounded_repr(link)} (known: {known})",
                        key=f"{key}.link")
        body, rotation, translation = places[link]
        xyz = sympy.Matrix(reader.vector(item.get("xyz", [0, 0, 0]), 3, None, f"{key}.xyz"))
        axis = sympy.Matrix(reader.vector(item.get("axis", [0, 0, 1]), 3, None,
                                          f"{key}.axis"))
        spin = item.get("spin", 1)
        if spin not in (1, -1) or isinstance(spin, bool):
            reader.fail(f"expected +1 or -1, got {bounded_repr(spin)}", key=f"{key}.spin")
        coefficients = [_coefficient(reader, item, defaults, key, which)
                        for which in ("thrust_coefficient", "drag_coefficient")]
        try:
            rotors.append(Rotor(body, tuple(rotation * xyz + translation),
                                tuple(rotation * axis), *coefficients, spin=spin, name=name))
        except ValueError as error:
            reader.fail(str(error), key=f"{key}.axis")
    return tuple(rotors)


def _coefficient(reader, item, defaults, key, which):
    if which in item:
        value = reader.value(item[which], None, f"{key}.{which}")
    elif which in defaults:
        value = defaults[which]
    else:
        reader.fail(f"missing key (or give {which} for every rotor at the top)",
                    key=f"{key}.{which}")
    number = numeric_value(value)
    if number is not None and number < 0:
        reader.fail(f"must not be negative, got {number}", key=f"{key}.{which}")
    return value


def read_rotor_defaults(reader: Reader, document: dict) -> dict:
    """The top-level ``thrust_coefficient`` / ``drag_coefficient`` of a document."""
    return {which: reader.value(document[which], None, which)
            for which in ("thrust_coefficient", "drag_coefficient") if which in document}


def with_rotor_file(robot, path):
    """``robot`` (a tree) with the rotors of the rotor file at ``path`` (module
    docstring).

    Raises
    ------
    RobotFileError
        Naming the rotor file and the key: a robot that is not a tree (a fixed-base chain
        read from URDF: give ``--floating``), a robot that already has rotors, bad keys.
    """
    label = str(path)
    reader = Reader(label)
    if not isinstance(robot, TreeRobot):
        reader.fail("rotors need a tree robot: read the URDF with a floating base "
                    "(--floating, floating=True)", key="rotors")
    if robot.rotors:
        reader.fail(f"{robot.name} already has rotors", key="rotors")
    try:
        document = load_yaml(Path(path).read_text(encoding="utf-8"))
    except OSError as error:
        raise RobotFileError(f"cannot read the rotor file: {error.strerror or error}",
                             path=label) from None
    except UnicodeDecodeError:
        raise RobotFileError("the rotor file is not UTF-8 text", path=label) from None
    except YamlLimitError as error:
        raise RobotFileError(str(error), path=label, key=error.key) from None
    except yaml.YAMLError as error:
        raise RobotFileError(f"not valid YAML: {describe_yaml_error(error)}",
                             path=label) from None
    reader.mapping(document, None, "rotors")
    reader.unknown_keys(document, FILE_KEYS)
    if "rotors" not in document:
        reader.fail("missing key", key="rotors")
    rotors = read_rotors(reader, document["rotors"], rotor_places(robot),
                         read_rotor_defaults(reader, document))
    return replace(robot, rotors=rotors)


__all__ = ["MAX_ROTORS", "read_rotor_defaults", "read_rotors", "rotor_places",
           "with_rotor_file"]
