"""Code emission: equations of motion → C and numba modules, from jinja2 templates.

Three separate steps: :func:`render` (pure, returns ``{file name: text}``), :func:`emit`
(writes a folder in one rename) and the runtime loader (:mod:`symdyn.runtime`).  Emission
is deterministic: the same model gives the same bytes.
"""
from __future__ import annotations

import hashlib
import json
import logging
import math
import time
from pathlib import Path

import sympy

from .. import registry
from .._version import __version__
from ..errors import SymdynError
from ..files import check_name, replace_folder
from ..programs.optimisation import Block, concatenate, optimise
from ..runtime.manifest import manifest_digest
from ..symbolic.scope import scoped
from .backends import ALL_TARGETS, BACKENDS
from .blocked import VECTORISED, blocked_context, hoist_calls, paired_calls
from .counting import count_operations
from .printers import FastPrinter, print_block, slot_map
from .splitting import piece_files, split_functions, split_pieces
from .store_placement import demand_ordered, interleaved_stores, restricted
from .templates import code_environment, preamble
from .units import translation_units, unit_group

log = logging.getLogger(__name__)

#: What ``target="all"`` emits (C and numba); ``casadi`` and ``jax`` are emitted by name.
TARGETS = ALL_TARGETS
#: The backend whose emitted module is run to count operations (its macro library does the
#: arithmetic of every other backend's, in the same order).
COUNTED_TARGET = "numba"


class OptimisedModule:
    """The optimised blocks of every function of one model (shared by all backends).

    Parameters
    ----------
    eom : EquationsOfMotion or QuadrotorModel
    functions : list of FunctionSpec, optional
        Default: the ``functions`` slot of the model's kind in :mod:`symdyn.registry`.

    Raises
    ------
    SymdynError
        If a block has a constant that is not a finite double (checked here once for
        every backend).
    """

    @scoped
    def __init__(self, eom, functions=None):
        self.eom = eom
        if functions is None:
            functions = registry.slot(eom, "functions", "code generation")(eom)
        self.functions = functions
        self.blocks = {}
        self._joined = {}                 # reused_entries -> their concatenation, made once
        self.function_seconds = {}
        start = time.perf_counter()
        checked = set()                   # nodes checked so far (the blocks share many)
        for spec in self.functions:
            begin = time.perf_counter()
            self.blocks[spec.name] = self._block(spec)
            _check_constants(spec.name, self.blocks[spec.name], checked)  # not per backend
            self.function_seconds[spec.name] = time.perf_counter() - begin
        self.seconds = time.perf_counter() - start
        #: ``{function: number of pieces}`` of the functions a compiled backend splits
        #: (:mod:`.splitting`: a huge function, and the largest of a unit over its budget);
        #: not those another function calls (whose blocked kernels call theirs, which a
        #: split function has not)
        called = {name for spec in functions for name in spec.calls}
        self.functions, self.split = split_functions(functions, self.blocks, unit_group,
                                                     called)
        units = {spec.name: spec.unit for spec in self.functions}
        for spec in self.functions:
            missing = [name for name in spec.calls if name not in units]
            if missing:
                raise SymdynError(f"{spec.name} calls {', '.join(missing)}, which the module "
                                  "does not have")
            elsewhere = [name for name in spec.calls if units[name] != spec.unit]
            if elsewhere:                 # each translation unit is compiled on its own
                raise SymdynError(f"{spec.name} (unit {spec.unit}) calls "
                                  f"{', '.join(elsewhere)} of another unit")

    def _block(self, spec) -> Block:
        """The given block; or the concatenation of ``spec.reused_entries`` of blocks made
        before (what they share, such as sin and cos of each joint, is computed once and
        nothing is searched twice); or a new optimisation of the expressions."""
        if spec.block is not None:
            return spec.block
        if spec.reused_entries and all(name in self.blocks for name, _ in spec.reused_entries):
            joined = self._joined.get(spec.reused_entries)
            if joined is None:            # fd and dfd join the same entries of M and h
                for name, indices in spec.reused_entries:
                    block = self.blocks[name]
                    chosen = Block(block.assignments, tuple(block.outputs[i] for i in indices))
                    joined = chosen if joined is None else concatenate(joined, chosen)
                self._joined[spec.reused_entries] = joined
            return joined
        return optimise(spec.expressions, assignments=spec.assignments,
                        subset_search=spec.subset_search)

    def operation_counts(self, files: dict | None = None) -> dict:
        """Arithmetic per call of each function, counted from what is emitted: the module
        of :data:`COUNTED_TARGET` run once over counting numbers (:mod:`.counting`), so
        that an epilogue's loops and the functions it calls count as they run.

        Parameters
        ----------
        files : dict, optional
            Rendered files ``{file name: text}``; the counted module is taken from them
            when it is there, and rendered otherwise.

        Returns
        -------
        dict
            ``{function: {"multiplications", "additions", "divisions", "functions",
            "total"}}``.
        """
        file = BACKENDS[COUNTED_TARGET].file_names(check_name(self.eom.robot.name))[0]
        source = (files or {}).get(file)
        if source is None:
            source = render(self.eom, COUNTED_TARGET, self)[file]
        return count_operations(source, self.functions, len(self.eom.params))


