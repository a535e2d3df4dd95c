"""``load_robot``: find a robot file (a bundled name or a path), parse it with the bounded
safe YAML loader (:mod:`symdyn.io.yaml_loader`) and hand it to the reader of its kind
(``kind:``, default ``manipulator``; the readers are registered in :mod:`symdyn.registry`);
a URDF file (named ``.urdf`` in any case, or whose text is XML: :func:`is_urdf_source`)
goes to :mod:`symdyn.io.urdf_tree`."""
from __future__ import annotations

from pathlib import Path

import yaml

from .. import registry
from ..errors import RobotFileError, bounded_repr
from ..files import NotRegularFile, open_regular_file, read_regular_file
from .bundled import bundled_robot_names, bundled_robot_path
from .rotor_file import with_rotor_file
from .urdf_tree import read_urdf
from .yaml_loader import YamlLimitError, describe_yaml_error, load_yaml

URDF_SUFFIXES = (".urdf",)
XACRO_SUFFIXES = (".xacro",)

MAX_FILE_BYTES = 1_000_000


def resolve_robot_source(name_or_path) -> tuple[str, str]:
    """Find a robot file: a bundled name or a path.  Returns ``(label, text)``.

    Raises
    ------
    RobotFileError
        If there is no such file or bundled robot, or the file cannot be read, is larger
        than ``MAX_FILE_BYTES`` or is not UTF-8 text.
    """
    try:
        return _resolve_robot_source(name_or_path)
    except (OSError, ValueError) as error:
        if isinstance(error, RobotFileError):
            raise
        message = getattr(error, "strerror", None) or str(error)
        raise RobotFileError(f"cannot read the file: {message}",
                             path=bounded_repr(str(name_or_path))) from None


def _resolve_robot_source(name_or_path) -> tuple[str, str]:
    text_path = str(name_or_path)
    candidate = Path(text_path)
    bare_name = ("/" not in text_path and not candidate.suffix
                 and text_path in bundled_robot_names())
    if bare_name and (not candidate.exists() or candidate.is_dir()):
        # a folder named like a bundled robot (``symdyn emit scara -o .`` writes ./scara/)
        # does not hide the bundled robot
        resource = bundled_robot_path(text_path)
        return f"{text_path} ({resource})", resource.read_text(encoding="utf-8")
    if (candidate.suffix.lower() in (".yaml", ".yml", *URDF_SUFFIXES, *XACRO_SUFFIXES)
            or candidate.exists() or candidate.is_symlink() or "/" in text_path):
        return text_path, _read_file(candidate, text_path)
    raise RobotFileError(
        f"unknown robot {bounded_repr(text_path)}: not a file and not a bundled robot "
        f"({', '.join(bundled_robot_names())})")


def _read_file(candidate: Path, text_path: str) -> str:
    """The UTF-8 text of a robot file (a regular file of at most ``MAX_FILE_BYTES``)."""
    try:
        with open_regular_file(candidate, MAX_FILE_BYTES) as handle:
            raw = handle.read(MAX_FILE_BYTES + 1)       # bounded: the size may change
    except FileNotFoundError:
        raise RobotFileError(f"no such robot file (bundled robots: "
                             f"{', '.join(bundled_robot_names())})", path=text_path) from None
    except NotRegularFile as error:
        raise RobotFileError(f"{str(error).rsplit(' is ', 1)[-1]}: a robot file is a YAML or "
                             "URDF file", path=text_path) from None
    except OSError as error:
        if error.errno == 27:
            raise RobotFileError("file is larger than 1 MB", path=text_path) from None
        raise RobotFileError(f"cannot read the file: {error.strerror or error}",
                             path=text_path) from None
    if len(raw) > MAX_FILE_BYTES:
        raise RobotFileError("file is larger than 1 MB", path=text_path)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as error:
        raise RobotFileError(f"not UTF-8 text (byte {error.start})", path=text_path) from None


def load_document(name_or_path) -> tuple[str, dict]:
    """Read and YAML-parse a robot file; returns ``(label, mapping)``.

    The loader refuses alias bombs, deep nesting, duplicate keys and huge integers
    (:mod:`symdyn.io.yaml_loader`); every YAML error becomes one line naming the file."""
    label, text = resolve_robot_source(name_or_path)
    return label, parse_document(label, text)


def parse_document(label: str, text: str) -> dict:
    """The YAML mapping of a robot file's ``text`` (:func:`load_document`; ``label`` names
    the file in errors)."""
    try:
        document = load_yaml(text)
    except YamlLimitError as error:
        raise RobotFileError(str(error), path=label, key=error.key) from None
    except yaml.YAMLError as error:
        raise RobotFileError(f"not valid YAML: {describe_yaml_error(error)}",
                             path=label) from None
    except RecursionError:
        raise RobotFileError("not valid YAML: nested too deeply", path=label) from None
    if not isinstance(document, dict):
        raise RobotFileError("expected a mapping with keys name, convention, gravity, links",
                             path=label)
    return document


