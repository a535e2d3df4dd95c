"""What every command shares: the click group that turns every error into one line and
the documented exit codes, and the parsing of robot, vector, number and parameter options.

Exit status: 0 on success; 1 when a check fails, output cannot be written (disk full, no
permission) or something unexpected went wrong; 2 on bad input (a robot file, an option);
130 on Ctrl-C.  An error is one line on stderr; ``--debug`` (or ``SYMDYN_DEBUG=1``) adds
the traceback of an unexpected one.

The command line stays thin at start-up: ``symdyn`` imports every command's module to
know its options, so a command module imports click and the base modules only, and the
library (SymPy, numba, numpy, the codegen, the benchmarks) inside the functions that use
it; an option whose choices, default or help come from the library is a
:class:`LateOption`, which reads them when the command's help is shown or its options
parsed.  ``symdyn --help`` and ``symdyn emit`` then import nothing that they do not use
(``tests/test_cli_imports.py``).
"""
from __future__ import annotations

import errno
import logging
import math
import os
import re
import sys
import time
import traceback
import warnings
from pathlib import Path

import click

from .._version import __version__
from ..errors import (CheckFailed, CompilationError, InertiaWarning, OutputError,
                      SymdynError, bounded_repr)
from ..files import kind_of, write_atomic

_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)


def one_line(text) -> str:
    """``text`` on one line (a message never spans lines on the terminal)."""
    return " ".join(part.strip() for part in str(text).splitlines() if part.strip())


def debugging(context=None) -> bool:
    """Whether ``--debug`` was given or ``SYMDYN_DEBUG`` is set (to anything but 0)."""
    if os.environ.get("SYMDYN_DEBUG", "0") not in ("", "0"):
        return True
    return bool(context is not None and context.params.get("debug"))


def _fail(message: str, status: int):
    click.echo(message, err=True)
    sys.exit(status)


def _usage_error(error: click.UsageError):
    where = f" (see '{error.ctx.command_path} --help')" if error.ctx is not None else ""
    _fail(f"symdyn: error: {one_line(error.format_message())}{where}", error.exit_code)


class SymdynGroup(click.Group):
    """Turns every error into one line on stderr and the documented exit codes: symdyn's
    own errors, click's usage errors and, as a last resort, anything unexpected (its
    traceback only with ``--debug`` or ``SYMDYN_DEBUG=1``)."""

    def make_context(self, info_name, args, parent=None, **extra):
        try:
            return super().make_context(info_name, args, parent=parent, **extra)
        except click.UsageError as error:
            if type(error).__name__ == "NoArgsIsHelpError":
                raise
            _usage_error(error)
        except OutputError as error:                      # from output_file, output_folder
            _fail(f"symdyn: error: {one_line(error)}", 1)

    def invoke(self, context):
        import numpy as np
        try:
            # numbers are checked for finiteness where they are produced, so numpy's
            # overflow warnings (two lines each) are not shown; other warnings get one line
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.showwarning = _show_warning
                return super().invoke(context)
        except CheckFailed as error:
            _fail(f"symdyn: check failed: {one_line(error)}", 1)
        except CompilationError as error:
            _fail(f"symdyn: error: {error}", 2)           # the compiler's output, in full
        except OutputError as error:
            _fail(f"symdyn: error: {one_line(error)}", 1)
        except SymdynError as error:
            _fail(f"symdyn: error: {one_line(error)}", 2)
        except click.UsageError as error:
            _usage_error(error)
        except (click.exceptions.Exit, click.Abort, click.ClickException, SystemExit):
            raise
        except KeyboardInterrupt:
            _fail("symdyn: interrupted", 130)
        except Exception as error:                        # the last resort
            if isinstance(error, OSError) and error.errno == errno.EPIPE:
                raise                                     # click quiets a closed pipe
            if debugging(context):
                traceback.print_exc()
            if isinstance(error, MemoryError):
                _fail("symdyn: error: out of memory", 1)
            if isinstance(error, OSError):
                where = f": {error.filename}" if error.filename else ""
                _fail(f"symdyn: error: {error.strerror or one_line(error)}{where}", 1)
            hint = "" if debugging(context) else " (--debug or SYMDYN_DEBUG=1 shows where)"
            _fail(f"symdyn: internal error: {type(error).__name__}: "
                  f"{one_line(error)[:200]}{hint}", 1)


@click.group(cls=SymdynGroup)
@click.version_option(__version__, prog_name="symdyn")
@click.option("-v", "--verbose", count=True, help="More log output (-v info, -vv debug).")
@click.option("--debug", is_flag=True,
              help="Show the traceback of an unexpected error (also SYMDYN_DEBUG=1).")