#: Constants that would print as ``inf``, ``nan`` or a complex number.
_NON_FINITE = frozenset({sympy.zoo, sympy.nan, sympy.oo, -sympy.oo, sympy.I})


def _check_constants(function: str, block: Block, seen: set | None = None) -> None:
    """Refuse a block with a constant that is not a finite double (it would print as
    ``inf`` or ``nan``: C that does not compile, or numbers that are wrong); one walk over
    the distinct nodes of the block, not into those in ``seen`` (checked already, for an
    earlier block: fd and dfd repeat M's and h's, dtau tau's), which it adds to."""
    seen = set() if seen is None else seen
    stack = [*(e for _, e in block.assignments), *block.outputs]
    while stack:
        node = stack.pop()
        if node in seen:
            continue
        seen.add(node)
        if node in _NON_FINITE:
            raise SymdynError(f"{function}: the model has a non-finite or complex constant")
        if isinstance(node, (sympy.Float, sympy.Rational)) and not math.isfinite(float(node)):
            raise SymdynError(f"{function}: the constant {str(node)[:40]} is beyond "
                              "double precision; check the robot's values")
        stack.extend(node.args)


def _parts(outputs) -> list:
    """The parts of a flat output as ``{name, shape, offset, size}``, in order."""
    parts, offset = [], 0
    for name, shape in outputs:
        size = math.prod(shape)
        parts.append({"name": name, "shape": tuple(shape), "offset": offset, "size": size})
        offset += size
    return parts


#: The printed codes of an exact zero output.
ZERO_CODES = ("0", "0.0")
#: A function marked ``zero_filled`` (FunctionSpec) whose single-state C clears its output
#: by one ``memset`` and stores the other entries only (:func:`zero_filled`) has at least
#: this many exact zeros, and at least half of its entries are.  Measured for issue 22
#: (gcc 12): TALOS's M (762 zeros among 1444, interleaved with the computed entries, each
#: written by a scalar store) is 13 % faster so; Solo12's M (324 entries) and the frame
#: Jacobians (long runs of zeros, which gcc already writes together) are slower so, hence
#: the mark (M only) and the count.
ZERO_FILL_LEAST = 512


def zero_filled(marked: bool, outputs) -> bool:
    """Whether a function's single-state C clears its output first: ``marked``
    (FunctionSpec ``zero_filled``) and its printed ``outputs`` have
    :data:`ZERO_FILL_LEAST` or more exact zeros, half of them or more."""
    zeros = sum(code in ZERO_CODES for code in outputs)
    return marked and zeros >= ZERO_FILL_LEAST and 2 * zeros >= len(outputs)


