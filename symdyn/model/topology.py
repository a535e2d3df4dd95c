"""The topology of a kinematic tree: which body hangs from which, as an immutable value.

Bodies are numbered ``0 .. n-1``; ``parents[i]`` is the index of body ``i``'s parent, or
``-1`` where body ``i`` hangs from the world (the root; a tree may have several bodies on
the world, e.g. two arms on a fixed table).  A serial chain is the case
``parents = (-1, 0, 1, ..., n-2)``.  The joint of body ``i`` is the joint between
``parents[i]`` and ``i``, so a body and its joint share an index.

Only the structure lives here: no frames, masses or joint types (those are the numeric
:class:`symdyn.numeric.tree.TreeModel`'s, and later a symbolic tree model's).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

from ..errors import SymdynError, bounded_repr

WORLD = -1
"""The parent index of a body attached to the world."""


@dataclass(frozen=True)
class Topology:
    """A tree of ``n`` bodies given by the parent of each.

    Parameters
    ----------
    parents : sequence of int, length n
        ``parents[i]`` is body ``i``'s parent index in ``0 .. n-1``, or ``-1``
        (:data:`WORLD`) for a body on the world.

    Raises
    ------
    SymdynError
        If ``parents`` is not a sequence of integers, an index is out of range, a body is
        its own parent, or the parents form a cycle (a body that never reaches the world).

    Examples
    --------
    >>> Topology((-1, 0, 1)).is_chain
    True
    >>> legs = Topology((-1, 0, 1, 0, 3))          # a base with two 2-body legs
    >>> legs.children(0), legs.path(2, 4)
    ((1, 3), (2, 1, 0, 3, 4))
    """

    parents: tuple

    def __post_init__(self):
        try:
            parents = tuple(self.parents)
        except TypeError:
            raise SymdynError(f"tree topology: parents must be a sequence of integers, "
                              f"not {bounded_repr(self.parents)}") from None
        count = len(parents)
        for body, parent in enumerate(parents):
            if isinstance(parent, bool) or not hasattr(parent, "__index__"):
                raise SymdynError(f"tree topology: body {body}: parent must be an integer "
                                  f"(-1 for the world), not {bounded_repr(parent)}")
            parent = int(parent.__index__())
            if not WORLD <= parent < count:
                raise SymdynError(f"tree topology: body {body}: parent {parent} is out of "
                                  f"range (-1 for the world, or 0 to {count - 1})")
            if parent == body:
                raise SymdynError(f"tree topology: body {body} is its own parent")
        parents = tuple(int(p.__index__()) for p in parents)
        object.__setattr__(self, "parents", parents)
        # every body must reach the world: walk up with a colour per body (no recursion)
        state = [0] * count                       # 0 unseen, 1 on the current walk, 2 done
        for start in range(count):
            walk, body = [], start
            while body != WORLD and state[body] == 0:
                state[body] = 1
                walk.append(body)
                body = parents[body]
            if body != WORLD and state[body] == 1:
                cycle = walk[walk.index(body):]
                raise SymdynError("tree topology: the parents form a cycle through bodies "
                                  + " -> ".join(str(b) for b in cycle + [body])
                                  + " (no body of it reaches the world)")
            for visited in walk:
                state[visited] = 2

    # -- construction ------------------------------------------------------------------
    @classmethod
    def chain(cls, count: int) -> "Topology":
        """The serial chain of ``count`` bodies: ``parents = (-1, 0, 1, ..., count-2)``."""
        if isinstance(count, bool) or not isinstance(count, int) or count < 0:
            raise SymdynError(f"tree topology: a chain needs a body count >= 0, "
                              f"not {bounded_repr(count)}")
        return cls(tuple(range(-1, count - 1)))

    # -- structure ---------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.parents)

    @property
    def count(self) -> int:
        """The number of bodies ``n``."""
        return len(self.parents)

    def _check(self, body) -> int:
        if isinstance(body, bool) or not hasattr(body, "__index__") \
                or not 0 <= int(body.__index__()) < len(self.parents):
            raise SymdynError(f"tree topology: no body {bounded_repr(body)} "
                              f"(bodies are 0 to {len(self.parents) - 1})")
        return int(body.__index__())

    @cached_property
    def _children(self) -> tuple:
        children = [[] for _ in self.parents]
        for body, parent in enumerate(self.parents):
            if parent != WORLD:
                children[parent].append(body)
        return tuple(tuple(c) for c in children)

    def parent(self, body: int) -> int:
        """The parent of ``body`` (``-1`` for the world)."""
        return self.parents[self._check(body)]

    def children(self, body: int) -> tuple:
        """The bodies whose parent is ``body``, in increasing index."""
        return self._children[self._check(body)]

    @property
    def roots(self) -> tuple:
        """The bodies attached to the world, in increasing index."""
        return tuple(b for b, p in enumerate(self.parents) if p == WORLD)

    @property
    def leaves(self) -> tuple:
        """The bodies without children (the tips: feet, fingertips, tools)."""
        return tuple(b for b, c in enumerate(self._children) if not c)

    def ancestors(self, body: int) -> tuple:
        """The bodies from ``body``'s parent up to its root, nearest first (empty for a
        root)."""
        body = self._check(body)
        found = []
        body = self.parents[body]
        while body != WORLD:
            found.append(body)
            body = self.parents[body]
        return tuple(found)

    def support(self, body: int) -> tuple:
        """The bodies from the root down to ``body`` itself, root first: the joints whose
        motion moves ``body`` (the non-zero columns of its Jacobian)."""
        return tuple(reversed(self.ancestors(body))) + (self._check(body),)

    def depth(self, body: int) -> int:
        """The number of ancestors of ``body``: 0 for a body on the world."""
        return len(self.ancestors(body))

    def subtree(self, body: int) -> tuple:
        """``body`` and all its descendants, in depth-first order (parents before
        children; the joints ``body``'s joint carries)."""
        found, stack = [], [self._check(body)]
        while stack:
            current = stack.pop()
            found.append(current)
            stack.extend(reversed(self._children[current]))
        return tuple(found)

    def path(self, start: int, end: int) -> tuple:
        """The bodies from ``start`` to ``end`` along the tree, both included: up from
        ``start`` to the nearest common ancestor, then down to ``end``.  Where the two are
        only joined through the world (different roots), the path passes through ``-1``.
        """
        up = (self._check(start),) + self.ancestors(start)
        down = (self._check(end),) + self.ancestors(end)
        on_down = set(down)
        for i, body in enumerate(up):
            if body in on_down:
                j = down.index(body)
                return up[:i + 1] + tuple(reversed(down[:j]))
        return up + (WORLD,) + tuple(reversed(down))

    # -- order -------------------------------------------------------------------------
    @property
    def is_topological(self) -> bool:
        """Whether every parent comes before its children (``parents[i] < i``), the order
        in which one forward pass of a recursion reaches every parent first."""
        return all(parent < body for body, parent in enumerate(self.parents))

    @property
    def is_depth_first(self) -> bool:
        """Whether the numbering is a depth-first preorder: topological, and every
        subtree a contiguous range of indices ``i .. i + len(subtree(i)) - 1`` (the order
        Pinocchio's algorithms assume of its joints, e.g. its CRBA's column blocks)."""
        return self.is_topological and all(
            self.subtree(body) == tuple(range(body, body + len(self.subtree(body))))
            for body in range(len(self.parents)))

    def topological_order(self) -> tuple:
        """An order of all bodies with every parent before its children (roots first,
        then depth-first), for a tree numbered in any order."""
        order = []
        for root in self.roots:
            order.extend(self.subtree(root))
        return tuple(order)

    @property
    def is_chain(self) -> bool:
        """Whether the tree is the serial chain ``(-1, 0, 1, ...)``."""
        return self.parents == tuple(range(-1, len(self.parents) - 1))
