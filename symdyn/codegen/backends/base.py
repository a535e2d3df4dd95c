"""What a backend supplies to the code generator (:class:`Backend`)."""
from __future__ import annotations

from ..units import unit_files


class Backend:
    """A code-generation backend.

    Attributes
    ----------
    name : str
        ``--target`` name, e.g. ``"c"``.
    templates : tuple of (str, str)
        ``(template path under templates/, output file pattern with {name})``; the first
        file is the one the runtime's loader of the backend imports, or, for C, the one that
        includes everything (the runtime compiles the translation units it includes, each
        on its own, :mod:`symdyn.codegen.units`).  The manifest lists the files per backend
        (``targets``) and the units (``units``), and the runtime reads them there.
    """

    name: str = ""
    templates: tuple = ()
    #: Whether the templates write blocked (structure-of-arrays) batch entry points, for
    #: which :mod:`symdyn.codegen.blocked` prints each function a second time.
    blocked: bool = False
    #: The template of each translation unit (:mod:`symdyn.codegen.units`), for a backend
    #: whose module is compiled unit by unit; empty: one file per template only.
    unit_template: str = ""
    #: Templates whose files are the same for every version of a robot, so their preamble
    #: names no robot hash (what the units include: a robot's change recompiles no more).
    unhashed_templates: tuple = ()
    #: Whether every function takes sin and cos of its inputs paired (the context's
    #: ``sincos``: one ``(sine name, cosine name, angle code)`` per angle, the calls hoisted
    #: out of its program), for templates that compute them together by their own
    #: polynomial (JAX: XLA:CPU's float64 sin and cos are scalar calls); C pairs them in
    #: ``compact`` functions only.
    paired_trigonometry: bool = False

    def printer(self, slots: dict):
        """The SymPy printer of this language with symbols mapped to ``slots``."""
        raise NotImplementedError

    def refine_program(self, context: dict) -> dict:
        """Entries of a function's template ``context`` that this backend replaces (for
        example its ``temporaries``, to steer how a compiler fuses them); none by
        default."""
        return {}

    def file_names(self, robot_name: str, functions=(), split=None) -> list:
        """The files this backend writes for ``robot_name``: one per template, then its
        translation units (with those of ``functions`` that have units of their own, and the
        parts of the ``split`` ones: ``{function: number of parts}``)."""
        return ([pattern.format(name=robot_name) for _, pattern in self.templates]
                + unit_files(self, robot_name, functions, split))

    def call_strings(self, inputs, sizes, size: int, has_params: bool) -> dict:
        """Language-specific strings of one function: ``signature`` (its declaration's
        arguments), ``arguments`` (its argument names) and ``batch_call`` (the arguments of
        state k inside the batch loop)."""
        raise NotImplementedError

    def block_slot(self, vector: str, index, per_state: bool) -> str:
        """How the blocked kernel reads entry ``index`` of input ``vector`` for lane ``k``
        (``per_state``: the vector differs between the states of a block); ``index`` None:
        the lane array ``vector`` of a hoisted call."""
        raise NotImplementedError


class PythonFunctionBackend(Backend):
    """A backend whose functions are Python functions of their inputs (``q, dq, ...,
    params``) returning their outputs, with no batch loop of their own (CasADi, JAX)."""

    def call_strings(self, inputs, sizes, size, has_params):
        names = list(inputs) + (["params"] if has_params else [])
        return {"signature": ", ".join(names), "arguments": ", ".join(names),
                "batch_call": ", ".join(names)}