def _function_context(spec, block: Block, backend, eom, pieces: int = 0) -> dict:
    if spec.early_stores:                   # each value computed where it is first needed
        block = demand_ordered(block)
    optimised_block = block
    if len(spec.sizes) != len(spec.inputs):
        raise SymdynError(f"{spec.name}: one size per input expected")
    has_params = bool(eom.params)
    slots = slot_map(eom.input_symbols)
    sincos = []
    if (spec.compact and backend.blocked) or backend.paired_trigonometry:  # sin and cos paired
        calls, block = hoist_calls(block, set(slots))
        trigonometric = [pair for pair in calls if type(pair[1]) in VECTORISED]
        sincos, _ = paired_calls(trigonometric, FastPrinter(backend.printer(slots)))
        others = tuple(pair for pair in calls if type(pair[1]) not in VECTORISED)
        block = Block(others + block.assignments, block.outputs)
    temporaries, outputs = print_block(backend.printer(slots), block)
    context = {
        "name": spec.name, "description": spec.description, "size": spec.size,
        "shape": tuple(spec.shape), "inputs": spec.inputs, "temporaries": temporaries,
        "outputs": outputs, "batched": bool(spec.inputs), "sizes": list(spec.sizes),
        "epilogue": spec.epilogue, "status": spec.status, "calls": list(spec.calls),
        "has_params": has_params, "compact": spec.compact, "sincos": sincos,
        "parts": _parts(spec.outputs), "zero_filled": zero_filled(spec.zero_filled, outputs),
    }
    if spec.early_stores:
        kept = [(index, code) for index, code in enumerate(outputs)
                if not (context["zero_filled"] and code in ZERO_CODES)]
        context["steps"], context["late_stores"] = interleaved_stores(temporaries, kept)
    context.update(backend.call_strings(spec.inputs, spec.sizes, spec.size, has_params))
    context.update(backend.refine_program(context))
    context["split"] = (_split(pieces, block, temporaries, outputs, sincos, context)
                        if pieces and backend.unit_template else None)
    if spec.early_stores and "signature" in context:    # C: out overlaps no input
        context["definition_signature"] = restricted(context["signature"])
    context["blocked"] = (blocked_context(optimised_block, backend, eom.input_symbols,
                                          spec.inputs, spec.compact)
                          if backend.blocked and spec.inputs and not context["split"] else None)
    kernel = context["blocked"]
    if spec.early_stores and kernel is not None and "stored" in kernel:
        kernel["steps"], kernel["late_stores"] = interleaved_stores(
            kernel["temporaries"], list(enumerate(kernel["stored"])))
    return context


def _split(count: int, block: Block, temporaries, outputs, sincos, context) -> dict:
    """The ``split`` of a function's context (:mod:`.splitting`): its ``pieces`` and the
    size of its ``workspace``; the operands of each statement are the free symbols of its
    expression in ``block`` (the printed program, after the sin and cos are hoisted)."""
    expressions = [value for _, value in block.assignments] + list(block.outputs)

    def operands(index):
        return [str(symbol) for symbol in expressions[index].free_symbols]

    skipped = ([index for index, code in enumerate(outputs) if code in ZERO_CODES]
               if context["zero_filled"] else ())
    pieces, workspace = split_pieces(count, temporaries, outputs, operands,
                                     [name for sine, cosine, _ in sincos
                                      for name in (sine, cosine)], skipped)
    return {"pieces": pieces, "workspace": workspace}