def main(verbose, debug):
    """Symbolic equations of motion for robots, and fast C / numba code from them."""
    level = logging.WARNING - 10 * min(verbose, 2)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    warnings.showwarning = _show_warning


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """Robot-file warnings as one line on stderr (``symdyn: warning: ...``)."""
    if issubclass(category, InertiaWarning):
        click.echo(f"symdyn: warning: {message}", err=True)
    else:
        click.echo(warnings.formatwarning(message, category, filename, lineno, line),
                   err=True, nl=False)


def parse_number(text, option: str) -> float:
    """A finite number written with ASCII digits (``1``, ``-0.5``, ``2e-3``)."""
    word = str(text).strip()
    if not _NUMBER.fullmatch(word):
        raise SymdynError(f"{option}: expected a number, got {bounded_repr(word)}")
    value = float(word)
    if not math.isfinite(value):
        raise SymdynError(f"{option}: {bounded_repr(word)} is not a finite number")
    return value


class Number(click.ParamType):
    """A click option type: a finite float (:func:`parse_number`), optionally above or at
    least ``minimum``."""

    name = "number"

    def __init__(self, minimum: float | None = None, strict: bool = False):
        self.minimum = minimum
        self.strict = strict

    def convert(self, value, parameter, context):
        if isinstance(value, float) and math.isfinite(value):
            number = value
        else:
            try:
                number = parse_number(value, "value")
            except SymdynError:
                self.fail(f"expected a finite number, got {bounded_repr(str(value))}",
                          parameter, context)
        if self.minimum is not None and (number < self.minimum
                                         or (self.strict and number == self.minimum)):
            relation = "greater than" if self.strict else "at least"
            self.fail(f"must be {relation} {self.minimum:g}, got {number:g}", parameter,
                      context)
        return number


FINITE = Number()
POSITIVE = Number(0.0, strict=True)
NON_NEGATIVE = Number(0.0)


class Count(click.IntRange):
    """A click option type: an integer from ``minimum`` to ``maximum`` written with ASCII
    digits (``int`` would also take ``1_000`` and ``٣``)."""

    name = "count"

    def __init__(self, minimum: int, maximum: int):
        super().__init__(minimum, maximum)

    def convert(self, value, parameter, context):
        if isinstance(value, str) and not re.fullmatch(r"[+-]?[0-9]+", value.strip(),
                                                       re.ASCII):
            self.fail(f"expected an integer, got {bounded_repr(value)}", parameter, context)
        return super().convert(value, parameter, context)


def output_file(context, parameter, value):
    """Callback of a file-output option: a folder in the way is an output that cannot be
    written (exit 1, docs/DESIGN.md), said before any work is done."""
    if value is not None and kind_of(value) == "a folder":
        raise OutputError(f"cannot write {value}: it is a folder (give a file name)")
    return value


def output_folder(context, parameter, value):
    """Callback of a folder-output option: a file, device or FIFO in the way is an output
    that cannot be written (exit 1), said before any work is done."""
    kind = kind_of(value) if value is not None else None
    if kind is not None and kind != "a folder":
        raise OutputError(f"cannot write into {value}: {value} is {kind}, not a folder")
    return value


class LateOption(click.Option):
    """A click option some of whose attributes (``type``, ``default``, ``help``) come from
    the library and are read only when the command's help is shown or its options are
    parsed, not when ``symdyn`` starts (the module docstring).

    Parameters
    ----------
    late : callable
        Of no arguments, returning ``{attribute: value}``; called once.
    """

    def __init__(self, *arguments, late, **options):
        super().__init__(*arguments, **options)
        self._late = late

    def _read_late(self) -> None:
        if self._late is not None:
            late, self._late = self._late, None
            for attribute, value in late().items():
                setattr(self, attribute, value)

    def get_help_record(self, context):
        self._read_late()
        return super().get_help_record(context)

    def handle_parse_result(self, context, options, arguments):
        self._read_late()
        return super().handle_parse_result(context, options, arguments)


def _derivation_methods() -> dict:
    from ..symbolic.derivation import METHODS
    return {"type": click.Choice(METHODS), "default": METHODS[0]}


def method_option(function):
    """``--method``: one of the derivations (``symdyn.symbolic.METHODS``)."""
    return click.option("--method", cls=LateOption, late=_derivation_methods,
                        show_default=True)(function)


_ROBOT_OPTIONS = "symdyn.robot_options"


def _remember(context, parameter, value):
    context.meta.setdefault(_ROBOT_OPTIONS, {})[parameter.name] = value
    return value