def is_xml(text: str) -> bool:
    """Whether a robot file's ``text`` is XML (its first character, after a byte-order mark
    and white space, is ``<``): a URDF whatever the file's name (``arm.URDF``, ``arm.xml``,
    ROS's ``robot_description`` saved without a suffix); a YAML robot file starts with
    a key or a comment."""
    return text.lstrip("\ufeff \t\r\n").startswith("<")


def is_urdf_source(name_or_path, text: str) -> bool:
    """The rule of what :func:`load_robot` reads as a URDF: a file named ``.urdf`` (in any
    case), or one whose ``text`` (its start is enough) is XML (:func:`is_xml`)."""
    return Path(str(name_or_path)).suffix.lower() in URDF_SUFFIXES or is_xml(text)


def is_urdf_file(name_or_path) -> bool:
    """Whether ``name_or_path`` is a URDF file as :func:`load_robot` reads it
    (:func:`is_urdf_source` on the file's first 4096 bytes; a file that cannot be read is
    a URDF only by its name)."""
    try:
        head = read_regular_file(Path(str(name_or_path)), 4096)
    except (OSError, ValueError):
        head = b""
    return is_urdf_source(name_or_path, head.decode("utf-8", errors="replace"))


def load_robot(name_or_path, *, strict: bool = False, base: str | None = None,
               tip: str | None = None, locked: dict | None = None, floating: bool = False,
               planar: bool = False, rotors=None):
    """Load a robot from a bundled name (``"puma560"``), a YAML robot file or a URDF file.

    Parameters
    ----------
    name_or_path : str or os.PathLike
    strict : bool
        Refuse inertia tensors that break the triangle inequality (by default they load
        with an :class:`~symdyn.errors.InertiaWarning` per link).
    base, tip : str, optional
        URDF only: the links where the chain starts (default: the root) and ends (default:
        the end of the movable joints, when they form one chain).
    locked : dict, optional
        URDF only: ``{joint: value}`` (rad or m), joints held fixed at these values; joints
        off the chain are locked at 0 unless given here.
    floating : bool
        URDF only: the root link is a free-flying base (Pinocchio's free flyer): a
        :class:`~symdyn.model.tree.TreeRobot` (a YAML file says ``base: floating``).
    planar : bool
        URDF only: the root link moves on a planar base (x, y, yaw; wheeled robots): a
        :class:`~symdyn.model.tree.TreeRobot`.
    rotors : str or os.PathLike, optional
        URDF only: a rotor file written beside the URDF (:mod:`symdyn.io.rotor_file`),
        whose rotors the tree gets (aerial manipulators; needs ``floating``).  A YAML
        tree file lists its ``rotors`` itself.

    Returns
    -------
    symdyn.model.Robot, symdyn.model.Quadrotor or symdyn.model.tree.TreeRobot
        The model of the file's ``kind`` (``manipulator`` unless the file says otherwise).
        A URDF file gives a manipulator when its movable joints form one chain (or
        ``tip`` cuts one) on a fixed base, else a tree (:mod:`symdyn.io.urdf_tree`).

    Raises
    ------
    RobotFileError
        Naming the file, the link and the key of the first problem found.
    """
    suffix = Path(str(name_or_path)).suffix.lower()
    if suffix in XACRO_SUFFIXES:
        raise RobotFileError("this is a xacro file: expand it first (`xacro arm.urdf.xacro > "
                             "arm.urdf`) and load the URDF", path=str(name_or_path))
    label, text = resolve_robot_source(name_or_path)
    if is_urdf_source(name_or_path, text):
        robot = read_urdf(text, label, base=base, tip=tip, locked=locked, strict=strict,
                          floating=floating, planar=planar)
        return robot if rotors is None else with_rotor_file(robot, rotors)
    if base is not None or tip is not None or locked or floating or planar or rotors:
        raise RobotFileError("base, tip, locked, floating, planar and rotors (--base, --tip, "
                             "--lock, --floating, --planar, --rotors) apply to URDF files "
                             "only (a YAML file says base: floating and lists its rotors)",
                             path=label)
    document = parse_document(label, text)
    kind = document.get("kind", "manipulator")
    if not isinstance(kind, str) or not registry.has_slot(kind, "read"):
        known = [k for k in registry.kinds() if registry.has_slot(k, "read")]
        raise RobotFileError(f"expected one of {', '.join(repr(k) for k in known)}, "
                             f"got {bounded_repr(kind)}", path=label, key="kind")
    return registry.slot(kind, "read")(document, label, strict=strict)
