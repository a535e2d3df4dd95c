"""Reading SymPy expressions into a sparse polynomial ring: the one reader that the
trigonometric rewriting of the code path (:mod:`symdyn.symbolic.trigonometry`) and the
LaTeX path's ring of trigonometric polynomials (:mod:`symdyn.latex.polynomials`) share,
and the one round-off rule both apply.

An expression is read by one memoised walk of its DAG: sums and products become ring sums
and products, non-negative integer powers ring powers, numbers constants of the ring's
domain, and every other node (a generator such as ``sin(q1)`` or a parameter symbol, or a
function the reader knows how to expand) is left to the reader's :meth:`RingReader.leaf`.

Round-off: where constants were doubles (an exact cancellation done in floating point
leaves 5.6e-17 cos(q3)^2 next to 4.43), a term whose coefficient is below
``ROUND_OFF`` = 1e-14 times the largest coefficient of its polynomial (or of the matrix it
belongs to) is what is left of an exact cancellation, and dropping it changes the value by
less than the rounding of the other terms (every monomial of sines and cosines is at most
1 in magnitude).
"""
from __future__ import annotations

#: relative size below which a coefficient is round-off of an inexact cancellation
ROUND_OFF = 1e-14


class NotPolynomial(ValueError):
    """An expression that is not a polynomial over the reader's generators."""


def drop_round_off(polynomial_ring, value, scale: float = 0.0):
    """``value`` without the terms whose coefficients are below :data:`ROUND_OFF` times
    the largest of ``scale`` and its own largest coefficient."""
    if not value:
        return value
    largest = max(scale, max(abs(float(c)) for c in value.values()))
    return polynomial_ring({m: c for m, c in value.items()
                            if abs(float(c)) >= ROUND_OFF * largest})


class RingReader:
    """Expression -> element of ``polynomial_ring`` (see the module docstring).

    Subclasses say what the leaves are (:meth:`leaf`), how numbers enter the domain
    (:meth:`constant`) and may watch the size of what is built (:meth:`grown`); the error
    they raise for what cannot be read is ``error``, a subclass of :class:`NotPolynomial`.
    """

    error = NotPolynomial

    def __init__(self, polynomial_ring):
        self.ring = polynomial_ring
        self.cache = {}

    def read(self, node):
        """The ring element of ``node``.

        Raises
        ------
        NotPolynomial
            (``self.error``) for a node that is not a polynomial over the generators.
        """
        cached = self.cache.get(node)
        if cached is not None:
            return cached
        value = self.leaf(node)
        if value is None:
            value = self._structure(node)
        self.cache[node] = value
        return value

    def _structure(self, node):
        if node.is_number:
            value = self.ring(self.constant(node))
        elif node.is_Add:
            value = self.ring.zero
            for argument in node.args:
                value = value + self.read(argument)
        elif node.is_Mul:
            value = self.ring.one
            for argument in node.args:
                value = value * self.read(argument)
                self.grown(value)
        elif node.is_Pow and node.exp.is_Integer and node.exp >= 0:
            value = self.read(node.base) ** int(node.exp)
            self.grown(value)
        else:
            value = self.function(node)
        return value

    def leaf(self, node):
        """The ring element of a generator node, or None for a node to be read by its
        structure."""
        return None

    def constant(self, node):
        """A number node as an element of the ring's domain."""
        return self.ring.domain.convert(node)

    def function(self, node):
        """A node that is neither a generator, a number, a sum, a product nor a power."""
        raise self.error(f"cannot read {node}")

    def grown(self, value) -> None:
        """Called with each product and power as it is built (e.g. for a size budget)."""