def robot_options(function):
    """``--tip``, ``--base``, ``--lock NAME=VALUE``, ``--floating``, ``--planar``,
    ``--rotors FILE`` (URDF files) and ``--strict``: how :func:`load_model` reads the command's robot."""
    options = [
        click.option("--strict", is_flag=True, expose_value=False, callback=_remember,
                     help="Refuse inertias that break the triangle inequality."),
        click.option("--lock", "lock", multiple=True, metavar="JOINT=VALUE",
                     expose_value=False, callback=_remember,
                     help="URDF: hold a joint at a value (rad or m); repeatable."),
        click.option("--base", "base", metavar="LINK", expose_value=False, callback=_remember,
                     help="URDF: the link where the chain starts (default: the root)."),
        click.option("--tip", "tip", metavar="LINK", expose_value=False, callback=_remember,
                     help="URDF: the link where the chain ends (the fk frame)."),
        click.option("--floating", is_flag=True, expose_value=False, callback=_remember,
                     help="URDF: a free-flying base (the root link): a tree."),
        click.option("--planar", is_flag=True, expose_value=False, callback=_remember,
                     help="URDF: a planar base (x, y, yaw; wheeled robots): a tree."),
        click.option("--rotors", "rotors", metavar="FILE", expose_value=False,
                     callback=_remember,
                     help="URDF: a rotor file (aerial manipulators; with --floating)."),
    ]
    for option in options:
        function = option(function)
    return function


def parse_locks(items) -> dict:
    """``{joint: value}`` from ``--lock NAME=VALUE`` options."""
    locked = {}
    for item in items or ():
        name, separator, value = item.partition("=")
        if not separator or not name.strip():
            raise SymdynError(f"--lock: expected JOINT=VALUE, got {bounded_repr(item)}")
        locked[name.strip()] = parse_number(value, f"--lock {bounded_repr(name.strip())}")
    return locked


def robot_options_given() -> bool:
    """Whether the command was given any of :func:`robot_options`."""
    context = click.get_current_context(silent=True)
    options = context.meta.get(_ROBOT_OPTIONS, {}) if context is not None else {}
    return any(options.values())


def load_model(name):
    """The model of a bundled name or robot file, read with the command's
    :func:`robot_options` (``--tip``, ``--base``, ``--lock``, ``--floating``, ``--planar``,
    ``--strict``)."""
    from ..io.load import load_robot
    context = click.get_current_context(silent=True)
    options = context.meta.get(_ROBOT_OPTIONS, {}) if context is not None else {}
    return load_robot(name, strict=bool(options.get("strict")), base=options.get("base"),
                      tip=options.get("tip"), locked=parse_locks(options.get("lock")),
                      floating=bool(options.get("floating")),
                      planar=bool(options.get("planar")), rotors=options.get("rotors"))


#: The values of ``--fd-method`` (``symdyn.codegen.tree_forward_dynamics.FD_METHODS``).
FD_METHOD_CHOICES = ("auto", "aba", "ltdl")
FD_METHOD_HELP = ("A tree's fd: aba (the articulated-body algorithm), ltdl (the "
                  "tree-sparse L^T D L of M) or auto (the program with fewer operations, "
                  "the ABA's weighted by 0.9; the default).  Refused for a chain robot, whose "
                  "fd is always the Cholesky solve of M.")


def fd_method_option(function):
    """``--fd-method auto|aba|ltdl``: how a tree's ``fd`` is emitted
    (``TreeEquations.fd_method``); not given: None (``auto``)."""
    return click.option("--fd-method", "fd_method", type=click.Choice(FD_METHOD_CHOICES),
                        default=None, help=FD_METHOD_HELP)(function)


def refuse_tree_options(model, **given) -> None:
    """One SymdynError where ``model`` is not a tree and one of ``given`` (``{option's
    name without dashes, with underscores: value}``) was given: ``--contacts``,
    ``--task-frames``, ``--fd-method`` are for kinematic trees."""
    if model.kind == "tree":
        return
    for name, value in given.items():
        if value:
            option = "--" + name.replace("_", "-")
            why = (", whose fd is always the Cholesky solve of M" if name == "fd_method"
                   else "")
            raise SymdynError(f"{model.name}: {option} is for kinematic trees (this is a "
                              f"{model.kind}{why})")


