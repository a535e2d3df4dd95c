"""The one registry of model kinds (manipulator, quadrotor, ...).

A *kind* is a family of models with its own file keys, derivation, generated functions and
loaded-module class.  Each layer fills in the slots it owns for every kind when its package
is imported, and finds a model's behaviour here by the model's ``kind`` attribute (or the
``kind`` of a manifest), so no layer tests kinds itself:

=============  ==================  =====================================================
slot           filled by           value
=============  ==================  =====================================================
``model``      ``symdyn.model``    the model class (``Robot``, ``Quadrotor``)
``read``       ``symdyn.io``       ``read(document, label) -> model``
``derive``     ``symdyn.symbolic`` ``derive(model, method, show_progress) -> equations``
``functions``  ``symdyn.codegen``  ``functions(equations) -> [FunctionSpec]``
``dynamics``   ``symdyn.runtime``  the class wrapping a loaded generated module
``verify``     ``symdyn.checks``   ``verify(model, count, seed, tolerance, ...) -> checks``
``latex``      ``symdyn.latex``    ``render(equations, **options) -> str``
``manifest``   ``symdyn.codegen``  what the kind adds to ``manifest.json``
``simulate``   ``symdyn.cli``      what ``symdyn simulate`` runs for the kind
``scene``      ``symdyn.view``     ``scene(model, mesh_paths, meshes) -> Scene`` (``show``)
=============  ==================  =====================================================

``symdyn.codegen`` also fills the optional slot ``simulation``: ``simulation(equations) ->
SimulationSpec``, the functions the generated batched simulation integrates with; the
command line fills ``describe``, ``report``, ``evaluate``, ``bench`` and ``convert`` (what
its commands print or run for the kind) where a kind has them.

Adding a kind (a floating-base tree, say) means one model class and one entry per layer;
see docs/ARCHITECTURE.md.  Only the standard library is used here, so the runtime (which
must not import SymPy) can consult it too.
"""
from __future__ import annotations

from .errors import SymdynError

_KINDS: dict = {}

#: Callables the composition root (``symdyn/__init__.py``) provides to lower layers,
#: e.g. ``"generated_folder"``: bundled name or robot file -> folder of generated code.
HOOKS: dict = {}


class Kind:
    """One model kind: a name, a one-line description and its slots."""

    def __init__(self, name: str, description: str = ""):
        self.name = name
        self.description = description
        self.slots: dict = {}

    def __repr__(self):
        return f"Kind({self.name!r}, slots={sorted(self.slots)})"


def register(name: str, description: str | None = None, **slots) -> Kind:
    """Add ``slots`` to kind ``name`` (created on first use) and return it."""
    kind = _KINDS.get(name)
    if kind is None:
        kind = _KINDS[name] = Kind(name, description or "")
    elif description:
        kind.description = description
    kind.slots.update(slots)
    return kind


def kinds() -> tuple:
    """Names of the registered kinds, in registration order."""
    return tuple(_KINDS)


def kind_of(model) -> str:
    """The kind name of a model, equations-of-motion object or manifest dict."""
    if isinstance(model, dict):
        return model.get("kind", "manipulator")
    return model.kind


def slot(kind, name: str, purpose: str | None = None):
    """The value of slot ``name`` of ``kind`` (a kind name or any object with ``kind``).

    Raises
    ------
    SymdynError
        If the kind is unknown or has no such slot (``purpose`` names what was asked, e.g.
        ``"'eval'"``, for the message).
    """
    kind_name = kind if isinstance(kind, str) else kind_of(kind)
    entry = _KINDS.get(kind_name)
    if entry is None:
        raise SymdynError(f"unknown model kind {kind_name!r} (known: {', '.join(_KINDS)})")
    if name not in entry.slots:
        having = [k for k, v in _KINDS.items() if name in v.slots]
        what = purpose or name
        raise SymdynError(f"{what} is not available for a {kind_name}"
                          + (f" (it is for: {', '.join(having)})" if having else ""))
    return entry.slots[name]


def has_slot(kind, name: str) -> bool:
    kind_name = kind if isinstance(kind, str) else kind_of(kind)
    entry = _KINDS.get(kind_name)
    return entry is not None and name in entry.slots
