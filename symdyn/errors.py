"""Exceptions raised by symdyn.

Every error about a robot file names the file, the link (1-based) and the key, so that a
user can find the offending line without reading a traceback.
"""
from __future__ import annotations

import reprlib

_SHORT = reprlib.Repr()
_SHORT.maxstring = _SHORT.maxother = 60
_SHORT.maxlist = _SHORT.maxtuple = _SHORT.maxdict = _SHORT.maxset = 6
_SHORT.maxlevel = 3
_SHORT.maxlong = 40


def bounded_repr(value) -> str:
    """``repr(value)`` cut to a few dozen characters, for error messages about untrusted
    input: a YAML alias bomb, a self-containing list or a 5000-digit integer is shown as a
    short prefix, in time and space independent of its size."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 160:
        return f"<an integer of about {int(value.bit_length() * 0.30103)} digits>"
    try:
        text = _SHORT.repr(value)
    except Exception:                                   # a hostile __repr__, say
        text = f"<{type(value).__name__}>"
    return " ".join(text.split())


def printable(text: str) -> str:
    """``text`` with newlines and other unprintable characters escaped (``\\n``), so that
    a message quoting a file name or key stays on one line."""
    text = str(text)
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class SymdynError(Exception):
    """Base class of every error symdyn raises on purpose."""


class RobotFileError(SymdynError, ValueError):
    """A robot file is missing, unreadable or invalid.

    Parameters
    ----------
    message : str
        What was wrong and what was expected.
    path : str, optional
        The robot file.
    link : int, optional
        1-based link (row) number, if the error is about one link.
    key : str, optional
        The offending key, e.g. ``inertia.xy``.
    """

    def __init__(self, message: str, path: str | None = None, link: int | None = None,
                 key: str | None = None):
        self.message = message
        self.path = path
        self.link = link
        self.key = key
        super().__init__(self.__str__())

    def __str__(self) -> str:
        where = []
        if self.path:
            where.append(printable(self.path))
        if self.link is not None:
            where.append(f"link {self.link}")
        if self.key:
            where.append(f"key '{printable(self.key)}'")
        prefix = ": ".join([", ".join(where)]) if where else ""
        return f"{prefix}: {self.message}" if prefix else self.message


class ExpressionError(SymdynError, ValueError):
    """An expression string is not in the whitelisted grammar."""


class CheckFailed(SymdynError):
    """A verification check failed (the CLI exits with status 1)."""


class OutputError(SymdynError):
    """A file or folder could not be written (disk full, no permission, something else in
    the way); the message names the path.  The CLI exits with status 1."""


class CompilationError(SymdynError, RuntimeError):
    """The C compiler failed; the message carries its full output."""


class InputShapeError(SymdynError, ValueError):
    """An array passed to a generated function has the wrong shape or dtype."""


class MimicWarning(UserWarning):
    """A URDF joint off the chain mimics a coordinate of the chain: it is held (like every
    joint off the chain) although it moves with the chain."""


class InertiaWarning(UserWarning):
    """A robot file's inertia breaks the triangle inequality (published data sets do); it
    is loaded anyway.  ``strict=True`` (``--strict``) makes it a :class:`RobotFileError`."""