@scoped
def render(eom, target: str = "c", optimised: OptimisedModule | None = None) -> dict:
    """Render the files of one backend: ``{file name: text}`` (nothing is written).

    The code carries the digest of the module's manifest
    (:func:`symdyn.runtime.manifest.manifest_digest`), by which the loader refuses a
    manifest that does not describe it."""
    if target not in BACKENDS:
        raise SymdynError(f"unknown target {target!r}; expected one of {', '.join(BACKENDS)}")
    backend = BACKENDS[target]
    name = check_name(eom.robot.name)
    optimised = optimised or OptimisedModule(eom)
    digest = manifest_digest(manifest_document(eom, optimised))
    robot_hash = eom.robot.hash()
    functions = [_function_context(spec, optimised.blocks[spec.name], backend, eom,
                                   optimised.split.get(spec.name, 0))
                 for spec in optimised.functions]
    simulation = _simulation(eom)
    units = translation_units(backend, name, optimised.functions, simulation,
                              optimised.split)
    if units:
        simulation = simulation if any(unit.simulation for unit in units) else None
    common = {"name": name, "prefix": name.upper(), "n": eom.dof,
              "param_names": [p.name for p in eom.params]}
    files = {}
    for template_name, pattern in backend.templates:
        template = code_environment().get_template(template_name)
        file = pattern.format(name=name)
        hashed = template_name not in backend.unhashed_templates
        files[file] = template.render(
            preamble=preamble(template_name, robot_hash if hashed else None),
            guard=f"SYMDYN_{name.upper()}_{file[len(name) + 1:].replace('.', '_').upper()}",
            functions=functions, simulation=simulation, manifest_digest=digest, units=units,
            **common)
    by_name = {context["name"]: context for context in functions}
    for unit in units:
        template = code_environment().get_template(backend.unit_template)
        files[unit.file] = template.render(
            preamble=preamble(backend.unit_template, None), unit=unit.file[len(name) + 1:-2],
            functions=[by_name[function] for function in unit.functions],
            vectorised=unit.vectorised, simulation=simulation if unit.simulation else None,
            **common)
        for function in unit.functions:
            context = by_name[function]
            if context.get("split") and not unit.vectorised:
                files.update(_piece_files(name, context, unit, common))
    return files


def _piece_files(name: str, context: dict, unit, common: dict) -> dict:
    """The files of the pieces of a split function (``c/part.c.jinja``), by name."""
    template = code_environment().get_template("c/part.c.jinja")
    split = context["split"]
    return {file: template.render(preamble=preamble("c/part.c.jinja", None),
                                  unit=unit.file[len(name) + 1:-2], function=context,
                                  piece=piece, **common)
            for file, piece in zip(piece_files(name, context["name"], len(split["pieces"])),
                                   split["pieces"])}


def _simulation(eom):
    """The kind's SimulationSpec, or None for a kind without a batched simulation."""
    return (registry.slot(eom, "simulation")(eom)
            if registry.has_slot(eom, "simulation") else None)


def _manifest_entry(spec) -> dict:
    """One function of the manifest; ``outputs`` (the parts of a flat output, in order),
    ``returns`` (the parts its method returns) and ``calls`` (generated functions it
    calls) only where it has them."""
    entry = {"inputs": list(spec.inputs), "sizes": list(spec.sizes), "shape": list(spec.shape),
             "epilogue": spec.epilogue, "status": spec.status,
             "status_message": spec.status_message, "description": spec.description}
    if spec.outputs:
        entry["outputs"] = [{"name": name, "shape": list(shape)} for name, shape in spec.outputs]
    if spec.labels:
        entry["labels"] = list(spec.labels)
    if spec.returns:
        entry["returns"] = list(spec.returns)
    if spec.calls:
        entry["calls"] = list(spec.calls)
    return entry


def manifest_document(eom, optimised: OptimisedModule) -> dict:
    """The manifest without ``files`` and ``operation_counts`` (what its digest covers):
    generator version, robot hash, functions (inputs, shapes, what their status means, the
    parts of a flat output), parameters, each backend's files (``targets``: the first
    is the file its loader compiles or imports), whichever backends are rendered, what
    the kind adds, and each function's ``manifest_fields``."""
    name = check_name(eom.robot.name)
    document = {
        "generator": f"symdyn {__version__}",
        "robot": eom.robot.name,
        "robot_hash": eom.robot.hash(),
        "dof": eom.dof,
        "kind": eom.kind,
        "method": eom.method,
        "parameters": [p.name for p in eom.params],
        "functions": {spec.name: _manifest_entry(spec) for spec in optimised.functions},
        "targets": {target: backend.file_names(name, optimised.functions, optimised.split)
                    for target, backend in BACKENDS.items()},
    }
    simulation = _simulation(eom)
    units = {target: [unit.manifest_entry() for unit in
                      translation_units(backend, name, optimised.functions, simulation,
                                        optimised.split)]
             for target, backend in BACKENDS.items() if backend.unit_template}
    if units:
        document["units"] = units
    if registry.has_slot(eom, "manifest"):
        document.update(registry.slot(eom, "manifest")(eom))
    for spec in optimised.functions:
        clashing = sorted(key for key, _ in spec.manifest_fields if key in document)
        if clashing:
            raise ValueError(f"{spec.name}: manifest fields {', '.join(clashing)} are "
                             "already set")
        document.update(spec.manifest_fields)
    return document