def with_emit_options(equations, model, contacts=(), task_frames=(),
                      derivatives: bool = False, baumgarte=None, fd_method=None):
    """``equations`` of ``model`` with the emit options of the command line: a tree's
    contact sets (``--contacts``, each emitted as its ``contact_dynamics``), the Baumgarte
    gains ``baumgarte`` ((Kp, Kd) or ``"KP,KD"``, ``--baumgarte``, only with contacts),
    task frames (``--task-frames``, names or comma-separated lists), ``derivatives``
    (``--derivatives``: a tree's ``dtau``, ``dfd`` and each set's
    ``contact_dynamics_derivatives``; a manipulator always has them) and ``fd_method``
    (``--fd-method``: a tree's ``TreeEquations.fd_method``; None keeps ``auto``).  An
    option that does not apply to the model's kind is one SymdynError."""
    from dataclasses import replace
    from ..symbolic.tree import baumgarte_gains
    refuse_tree_options(model, contacts=contacts, task_frames=task_frames,
                        fd_method=fd_method)
    if fd_method is not None:
        equations = replace(equations, fd_method=fd_method)
    if contacts:
        equations = replace(equations, contact_sets=tuple(contacts))
    if baumgarte is not None:
        if not contacts:
            raise SymdynError("--baumgarte applies to the contact sets of --contacts; give "
                              "--contacts FRAME,FRAME,...")
        equations = replace(equations, baumgarte=baumgarte_gains(baumgarte))
    if task_frames:
        equations = replace(equations, task_frames=tuple(
            name.strip() for text in task_frames for name in text.split(",")
            if name.strip()))
    if derivatives and model.kind == "tree":
        equations = replace(equations, derivatives=True)
    elif derivatives and model.kind != "manipulator":
        raise SymdynError(f"{model.name}: --derivatives is for kinematic trees and "
                          f"manipulators (this is a {model.kind})")
    return equations


def emit_and_load(model, folder, backend: str = "c", contacts=(), baumgarte=None,
                  derivatives: bool = False, fd_method=None) -> tuple:
    """Derive and emit ``model`` (as the command read it, options included) into
    ``folder`` and load it: ``(dynamics, {stage: seconds})``, the stages derive, emit and
    compile-and-load timed; ``contacts``, ``baumgarte``, ``derivatives`` and
    ``fd_method`` as :func:`with_emit_options`."""
    from ..codegen.emission import emit
    from ..runtime import load
    from ..symbolic.derivation import derive
    stages = {}
    start = time.perf_counter()
    equations = with_emit_options(derive(model), model, contacts=contacts,
                                  derivatives=derivatives, baumgarte=baumgarte,
                                  fd_method=fd_method)
    stages["derive"] = time.perf_counter() - start
    start = time.perf_counter()
    emit(equations, backend, folder)
    stages[f"emit {backend}"] = time.perf_counter() - start
    start = time.perf_counter()
    dynamics = load(Path(folder) / model.name, backend=backend)
    stages["compile and load"] = time.perf_counter() - start
    return dynamics, stages


def parse_numbers(text, option: str, counts) -> list:
    """Finite numbers from comma- or space-separated ``text``, as many as one of
    ``counts``; an empty item between commas (``0.1,,0.2``) is an error, not skipped."""
    expected = " or ".join(str(c) for c in counts)
    if "," in str(text) and any(not item.strip() for item in str(text).split(",")):
        raise SymdynError(f"{option}: an empty value between commas in "
                          f"{bounded_repr(str(text))} (expected {expected} numbers)")
    words = str(text).replace(",", " ").split()
    if len(words) not in counts:
        raise SymdynError(f"{option}: expected {expected} numbers, got {len(words)}")
    for word in words:
        if not _NUMBER.fullmatch(word):
            raise SymdynError(f"{option}: expected {expected} comma-separated numbers, got "
                              f"{bounded_repr(str(text))}")
    return [parse_number(word, option) for word in words]


def parse_vector(text, n, option):
    """``n`` finite numbers from comma- or space-separated ``text`` (zeros when not given)."""
    import numpy as np
    if text is None:
        return np.zeros(n)
    return np.array(parse_numbers(text, option, (n,)))


def parse_parameters(text, robot):
    """``{name: value}`` for every free parameter of ``robot`` from ``name=value,...``."""
    names = robot.parameter_names
    values = {}
    for item in (text or "").replace(";", ",").split(","):
        if not item.strip():
            continue
        if "=" not in item:
            raise SymdynError(f"--params: expected name=value, got "
                              f"{bounded_repr(item.strip())}")
        key, value = item.split("=", 1)
        key = key.strip()
        if key not in names:
            raise SymdynError(f"--params: {bounded_repr(key)} is not a parameter of {robot.name} "
                              f"(parameters: {', '.join(names) or 'none'})")
        if not _NUMBER.fullmatch(value.strip()):
            raise SymdynError(f"--params: {key} needs a number, got "
                              f"{bounded_repr(value.strip())}")
        values[key] = parse_number(value, f"--params {key}")
    missing = [n for n in names if n not in values]
    if missing:
        raise SymdynError(f"{robot.name} has free parameters; give --params for "
                          f"{', '.join(missing)}")
    return values


def write_or_print(text: str, output) -> None:
    """Write ``text`` to ``output`` (atomically) or print it."""
    if output:
        write_atomic(output, text)
        click.echo(f"wrote {output}", err=True)
    else:
        click.echo(text, nl=False)
