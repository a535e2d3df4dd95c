"""A process-wide setting held while any of its nested scopes is open (the one depth count
that :mod:`.float_facts` and :mod:`.collection` share), and the environment variables that
switch such a setting off."""
from __future__ import annotations

import contextlib
import os
import threading


def said_off(variable: str) -> bool:
    """Whether the environment variable ``variable`` says ``off`` (or ``0``, ``no``,
    ``false``; any case, surrounding blanks ignored)."""
    return os.environ.get(variable, "").strip().lower() in ("off", "0", "no", "false")


class OutermostScope:
    """A context manager (call it: ``with scope():``) that runs ``enter()`` when the first
    of its nested or concurrent scopes opens and ``leave(token)`` when the last one closes,
    normal or by an exception, ``token`` being what ``enter`` returned; a depth count under
    a lock, so that scopes nest in one thread and overlap across threads.  ``enter`` and
    ``leave`` run under the lock."""

    def __init__(self, enter, leave):
        self._enter, self._leave = enter, leave
        self._lock = threading.Lock()
        self._depth = 0               # how many scopes are open
        self._token = None            # what the outermost ``enter`` returned

    @property
    def depth(self) -> int:
        return self._depth

    @contextlib.contextmanager
    def __call__(self):
        with self._lock:
            if self._depth == 0:
                self._token = self._enter()
            self._depth += 1
        try:
            yield
        finally:
            with self._lock:
                self._depth -= 1
                if self._depth == 0:
                    token, self._token = self._token, None
                    self._leave(token)
