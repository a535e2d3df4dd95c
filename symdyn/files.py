"""Writing files so that readers never see a partial one: the one place symdyn writes; and
reading a user's or a cached file so that a folder, a FIFO or a device is refused, never
waited on or read without end (:func:`open_regular_file`, :func:`read_regular_file`).

:func:`write_atomic` writes a file through a temporary file in the same folder and a
rename; :func:`replace_folder` replaces a whole output folder in one rename.  Both turn an
``OSError`` into an :class:`~symdyn.errors.OutputError` naming the path, and remove their
temporaries on any failure (an interrupt included).  Model names, which become folder and
file names, are checked here too (:func:`check_name`).
"""
from __future__ import annotations

import errno
import logging
import os
import re
import secrets
import shutil
import stat
import tempfile
import time
from pathlib import Path

from .errors import OutputError, SymdynError, bounded_repr

log = logging.getLogger(__name__)

#: A model name: the robot's folder, file prefix, C prefix and module name.  Anchored, so
#: ``match`` and ``fullmatch`` both test the whole string ("arm\n" does not match).
NAME_PATTERN = re.compile(r"\A[a-z][a-z0-9_]*\Z")
MAX_NAME_LENGTH = 64

#: Leftovers of an interrupted replace_folder whose process cannot be told are removed
#: after this many seconds.
_STALE_SECONDS = 3600


def check_name(name, what: str = "robot name") -> str:
    """``name`` if it is a valid model name (:data:`NAME_PATTERN`, at most
    :data:`MAX_NAME_LENGTH` characters), else a :class:`SymdynError`: a name never
    contains a path separator, ``..``, a newline or anything else but ``[a-z0-9_]``."""
    if not isinstance(name, str) or not NAME_PATTERN.fullmatch(name) \
            or len(name) > MAX_NAME_LENGTH:
        raise SymdynError(f"{what} {bounded_repr(name)} is not a name matching "
                          f"[a-z][a-z0-9_]* of at most {MAX_NAME_LENGTH} characters")
    return name


class NotRegularFile(OSError):
    """The path is there but is not a regular file (a folder, FIFO, device or socket):
    ``EINVAL``, ``strerror`` "not a regular file"; ``str()`` says what it is."""

    def __init__(self, path, kind: str):
        super().__init__(errno.EINVAL, "not a regular file")
        self.filename = str(path)
        self.kind = kind

    def __str__(self):
        return f"{self.filename} is {self.kind}, not a file"


def kind_of(path) -> str | None:
    """What ``path`` is ("a folder", "a file", "a FIFO (named pipe)", "a device", "a
    socket"), following links; None when there is nothing there (or a link that loops)."""
    try:
        return _kind(os.stat(path).st_mode)
    except OSError:
        return None


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISREG(mode):
        return "a file"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def open_regular_file(path, limit: int | None = None):
    """Open a file for reading, binary, refusing anything but a regular file (of at most
    ``limit`` bytes, where given) -- checked on the open descriptor, so a FIFO is never
    waited on (it is opened without blocking), ``/dev/zero`` never read, and a file swapped
    for one of those between a check and the open is refused too.

    Returns
    -------
    file object
        Opened ``"rb"``; the caller closes it (``with``).

    Raises
    ------
    FileNotFoundError
        If there is no such file.
    NotRegularFile
        If it is a folder, FIFO, device or socket (the message says which).
    OSError
        If it cannot be opened, or is larger than ``limit`` (``errno.EFBIG``).
    """
    descriptor = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0)
                         | getattr(os, "O_CLOEXEC", 0))
    try:
        status = os.fstat(descriptor)
        if not stat.S_ISREG(status.st_mode):
            raise NotRegularFile(path, _kind(status.st_mode))
        if limit is not None and status.st_size > limit:
            raise OSError(27, f"{path} is larger than {limit:,} bytes")
        if hasattr(os, "set_blocking"):
            os.set_blocking(descriptor, True)
        handle = os.fdopen(descriptor, "rb")
    except BaseException:
        os.close(descriptor)
        raise
    return handle


