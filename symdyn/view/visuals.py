"""The ``<visual>`` elements of a URDF file: their geometry, origin, colour and mesh files.

The dynamics reader (:mod:`symdyn.io.urdf`) never reads geometry; the viewer reads it here,
from the same file, with the same care: the standard library's ``xml.etree`` (expat), no
DOCTYPE or entity declarations, a bounded file size.  A mesh ``filename`` is found

- ``package://PKG/REST``: under each ``--mesh-path`` folder M as ``M/PKG/REST`` or
  ``M/REST``, under each folder of ``ROS_PACKAGE_PATH`` likewise, then in the folders above
  the URDF (``A/PKG/REST``, or ``A/REST`` where A itself is called PKG);
- ``file:///ABS`` or an absolute path: as given;
- a relative path: next to the URDF, then under each mesh-path folder.

Only STL, COLLADA (``.dae``) and Wavefront OBJ files are embedded, each at most
``MAX_MESH_BYTES``; a mesh that is not found (or too large, or of another format) is
reported and its link drawn as a simple solid instead.
"""
from __future__ import annotations

import logging
import os
import re
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote
from xml.etree import ElementTree

import numpy as np

from ..errors import RobotFileError
from ..model.spatial import numeric_rpy_rotation, numeric_transform

log = logging.getLogger(__name__)

#: the URDF file itself (as symdyn.io's loader)
MAX_URDF_BYTES = 1_000_000
#: one mesh file, and all of a robot's (they are embedded in one page)
MAX_MESH_BYTES = 64_000_000
MAX_TOTAL_MESH_BYTES = 256_000_000
MESH_FORMATS = {".stl": "stl", ".dae": "dae", ".obj": "obj"}
_DECLARATION = re.compile(r"<!\s*(DOCTYPE|ENTITY)", re.IGNORECASE)


@dataclass(frozen=True)
class Visual:
    """One ``<visual>`` of a URDF link.

    Attributes
    ----------
    link : str
        The URDF link it belongs to.
    origin : ndarray, (4, 4)
        Its pose in the link frame.
    shape : {"box", "cylinder", "sphere", "mesh"}
    size : tuple of float
        box: (x, y, z) edge lengths; cylinder: (radius, length) along z; sphere: (radius,);
        mesh: the (x, y, z) scale.  Metres.
    mesh : Path or None
        The mesh file found (None for primitives, or when not found).
    filename : str
        The mesh's ``filename`` as written in the URDF ("" for primitives).
    colour : tuple of 4 float or None
        RGBA in [0, 1] from the visual's ``<material>`` (or the robot's material of that
        name).
    """

    link: str
    origin: np.ndarray
    shape: str
    size: tuple
    mesh: Path | None = None
    filename: str = ""
    colour: tuple | None = None

    @property
    def mesh_format(self) -> str | None:
        return None if self.mesh is None else MESH_FORMATS[self.mesh.suffix.lower()]


def _fail(label, message):
    raise RobotFileError(message, path=label)


def _numbers(text, count, label, where, default):
    if text is None:
        return default
    parts = text.split()
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        _fail(label, f"{where}: expected {count} numbers, got {text[:80]!r}")
    if len(values) != count or not all(np.isfinite(values)):
        _fail(label, f"{where}: expected {count} finite numbers, got {text[:80]!r}")
    return values


def origin_matrix(xyz, rpy) -> np.ndarray:
    """Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll) (URDF's ``<origin>``), 4x4."""
    return numeric_transform(numeric_rpy_rotation(*rpy), xyz)


def parse_urdf_xml(path) -> ElementTree.Element:
    """The ``<robot>`` element of a URDF file, read with the dynamics reader's limits
    (no DOCTYPE or entities, at most ``MAX_URDF_BYTES``)."""
    path = Path(path)
    label = str(path)
    try:
        with open(path, "rb") as handle:
            raw = handle.read(MAX_URDF_BYTES + 1)
    except OSError as error:
        _fail(label, f"cannot read the file: {error.strerror or error}")
    if len(raw) > MAX_URDF_BYTES:
        _fail(label, "file is larger than 1 MB")
    text = raw.decode("utf-8", errors="replace")
    if _DECLARATION.search(text):
        _fail(label, "DOCTYPE and entity declarations are not allowed in a URDF file")
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as error:
        _fail(label, f"not valid XML: {error}")
    if root.tag != "robot":
        _fail(label, f"expected a <robot> element at the top, got <{root.tag}>")
    return root


def _colour(element, materials, label, where):
    if element is None:
        return None
    colour = element.find("color")
    if colour is not None:
        return _numbers(colour.get("rgba"), 4, label, f"{where}.material.color.rgba", None)
    return materials.get(element.get("name"))


