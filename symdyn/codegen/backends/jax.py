"""The JAX backend: a module of pure ``jax.numpy`` functions in float64, templates in
``templates/jax``.

Each function's straight-line program is printed as Python over JAX scalars
(``jnp.sin(q[0])``), so ``jax.jit``, ``jax.vmap``, ``jax.grad`` and ``jax.jacfwd``
compose with it and XLA sees the same operations as the C function.  The module sets
``jax_enable_x64`` when imported.  Rendering needs no jax; only loading it does.
"""
from __future__ import annotations

from .casadi import CasadiPrinter
from .base import PythonFunctionBackend
from .jax_materialisation import materialised, with_barriers


class JaxPrinter(CasadiPrinter):
    """Python over ``jax.numpy`` scalars, symbols mapped to slots (``q[0]``)."""

    functions = {"sin": "jnp.sin", "cos": "jnp.cos", "tan": "jnp.tan", "exp": "jnp.exp",
                 "log": "jnp.log", "sqrt": "jnp.sqrt", "atan2": "jnp.arctan2",
                 "Abs": "jnp.abs", "sign": "jnp.sign"}


class JaxBackend(PythonFunctionBackend):
    """Functions ``NAME(q, ..., params)`` returning a ``jax.Array`` of the function's shape
    (a tuple of arrays for a flat output of several parts)."""

    name = "jax"
    templates = (("jax/module.py.jinja", "{name}_jax.py"),)
    paired_trigonometry = True

    def printer(self, slots):
        return JaxPrinter(slots)

    def refine_program(self, context: dict) -> dict:
        """A function whose entries are gathered into one array (a matrix, or several
        parts: M, dtau; not the vectors, which `_stack` computes in one loop, nor the
        forms with an epilogue) gets its shared temporaries computed once, into arrays
        of their own (:mod:`.jax_materialisation`)."""
        gathered = context["parts"] or context["size"] > max(context["sizes"], default=0)
        if context["epilogue"] or not gathered:
            return {}
        chosen = materialised(context["temporaries"], context["outputs"])
        return {"temporaries": with_barriers(context["temporaries"], chosen)}
