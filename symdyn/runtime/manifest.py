"""Reading and verifying the ``manifest.json`` of a generated folder: the one contract
between the code generator and the runtime.

The manifest says everything the runtime needs: the files of each backend (``targets``:
the first is the file that is imported, or for C the one that includes all the others),
the translation units a backend compiles one by one (``units``: each file, the symbols it
defines, whether it is vectorised), the functions with their inputs,
input sizes, output shape, the parts of a flat output (``outputs``) and the parts their
method returns (``returns``), and the parameters.  The runtime keeps no second copy.

A generated folder is used only if its manifest is valid, every source file the loader
needs has the sha256 the manifest lists, and the manifest is the one the code was
generated with: the generated code carries :func:`manifest_digest` of its manifest
(everything but ``files``, which holds the digests of that code), defined in the C file
that includes the units (``NAME_manifest_digest``, read from that verified file, since the
units, compiled and cached by their own text, carry none) and kept in the numba module
(``MANIFEST_DIGEST``), and
the loader compares it with the manifest it read (:func:`check_manifest_digest`), so a
manifest edited alone (parameters added, parts swapped) is refused before any call.
Nothing a manifest names may lie outside its folder.  Every error is a
:class:`ManifestError`, whose message says which file is wrong and how to regenerate the
folder.  This runs once when a folder is loaded, never per call.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import re
from pathlib import Path

from .. import registry
from ..errors import SymdynError, bounded_repr
from ..files import MAX_NAME_LENGTH, NAME_PATTERN, open_regular_file, read_regular_file

MAX_MANIFEST_BYTES = 16_000_000
MAX_DOF = 256
MAX_DIMENSION = 4096
MAX_OUTPUT_SIZE = 1_000_000
#: The most parts of a flat output (a tree's fk has one per named frame).
MAX_PARTS = 4096
STATUSES = (None, "error", "count")

_IDENTIFIER = re.compile(r"\A[A-Za-z_][A-Za-z0-9_]{0,63}\Z")
_FILE_NAME = re.compile(r"\A[A-Za-z0-9_][A-Za-z0-9_.-]{0,127}\Z")
_SHA256 = re.compile(r"\A[0-9a-f]{64}\Z")
_SYMBOL = re.compile(r"\A[A-Za-z_][A-Za-z0-9_]{0,199}\Z")
#: A function's name: a contact set's functions are named after its frames
#: (``contact_dynamics_derivatives_left_sole_link_6d_right_sole_link_6d``, 66 characters).
_FUNCTION = re.compile(r"\A[A-Za-z_][A-Za-z0-9_]{0,159}\Z")
_REQUIRED = {"robot": str, "dof": int, "functions": dict, "parameters": list, "files": dict,
             "targets": dict}
#: The keys of the manifest that its digest leaves out: ``files`` holds the digests of the
#: code that carries the manifest's digest, and ``operation_counts`` is counted from that
#: code (:mod:`symdyn.codegen.counting`) and says nothing a loader relies on.
UNDIGESTED = ("files", "operation_counts")


class ManifestError(SymdynError):
    """A generated folder's manifest is invalid, or a file does not match it.

    Attributes
    ----------
    reason : str
        What is wrong, without the advice on regenerating the folder.
    """

    def __init__(self, reason: str, folder: Path):
        self.reason = reason
        super().__init__(f"{reason}; regenerate the folder with `symdyn emit ROBOT --target "
                         f"all -o {Path(folder).parent}`")


def _problem(folder: Path, message: str) -> ManifestError:
    return ManifestError(f"{folder}/manifest.json: {message}", folder)


def _positive_int(value, limit: int) -> bool:
    return type(value) is int and 1 <= value <= limit


def manifest_digest(document: dict) -> str:
    """The sha256 (hex) of a manifest without :data:`UNDIGESTED`: of its canonical JSON text
    (keys sorted, no spaces, ASCII).  The generated code carries it; the code generator
    (:mod:`symdyn.codegen.emission`) and the loader both compute it here."""
    contract = {key: value for key, value in document.items() if key not in UNDIGESTED}
    text = json.dumps(contract, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return hashlib.sha256(text.encode("ascii")).hexdigest()


def check_manifest_digest(folder, manifest: dict, carried, where: str) -> None:
    """Refuse a manifest that is not the one the loaded code was generated with.

    Parameters
    ----------
    folder : path
    manifest : dict
        As returned by :func:`read_manifest`.
    carried : str or None
        The digest the code carries (None: it carries none, emitted by an older symdyn).
    where : str
        Which code, for the message (``the library libscara.so``).

    Raises
    ------
    ManifestError
    """
    folder = Path(folder)
    if carried is None:
        raise _problem(folder, f"{where} carries no digest of its manifest (it was emitted "
                               "by an older symdyn)")
    if carried != manifest_digest(manifest):
        raise _problem(folder, f"it is not the manifest {where} was generated with (it was "
                               "edited by hand, or left by another emission)")


def validate_manifest(document, folder) -> dict:
    """``document`` if it is a valid manifest for ``folder``, else :class:`ManifestError`.

    Checked: a JSON object with ``robot`` (a model name), ``dof`` (1..``MAX_DOF``),
    ``kind`` (a kind with a runtime class), ``parameters`` (distinct identifiers),
    ``functions`` (identifier -> inputs that are identifiers, one positive size each,
    an output shape of positive dimensions, ``status`` one of ``STATUSES``,
    ``outputs`` parts that fill the shape, ``returns`` names of parts), ``files`` (plain
    file names -> sha256 hex digests) and ``targets`` (every backend -> the plain file
    names it loads; a backend that was not emitted has them missing from ``files`` and the
    folder).  That the manifest describes the code is checked when the code
    is loaded (:func:`check_manifest_digest`).
    """
    folder = Path(folder)
    if not isinstance(document, dict):
        raise _problem(folder, f"expected a JSON object, got {type(document).__name__}")
    for key, kind in _REQUIRED.items():
        if key not in document:
            raise _problem(folder, f"the key {key!r} is missing")
        if type(document[key]) is not kind:
            raise _problem(folder, f"{key!r} must be a {kind.__name__}, got "
                                   f"{bounded_repr(document[key])}")
    robot = document["robot"]
    if not NAME_PATTERN.fullmatch(robot) or len(robot) > MAX_NAME_LENGTH:
        raise _problem(folder, f"'robot' must be a name matching [a-z][a-z0-9_]*, got "
                               f"{bounded_repr(robot)}")
    dof = document["dof"]
    if not _positive_int(dof, MAX_DOF):
        raise _problem(folder, f"'dof' must be an integer from 1 to {MAX_DOF}, got {dof}")
    kind = document.get("kind", "manipulator")
    if not isinstance(kind, str) or not registry.has_slot(kind, "dynamics"):
        known = [k for k in registry.kinds() if registry.has_slot(k, "dynamics")]
        raise _problem(folder, f"'kind' must be one of {', '.join(known)}, got "
                               f"{bounded_repr(kind)}")
    parameters = document["parameters"]
    if (not all(isinstance(p, str) and _IDENTIFIER.fullmatch(p) for p in parameters)
            or len(set(parameters)) != len(parameters) or len(parameters) > 10_000):
        raise _problem(folder, "'parameters' must be a list of distinct identifiers")
    for function, spec in document["functions"].items():
        _check_function(folder, function, spec)
    if not document["functions"]:
        raise _problem(folder, "'functions' is empty")
    for function, spec in document["functions"].items():
        for called in spec.get("calls") or ():
            if called not in document["functions"]:
                raise _problem(folder, f"function {function}: it calls {bounded_repr(called)}, "
                                       "which the manifest does not list")
    for name, digest in document["files"].items():
        if not _FILE_NAME.fullmatch(name) or name in (".", ".."):
            raise _problem(folder, f"'files' names {bounded_repr(name)}, which is not a plain "
                                   "file name in the folder")
        if not isinstance(digest, str) or not _SHA256.fullmatch(digest):
            raise _problem(folder, f"'files' lists {bounded_repr(digest)} for {name}, which "
                                   "is not a sha256 hex digest")
    for target, names in document["targets"].items():
        if (not isinstance(target, str) or not _IDENTIFIER.fullmatch(target)
                or type(names) is not list or not names
                or not all(isinstance(n, str) and _FILE_NAME.fullmatch(n)
                           and n not in (".", "..") for n in names)):
            raise _problem(folder, f"'targets' must map each backend to the plain file names "
                                   f"it loads; got {bounded_repr(target)}: "
                                   f"{bounded_repr(names)}")
    _check_units(folder, document)
    _check_baumgarte(folder, document)
    return document


def _check_baumgarte(folder: Path, document: dict) -> None:
    """``baumgarte`` (optional, a tree with contacts): the contacts' gains ``Kp`` and
    ``Kd``, finite numbers."""
    if "baumgarte" not in document:
        return
    gains = document["baumgarte"]
    values = (gains.get("Kp"), gains.get("Kd")) if isinstance(gains, dict) else (None,)
    if not all(type(value) in (int, float) and math.isfinite(value) for value in values):
        raise _problem(folder, "'baumgarte' must be {'Kp': number, 'Kd': number}, finite; "
                               f"got {bounded_repr(gains)}")


def _check_units(folder: Path, document: dict) -> None:
    """``units`` (optional): each backend compiled unit by unit -> a non-empty list of
    ``{"file": one of the backend's target files, "symbols": identifiers, "vectorised":
    bool}``."""
    units = document.get("units")
    if units is None:
        return
    if type(units) is not dict:
        raise _problem(folder, f"'units' must be an object, got {bounded_repr(units)}")
    for target, listed in units.items():
        files = document["targets"].get(target) or []
        valid = type(listed) is list and listed and all(
            type(unit) is dict and unit.get("file") in files
            and type(unit.get("symbols")) is list
            and all(isinstance(symbol, str) and _SYMBOL.fullmatch(symbol)
                    for symbol in unit["symbols"])
            and type(unit.get("vectorised")) is bool
            and type(unit.get("parts", [])) is list
            and all(piece in files for piece in unit.get("parts", [])) for unit in listed)
        if not valid:
            raise _problem(folder, f"'units' of {bounded_repr(target)} must list units, each "
                                   "a file of its 'targets', its symbols, whether it is "
                                   "vectorised and the files of its pieces ('parts', if any)")


def _check_function(folder: Path, function, spec) -> None:
    where = f"function {bounded_repr(function)}"
    if not isinstance(function, str) or not _FUNCTION.fullmatch(function):
        raise _problem(folder, f"{where}: not an identifier")
    if not isinstance(spec, dict):
        raise _problem(folder, f"{where}: expected an object, got {bounded_repr(spec)}")
    for key in ("inputs", "shape"):
        if type(spec.get(key)) is not list:
            raise _problem(folder, f"{where}: {key!r} must be a list")
    inputs, shape = spec["inputs"], spec["shape"]
    sizes = spec.get("sizes")
    if sizes is None:
        raise _problem(folder, f"{where}: 'sizes' is missing")
    if (type(sizes) is not list or len(sizes) != len(inputs)
            or not all(_positive_int(s, MAX_DIMENSION) for s in sizes)):
        raise _problem(folder, f"{where}: 'sizes' must be one positive size per input")
    if not all(isinstance(i, str) and _IDENTIFIER.fullmatch(i) for i in inputs) \
            or len(set(inputs)) != len(inputs) or len(inputs) > 16:
        raise _problem(folder, f"{where}: 'inputs' must be distinct identifiers")
    # a flat output of parts (a tree's Jacobians: frames x 6 x nv) is one long dimension
    if not shape or len(shape) > 4 or not all(_positive_int(s, MAX_OUTPUT_SIZE) for s in shape) \
            or math.prod(shape) > MAX_OUTPUT_SIZE:
        raise _problem(folder, f"{where}: 'shape' must be 1 to 4 positive dimensions, got "
                               f"{bounded_repr(shape)}")
    if spec.get("status") not in STATUSES:
        raise _problem(folder, f"{where}: 'status' must be one of {STATUSES}")
    for key in ("epilogue", "status_message", "description"):
        value = spec.get(key)
        if value is not None and not isinstance(value, str):
            raise _problem(folder, f"{where}: {key!r} must be a string")
    outputs = spec.get("outputs")
    if outputs is not None:
        if (type(outputs) is not list or not outputs or len(outputs) > MAX_PARTS
                or not all(isinstance(part, dict) and isinstance(part.get("name"), str)
                           and _IDENTIFIER.fullmatch(part["name"])
                           and type(part.get("shape")) is list and 1 <= len(part["shape"]) <= 4
                           and all(_positive_int(d, MAX_DIMENSION) for d in part["shape"])
                           for part in outputs)):
            raise _problem(folder, f"{where}: 'outputs' must be a list of parts, each a name "
                                   "and a shape")
        if sum(math.prod(part["shape"]) for part in outputs) != math.prod(shape):
            raise _problem(folder, f"{where}: the parts of 'outputs' do not fill its shape "
                                   f"{shape}")
        if len({part["name"] for part in outputs}) != len(outputs):
            raise _problem(folder, f"{where}: the parts of 'outputs' must have distinct names")
    returns = spec.get("returns")
    if returns is not None and (type(returns) is not list or not returns
                                or not all(isinstance(r, str) for r in returns)
                                or not set(returns) <= {p["name"] for p in outputs or ()}):
        raise _problem(folder, f"{where}: 'returns' must name parts of its 'outputs'")
    labels = spec.get("labels")
    if labels is not None and (type(labels) is not list or not outputs
                               or len(labels) != len(outputs)
                               or not all(isinstance(t, str) and 0 < len(t) <= 256
                                          for t in labels)
                               or len(set(labels)) != len(labels)):
        raise _problem(folder, f"{where}: 'labels' must be one distinct name per part of its "
                               "'outputs'")
    calls = spec.get("calls")
    if calls is not None and (type(calls) is not list
                              or not all(isinstance(c, str) and _FUNCTION.fullmatch(c)
                                         for c in calls)):
        raise _problem(folder, f"{where}: 'calls' must be a list of function names")


def read_manifest(folder) -> dict:
    """The parsed and validated manifest of ``folder`` (:func:`validate_manifest`).

    Raises
    ------
    SymdynError
        If there is no manifest (emit the robot first), it cannot be read or parsed, or
        it is not valid (:class:`ManifestError`).
    """
    folder = Path(folder)
    path = folder / "manifest.json"
    try:
        raw = read_regular_file(path, MAX_MANIFEST_BYTES)
    except FileNotFoundError:
        raise SymdynError(f"{folder} has no manifest.json; emit the robot first "
                          "(symdyn emit ROBOT -o DIR)") from None
    except OSError as error:
        raise SymdynError(f"cannot read {path}: {error.strerror or error}") from None
    if len(raw) > MAX_MANIFEST_BYTES:
        raise _problem(folder, "the file is larger than 16 MB")
    try:
        document = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as error:
        message = error.msg if isinstance(error, json.JSONDecodeError) else type(error).__name__
        raise _problem(folder, f"not valid JSON ({message})") from None
    return validate_manifest(document, folder)


def sha256_of(path: Path) -> str:
    """The sha256 (hex) of the regular file ``path`` (``OSError`` for anything else)."""
    digest = hashlib.sha256()
    with open_regular_file(path) as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def target_files(folder, manifest: dict, target: str) -> list:
    """The verified paths of the files ``target`` loads (the manifest's ``targets``; the
    first is the one compiled or imported), :func:`verify_sources`.

    Raises
    ------
    ManifestError
        If the manifest lists no files for ``target``.
    """
    names = manifest["targets"].get(target)
    if not names:
        raise _problem(Path(folder), f"it lists no files for the backend {target!r}")
    return verify_sources(folder, manifest, names, target)


def verify_sources(folder, manifest: dict, names, target: str) -> list:
    """The paths of the source files ``names`` of ``folder``, each checked against the
    manifest: listed there, a regular file inside the folder (not a link out of it), and
    with the listed sha256.

    Parameters
    ----------
    folder : path
    manifest : dict
        As returned by :func:`read_manifest`.
    names : list of str
        The files a backend loads, e.g. ``["puma560_dynamics.c", "puma560_dynamics.h"]``.
    target : str
        The backend (for the message: ``emit --target c``).

    Raises
    ------
    SymdynError
        If a file is missing; :class:`ManifestError` if it is not listed, lies outside the
        folder or its sha256 differs (edited by hand, or left from another emission).
    """
    folder = Path(folder)
    root = Path(os.path.realpath(folder))
    listed = manifest["files"]
    paths = []
    for name in names:
        path = folder / name
        if not path.exists():
            raise SymdynError(f"{path} is missing; emit with --target {target} "
                              f"(`symdyn emit ROBOT --target {target} -o {folder.parent}`)")
        if name not in listed:
            raise _problem(folder, f"{name} is not listed under 'files'")
        real = Path(os.path.realpath(path))
        if real.parent != root or not real.is_file():
            raise _problem(folder, f"{name} is not a file in the folder (it leads to {real})")
        try:
            actual = sha256_of(real)
        except OSError as error:
            raise SymdynError(f"cannot read {path}: {error.strerror or error}") from None
        if actual != listed[name]:
            raise ManifestError(
                f"{path} does not match {folder}/manifest.json (its sha256 differs: it was "
                "edited by hand, or left by an emission of another robot)", folder)
        paths.append(path)
    return paths