def search_folders(mesh_paths=()) -> list:
    """The ``--mesh-path`` folders, then those of ``ROS_PACKAGE_PATH``."""
    folders = [Path(p) for p in mesh_paths]
    folders += [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    return folders


def resolve_mesh(filename: str, urdf_folder: Path, folders) -> Path | None:
    """The mesh file a URDF ``filename`` names (see the module docstring), or None."""
    candidates = []
    if filename.startswith("package://"):
        package, _, rest = unquote(filename[len("package://"):]).partition("/")
        for folder in folders:
            candidates += [folder / package / rest, folder / rest]
        for above in (urdf_folder, *urdf_folder.parents):
            candidates.append(above / package / rest)
            if above.name == package:
                candidates.append(above / rest)
    elif filename.startswith("file://"):
        candidates.append(Path(unquote(filename[len("file://"):])))
    elif Path(filename).is_absolute():
        candidates.append(Path(filename))
    else:
        candidates.append(urdf_folder / filename)
        candidates += [folder / filename for folder in folders]
    for candidate in candidates:
        try:
            if candidate.is_file():
                return candidate.resolve()
        except OSError:
            continue
    return None


def _materials(root, label) -> dict:
    """The named colours (RGBA) of the URDF's top-level ``<material>`` elements."""
    materials = {}
    for element in root.findall("material"):
        colour = element.find("color")
        if element.get("name") and colour is not None:
            materials[element.get("name")] = _numbers(colour.get("rgba"), 4, label,
                                                      f"material {element.get('name')!r}", None)
    return materials


def _primitive(shape, label, where):
    """(kind, size) of a ``box``, ``cylinder`` or ``sphere`` element, or None."""
    if shape.tag == "box":
        size = _numbers(shape.get("size"), 3, label, f"{where}.box.size", None)
        return None if size is None else ("box", size)
    if shape.tag == "cylinder":
        radius = _numbers(shape.get("radius"), 1, label, f"{where}.cylinder.radius", (0.0,))
        length = _numbers(shape.get("length"), 1, label, f"{where}.cylinder.length", (0.0,))
        return "cylinder", radius + length
    if shape.tag == "sphere":
        return "sphere", _numbers(shape.get("radius"), 1, label, f"{where}.sphere.radius",
                                  (0.0,))
    return None


class _MeshBudget:
    """The meshes used so far and their total size (``MAX_TOTAL_MESH_BYTES``)."""

    def __init__(self):
        self.used, self.total = set(), 0

    def problem(self, found) -> str | None:
        """Why the mesh file ``found`` (a Path or None) cannot be shown, or None."""
        if found is None:
            return "not found"
        if found.suffix.lower() not in MESH_FORMATS:
            return f"format {found.suffix} not shown (STL, DAE, OBJ are)"
        if found.stat().st_size > MAX_MESH_BYTES:
            return f"larger than {MAX_MESH_BYTES // 1_000_000} MB"
        if self.total + found.stat().st_size > MAX_TOTAL_MESH_BYTES and found not in self.used:
            return (f"left out: the meshes would pass "
                    f"{MAX_TOTAL_MESH_BYTES // 1_000_000} MB together")
        if not os.access(found, os.R_OK):
            return "not readable"
        return None

    def take(self, found) -> None:
        if found not in self.used:
            self.used.add(found)
            self.total += found.stat().st_size


def _link_visuals(link, context, visuals, missing) -> None:
    """Append the visuals of one ``<link>`` (and one line per unusable mesh)."""
    path, label, folders, materials, budget = context
    name = link.get("name") or ""
    for index, visual in enumerate(link.findall("visual")):
        where = f"link {name!r}: visual {index + 1}"
        origin_element = visual.find("origin")
        xyz = _numbers(None if origin_element is None else origin_element.get("xyz"), 3,
                       label, f"{where}.origin.xyz", (0.0, 0.0, 0.0))
        rpy = _numbers(None if origin_element is None else origin_element.get("rpy"), 3,
                       label, f"{where}.origin.rpy", (0.0, 0.0, 0.0))
        colour = _colour(visual.find("material"), materials, label, where)
        geometry = visual.find("geometry")
        if geometry is None or not len(geometry):
            continue
        shape = geometry[0]
        origin = origin_matrix(xyz, rpy)
        if shape.tag != "mesh":
            primitive = _primitive(shape, label, where)
            if primitive is not None:
                visuals.append(Visual(name, origin, primitive[0], primitive[1], colour=colour))
            continue
        filename = shape.get("filename") or ""
        scale = _numbers(shape.get("scale"), 3, label, f"{where}.mesh.scale", (1.0, 1.0, 1.0))
        found = resolve_mesh(filename, path.parent, folders) if filename else None
        problem = budget.problem(found)
        if problem is not None:
            missing.append(f"{where}: mesh {filename!r} {problem}")
            found = None
        else:
            budget.take(found)
        visuals.append(Visual(name, origin, "mesh", scale, found, filename, colour))


def read_visuals(path, mesh_paths=()) -> tuple[list, list]:
    """The visuals of every link of the URDF file ``path``.

    Returns
    -------
    visuals : list of Visual
    missing : list of str
        One line per mesh that could not be used (not found, too large, unknown format).
    """
    path = Path(path)
    label = str(path)
    root = parse_urdf_xml(path)
    context = (path, label, search_folders(mesh_paths), _materials(root, label), _MeshBudget())
    visuals, missing = [], []
    for link in root.findall("link"):
        _link_visuals(link, context, visuals, missing)
    if missing:
        meshes = sum(1 for v in visuals if v.shape == "mesh")
        more = f" and {len(missing) - 1} more" if len(missing) > 1 else ""
        log.warning("%s: %d of %d meshes not used (%s%s); those links are drawn as simple "
                    "solids (--mesh-path FOLDER finds package:// meshes)", label, len(missing),
                    meshes, missing[0], more)
    return visuals, missing