def _cannot_write(path, error: OSError) -> OutputError:
    return OutputError(f"cannot write {path}: {error.strerror or error}")


def _make_folder(folder: Path, target) -> None:
    """``folder`` and its parents as folders; when something that is not a folder is in the
    way (``-o /dev/full``, a link that loops), an OutputError that names it, not "File
    exists"."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        return
    except FileExistsError:
        pass
    except OSError as error:
        raise _cannot_write(target, error) from None
    for candidate in (folder, *folder.parents):
        try:
            status = os.stat(candidate)
        except FileNotFoundError:
            continue
        except OSError as error:
            raise OutputError(f"cannot write {target}: {candidate}: "
                              f"{error.strerror or error}") from None
        if not stat.S_ISDIR(status.st_mode):
            raise OutputError(f"cannot write {target}: {candidate} is {_kind(status.st_mode)}, "
                              "not a folder")
        break
    raise OutputError(f"cannot write {target}: {folder} cannot be made a folder")


def write_atomic(path, data, mode: int = 0o644) -> Path:
    """Write ``data`` (str or bytes) to ``path`` so that readers never see a partial file.

    A symbolic link is followed (the file it points to is replaced, the link stays); a
    path that is a device or a pipe (``/dev/stdout``, ``/dev/null``) is written straight
    into, since it cannot be renamed over.

    Raises
    ------
    OutputError
        If the file cannot be written (disk full, no permission, a folder in the way).
    """
    path = Path(path)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    try:
        status = os.stat(path)
    except FileNotFoundError:
        status = None
    except OSError as error:
        raise _cannot_write(path, error) from None
    if status is not None and stat.S_ISDIR(status.st_mode):
        raise OutputError(f"cannot write {path}: it is a folder")
    if status is not None and not stat.S_ISREG(status.st_mode):
        try:
            with open(path, "wb") as handle:
                handle.write(raw)
        except OSError as error:
            raise _cannot_write(path, error) from None
        return path
    target = Path(os.path.realpath(path))
    _make_folder(target.parent, path)
    try:
        descriptor, temporary = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.",
                                                 suffix=".tmp")
    except OSError as error:
        raise _cannot_write(path, error) from None
    try:
        with os.fdopen(descriptor, "wb") as handle:
            handle.write(raw)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(temporary, mode)
        os.replace(temporary, target)
    except BaseException as error:
        try:
            os.unlink(temporary)
        except OSError:
            pass
        if isinstance(error, OSError):
            raise _cannot_write(path, error) from None
        raise
    return path


def _process_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except (OSError, OverflowError):
        return False
    return True


def abandoned(entry: Path, prefix: str) -> bool:
    """Whether a temporary ``entry`` (a staging, backup or build folder) belongs to no
    running process: its name is ``prefix`` then the writer's PID (``.<name>.old-<pid>-
    <token>``); a name without one counts as abandoned once it is an hour old."""
    word = entry.name[len(prefix):].split("-", 1)[0]
    if word.isdigit():
        return not _process_alive(int(word))
    try:
        return time.time() - entry.lstat().st_mtime > _STALE_SECONDS
    except OSError:
        return False


def recover_interrupted(folder) -> None:
    """Clean up after a :func:`replace_folder` of ``folder`` that was killed: a backup
    left by a dead process is renamed back when ``folder`` is missing (the process died
    between its two renames) and removed otherwise; its staging folder is removed."""
    folder = Path(folder)
    try:
        entries = list(folder.parent.iterdir())
    except OSError:
        return
    backup_prefix, staging_prefix = f".{folder.name}.old-", f".{folder.name}.staging-"
    backups = sorted((e for e in entries if e.name.startswith(backup_prefix)
                      and abandoned(e, backup_prefix)),
                     key=lambda e: e.lstat().st_mtime, reverse=True)
    for entry in backups:
        if not folder.exists() and not folder.is_symlink() and entry.is_dir():
            os.replace(entry, folder)
            log.warning("restored %s from the backup of an interrupted emission", folder)
        else:
            shutil.rmtree(entry, ignore_errors=True)
    for entry in entries:
        if entry.name.startswith(staging_prefix) and abandoned(entry, staging_prefix):
            shutil.rmtree(entry, ignore_errors=True)


def _copy_entry(source: Path, destination: Path) -> None:
    """Copy a folder entry as it is: a link as a link, a folder with its contents."""
    if source.is_symlink():
        os.symlink(os.readlink(source), destination)
    elif source.is_dir():
        shutil.copytree(source, destination, symlinks=True)
    elif source.is_file():
        shutil.copy2(source, destination)
    else:
        raise OutputError(f"{source} is neither a file, a folder nor a link; symdyn will not "
                          "replace the folder that holds it")


def replace_folder(folder, files: dict, marker: str | None = None) -> None:
    """Make ``folder`` hold ``files`` (``{name: text}``) in one rename, keeping its other
    entries (files, subfolders and links, copied as they are).

    The files are written into a staging folder beside ``folder``, which then takes its
    place; the old folder is renamed aside first and renamed back on any failure (an
    interrupt included), so a failure leaves the old folder or the new one, never a mix
    and never none.  Leftovers of a run that was killed are cleaned up first
    (:func:`recover_interrupted`).  A symbolic link to a folder is followed (the folder
    it points to is replaced).

    Parameters
    ----------
    folder : path
    files : dict
        File name -> text (str, written as UTF-8, or bytes); names are plain file names.
    marker : str, optional
        A file that folders written by this function hold (``"manifest.json"``): an
        existing folder that is not empty and lacks it is refused, since it is not ours.

    Raises
    ------
    OutputError
        If ``folder`` exists and is not a folder (or not ours, see ``marker``), or it
        cannot be written.
    """
    folder = Path(folder)
    if folder.is_symlink():
        folder = Path(os.path.realpath(folder))
    parent = folder.parent
    _make_folder(parent, folder)
    try:
        recover_interrupted(folder)
    except OSError as error:
        raise _cannot_write(parent, error) from None
    if folder.exists() or folder.is_symlink():
        if not folder.is_dir():
            raise OutputError(f"{folder} exists and is not a folder; symdyn will not replace "
                              "it (move it away or choose another output folder)")
        if marker is not None and not (folder / marker).is_file() and any(folder.iterdir()):
            raise OutputError(f"{folder} is not a folder symdyn wrote (it has no {marker}); "
                              "symdyn will not replace it (move it away or choose another "
                              "output folder)")
    try:
        staging = Path(tempfile.mkdtemp(dir=parent,
                                        prefix=f".{folder.name}.staging-{os.getpid()}-"))
    except OSError as error:
        raise _cannot_write(parent, error) from None
    backup = None
    try:
        mode = 0o755
        if folder.is_dir():
            mode = stat.S_IMODE(folder.stat().st_mode)
            for existing in folder.iterdir():
                if existing.name not in files:
                    _copy_entry(existing, staging / existing.name)
        for name, text in files.items():
            if isinstance(text, bytes):
                (staging / name).write_bytes(text)
            else:
                (staging / name).write_text(text, encoding="utf-8")
        os.chmod(staging, mode)
        if folder.exists():
            backup = parent / f".{folder.name}.old-{os.getpid()}-{secrets.token_hex(4)}"
            os.replace(folder, backup)
        os.replace(staging, folder)
    except BaseException as error:
        if backup is not None and backup.exists() and not folder.exists():
            os.replace(backup, folder)
            backup = None
        shutil.rmtree(staging, ignore_errors=True)
        if isinstance(error, OSError):
            raise _cannot_write(folder, error) from None
        raise
    if backup is not None:
        shutil.rmtree(backup, ignore_errors=True)


def read_regular_file(path, limit: int | None = None) -> bytes:
    """The bytes of the regular file ``path`` (:func:`open_regular_file`), at most
    ``limit + 1`` of them when ``limit`` is given (so a caller can tell a file that is too
    large without reading all of it)."""
    with open_regular_file(path) as handle:
        return handle.read() if limit is None else handle.read(limit + 1)
