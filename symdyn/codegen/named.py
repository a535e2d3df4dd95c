"""Generated code for a robot named by a bundled name or a robot file: derived and emitted
once into the cache, then loaded by the runtime.  This is what ``symdyn.runtime.load`` does
when it is given a name instead of a generated folder (the composition root,
``symdyn/__init__.py``, wires :func:`generated_folder` into the runtime's hook)."""
from __future__ import annotations

import logging
from pathlib import Path

from .._version import __version__
from ..errors import SymdynError
from ..io.load import load_robot
from ..runtime.compiler import cache_root
from ..runtime.manifest import ManifestError, manifest_digest, read_manifest, verify_sources
from ..symbolic.derivation import derive
from .backends import BACKENDS
from .emission import emit

log = logging.getLogger(__name__)


def generated_folder(name_or_path) -> Path:
    """The folder of generated code for a robot (bundled name or robot file), derived and
    emitted into the cache (``<cache>/generated/<version>-<robot hash>/<name>``) on first
    use, for every backend (rendering casadi and jax needs neither), and emitted again if
    what is there does not match its manifest or lacks a backend."""
    robot = load_robot(name_or_path)
    folder = cache_root() / "generated" / f"{__version__}-{robot.hash()[:24]}"
    if not _intact(folder / robot.name):
        log.info("emitting %s into %s", robot.name, folder)
        emit(derive(robot), tuple(BACKENDS), folder)
    return folder / robot.name


def _intact(folder: Path) -> bool:
    """Whether ``folder`` holds a valid manifest listing every backend's files, and every
    file it lists, unchanged, the file each backend loads carrying the manifest's digest."""
    if not (folder / "manifest.json").is_file():
        return False
    try:
        manifest = read_manifest(folder)
        missing = [file for backend in BACKENDS.values()
                   for file in backend.file_names(manifest["robot"])
                   if file not in manifest["files"]]
        if missing:
            log.info("emitting the cached %s again for %s", folder.name, ", ".join(missing))
            return False
        verify_sources(folder, manifest, list(manifest["files"]), "all")
        digest = manifest_digest(manifest)
        for target, names in manifest["targets"].items():
            if names[0] not in manifest["files"]:
                continue
            if digest not in (folder / names[0]).read_text(errors="replace"):
                raise ManifestError(f"{names[0]} does not carry the digest of the manifest",
                                    folder)
    except SymdynError as error:
        reason = error.reason if isinstance(error, ManifestError) else str(error)
        log.warning("emitting the cached %s again: %s", folder.name, reason)
        return False
    return True
