"""Backends: each is a config (argument layout, batch loops), a printer and a template
folder under the repository's ``templates/`` (as in symforce's ``codegen/backends``).

:class:`Backend` is the config every backend fills in; the templates get from it the
strings that differ between languages (``signature``, ``arguments``, ``batch_call``) and
nothing tests a backend's name.  Adding one means a module here with a subclass and its
printer, a template folder, and an entry in :data:`BACKENDS`.

:data:`ALL_TARGETS` is what ``--target all`` emits (and what the committed ``generated/``
holds): C and numba.  The framework backends, ``casadi`` and ``jax``, are emitted when named
(``--target casadi``), so that ``generated/`` and emission by default stay as they are.
"""
from __future__ import annotations

from .c import CBackend
from .casadi import CasadiBackend
from .jax import JaxBackend
from .numba import NumbaBackend

BACKENDS = {backend.name: backend
            for backend in (CBackend(), NumbaBackend(), CasadiBackend(), JaxBackend())}

#: The backends ``target="all"`` means.
ALL_TARGETS = ("c", "numba")

__all__ = ["ALL_TARGETS", "BACKENDS", "CBackend", "CasadiBackend", "JaxBackend",
           "NumbaBackend"]
