"""Intermediate quantities: long entries nested by joint through shared, named parts.

An arm without structure (the Panda, a random arm) has entries of hundreds of terms.  They
are written in Horner form by joint, base first — Σ_μ μ(θ_L) · (part in the later joints)
— and every part of more than :data:`NEST_INLINE` terms is named once as A_{j,m}, a function
of the angles of joints j … n only, shared by every entry (and every other part) that has
it up to a rational factor.  The parts repeat because everything the links beyond joint j
contribute reaches the joints before it through the same few functions of q_j … q_n.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy

from .forms import LINE, Factor, Term, break_lines, depth, monomial_key, sum_chunks, times

#: parts of at most this many terms are written in place, not named
NEST_INLINE = 2
#: an intermediate used once is written in place when it has at most this many terms,
#: brackets at most this deep and no intermediate of its own
INLINE_ONCE = 4
INLINE_DEPTH = 1

#: the order of a factor that is an intermediate quantity (:class:`~forms.Factor`)
NODE_ORDER = 5


@dataclass
class Node:
    """An intermediate quantity A_{j,m}: a part shared by long entries, depending only on
    the angles of joints j, j+1, …"""

    symbol: sympy.Symbol
    latex: str
    joint: int
    factor: Factor
    terms: list
    uses: int = 0
    count: int = 0


class Intermediates:
    """The intermediate quantities of one document (see the module docstring).

    Parameters
    ----------
    ring : TrigPolynomials
    writer : TermWriter
        Writes the parts that stay in place (grouped by constant).
    """

    def __init__(self, ring, writer):
        self.ring = ring
        self.writer = writer
        self.nodes: dict = {}
        self._levels = None
        self._counts: dict = {}

    def _blocks(self):
        """Generator indices of each joint that has any, base first: the nesting levels."""
        if self._levels is None:
            by_joint = {}
            for angle in self.ring.angles.values():
                by_joint.setdefault(angle.joints[0], set()).update((angle.sine, angle.cosine))
            for joint, index in self.ring.position_index.items():
                by_joint.setdefault(joint, set()).add(index)
            self._levels = [(joint, frozenset(by_joint[joint])) for joint in sorted(by_joint)]
        return self._levels

    def nested_terms(self, mapped: dict, level: int) -> list:
        """Horner form by joint, base first: Σ_μ μ(θ_L) · (part in the later joints), a
        part of more than :data:`NEST_INLINE` terms named once as an intermediate
        quantity A_{L+1,m} shared by every entry that has it (up to a rational factor)."""
        blocks = self._blocks()
        if len(mapped) <= NEST_INLINE or level >= len(blocks):
            return self.writer.grouped_terms(mapped)
        block = blocks[level][1]
        children = {}
        for monomial, value in mapped.items():
            outer = tuple(e if i in block else 0 for i, e in enumerate(monomial))
            inner = tuple(0 if i in block else e for i, e in enumerate(monomial))
            children.setdefault(outer, {})[inner] = value
        if len(children) == 1:
            (outer, child), = children.items()
            return times(self.writer.monomial_factors(outer), self.nested_terms(child, level + 1))
        terms = []
        for outer in sorted(children, key=monomial_key):
            child = children[outer]
            factors = self.writer.monomial_factors(outer)
            if len(child) <= NEST_INLINE:
                terms += times(factors, self.writer.grouped_terms(child))
                continue
            zero = tuple(0 for _ in next(iter(child)))
            constant = {zero: child[zero]} if zero in child else {}
            varying = {m: v for m, v in child.items() if m != zero}
            if len(varying) <= NEST_INLINE:
                terms += times(factors, self.writer.grouped_terms(child))
                continue
            ratio, node = self.node(varying, level + 1)
            node.uses += 1
            reference = Term(ratio, [node.factor])
            terms += times(factors, self.writer.grouped_terms(constant) + [reference])
        return terms

    def node(self, mapped: dict, level: int):
        """``(ratio, node)`` with mapped = ratio · node (a new node if none matches); a node
        is named after the first joint it depends on."""
        items = sorted(mapped.items(), key=lambda mv: mv[0])
        ratio = items[0][1][1]
        key = tuple((m, id(c) if c is not None else None, r / ratio) for m, (c, r) in items)
        node = self.nodes.get(key)
        if node is None:
            normalised = {m: (c, r / ratio) for m, (c, r) in items}
            blocks = self._blocks()
            present = {i for m in mapped for i, e in enumerate(m) if e}
            first = next((index for index in range(level, len(blocks))
                          if blocks[index][1] & present), len(blocks) - 1)
            joint = blocks[first][0]
            self._counts[joint] = count = self._counts.get(joint, 0) + 1
            symbol = sympy.Symbol(f"node_{joint + 1}_{count}", real=True)
            node = Node(symbol, f"A_{{{joint + 1},{count}}}", joint,
                        Factor(f"A_{{{joint + 1},{count}}}", symbol, (NODE_ORDER, joint, count)), [],
                        count=count)
            self.nodes[key] = node
            node.terms = self.nested_terms(normalised, first)
        return ratio, node

    def ordered(self) -> list:
        return sorted(self.nodes.values(), key=lambda n: (-n.joint, n.count))

    def inline_single_use(self, term_lists) -> list:
        """Write in place the intermediates used only once whose definition is short
        (a name would not pay), in the node definitions and in ``term_lists`` (returned
        rewritten), and number the rest joint by joint."""
        inline = {id(n): n for n in self.nodes.values()
                  if n.uses <= 1 and len(n.terms) <= INLINE_ONCE
                  and max((depth(t) for t in n.terms), default=0) <= INLINE_DEPTH
                  and not any(f.order[0] == NODE_ORDER for t in n.terms for f in t.factors)}
        if inline:
            for node in self.nodes.values():
                node.terms = self._inline(node.terms, inline)
            term_lists = [self._inline(terms, inline) if terms else terms
                          for terms in term_lists]
            self.nodes = {k: n for k, n in self.nodes.items() if id(n) not in inline}
        counts = {}
        for node in self.ordered():
            counts[node.joint] = counts.get(node.joint, 0) + 1
            node.count = counts[node.joint]
            node.latex = f"A_{{{node.joint + 1},{node.count}}}"
            node.factor.latex = node.latex
            node.factor.order = (NODE_ORDER, node.joint, node.count)
        return term_lists

    def _inline(self, terms, inline) -> list:
        out = []
        for term in terms:
            inner = self._inline(term.inner, inline) if term.inner else term.inner
            nodes = [f for f in term.factors if f.order[0] == NODE_ORDER and
                     any(n.factor is f for n in inline.values())]
            if not nodes:
                out.append(Term(term.number, term.factors, inner, term.after))
                continue
            [factor] = nodes
            node = next(n for n in inline.values() if n.factor is factor)
            rest = [f for f in term.factors if f is not factor]
            body = self._inline(node.terms, inline)
            if len(body) == 1:
                out.append(Term(term.number * body[0].number, rest + body[0].factors,
                                body[0].inner, term.after + body[0].after))
            elif not rest and not term.after and term.number == 1:
                out += body
            else:
                out.append(Term(term.number, rest, body, term.after))
        return out

    def equations(self, width: float = LINE) -> list:
        """The ``align*`` lines defining each intermediate quantity, the last joint's
        first (each is defined before it is used)."""
        return [break_lines(node.latex, sum_chunks(node.terms, self.writer.number_format), width)
                for node in self.ordered()]