def manifest(eom, optimised: OptimisedModule, files: dict) -> str:
    """``manifest.json``: :func:`manifest_document`, the operation counts (counted from the
    emitted code, see :meth:`OptimisedModule.operation_counts`) and each rendered file's
    sha256."""
    document = manifest_document(eom, optimised)
    document["operation_counts"] = optimised.operation_counts(files)
    document["files"] = {name: hashlib.sha256(text.encode()).hexdigest()
                         for name, text in sorted(files.items())}
    return json.dumps(document, indent=1, sort_keys=True) + "\n"


def render_all(eom, targets=TARGETS) -> dict:
    """Every file for ``targets`` plus ``manifest.json`` (merging into an existing one is
    the job of :func:`emit`)."""
    optimised = OptimisedModule(eom)
    files = {}
    for target in targets:
        files.update(render(eom, target, optimised))
    files["manifest.json"] = manifest(eom, optimised, files)
    return files


def emit(eom, target: str = "c", out_dir="generated") -> list:
    """Render and write ``out_dir/<name>/`` for ``target``: "c", "numba", "casadi", "jax",
    a sequence of them, or "all" (C and numba, :data:`TARGETS`).

    All files are rendered first; they are then written into a staging folder beside the
    destination, which replaces the destination in one rename, so a failure leaves either
    the old folder or the new one, never a mix or a half-written file.  Files of the other
    backend already in the folder are rewritten from the same model, so that the folder
    never holds two robots (the manifest's sha256 of each file would refuse them anyway);
    other files and subfolders are kept.  The manifest's ``files`` (each file's sha256)
    covers the files of C and numba (written or not, as before the framework backends
    existed) and of every backend written; its ``targets`` names every backend's files,
    written or not, so a loader asked for a backend that was not emitted says which file
    is missing.  An existing ``out_dir/<name>`` that is not a folder symdyn wrote (no
    ``manifest.json``) is refused, not replaced.

    Returns
    -------
    list of pathlib.Path
        The files written.

    Raises
    ------
    SymdynError
        For an unknown target or a robot name that is not ``[a-z][a-z0-9_]*`` (a name is
        a folder and file prefix, so ``../x`` or ``/tmp/x`` could write elsewhere).
    OutputError
        If the folder cannot be written or is not ours.
    """
    targets = TARGETS if target == "all" else (
        (target,) if isinstance(target, str) else tuple(target))
    for item in targets:
        if item not in BACKENDS:
            raise SymdynError(f"unknown target {item!r}; expected "
                              f"{', '.join(BACKENDS)} or all")
    name = check_name(eom.robot.name)
    folder = Path(out_dir) / name
    present = [item for item in BACKENDS
               if any((folder / file).exists() for file in BACKENDS[item].file_names(name))]
    rendered = [item for item in BACKENDS if item in (*TARGETS, *targets, *present)]
    files = render_all(eom, rendered)
    wanted = {"manifest.json"}
    listed = json.loads(files["manifest.json"])["targets"]     # units of their own too
    for item in (*targets, *present):
        wanted.update(listed.get(item) or BACKENDS[item].file_names(name))
    chosen = {file: text for file, text in files.items() if file in wanted}
    replace_folder(folder, chosen, marker="manifest.json")
    log.info("emitted %s into %s", ", ".join(sorted(chosen)), folder)
    return [folder / file for file in sorted(chosen)]
