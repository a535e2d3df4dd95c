"""Backends: a small config each (printer, templates, file names, argument layout).

Adding a backend means adding one :class:`Backend` here and a template folder.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from .printers import CPrinter, NumbaPrinter


@dataclass(frozen=True)
class Backend:
    name: str
    printer: Callable
    templates: tuple          # (template path relative to symdyn/templates, output pattern)


C = Backend("c", CPrinter, (("c/dynamics.h.jinja", "{name}_dynamics.h"),
                            ("c/dynamics.c.jinja", "{name}_dynamics.c")))
NUMBA = Backend("numba", NumbaPrinter, (("numba/module.py.jinja", "{name}_numba.py"),))

BACKENDS = {"c": C, "numba": NUMBA}


def c_signature(inputs, has_params) -> str:
    arguments = [f"const double *{name}" for name in inputs]
    if has_params:
        arguments.append("const double *params")
    arguments.append("double *out")
    return ", ".join(arguments)


def c_batch_call(inputs, has_params, sizes, size) -> str:
    arguments = [f"{name} + k * {length}" for name, length in zip(inputs, sizes)]
    if has_params:
        arguments.append("params")
    arguments.append(f"out + k * {size}")
    return ", ".join(arguments)


def numba_arguments(inputs, has_params) -> str:
    return ", ".join(list(inputs) + (["params"] if has_params else []))


def numba_batch_call(inputs, has_params) -> str:
    return ", ".join([f"{name}[k]" for name in inputs] + (["params"] if has_params else []))
