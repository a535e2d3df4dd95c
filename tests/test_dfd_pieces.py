"""The pieces the emitted ``dfd`` of a tree is assembled from (issue 23 item 7): value
numbering across programs named apart (``symdyn.programs.program.value_numbered``) and M^-1
from the tree-sparse L^T D L factor (``symdyn.programs.tree_derivatives.ltdl_inverse``),
against numpy's inverse; the emitted dfd itself is checked against Pinocchio in
``test_tree_derivatives_emitted.py``."""
from types import SimpleNamespace

import numpy as np
import sympy

from symdyn.programs.program import Program, inline, value_numbered
from symdyn.programs.tree_derivatives import ltdl_inverse
from symdyn.programs.tree_factorisation import ltdl_factor_program, velocity_parents


def test_value_numbering_merges_programs_named_apart_and_keeps_values():
    x, y = sympy.symbols("x y", real=True)
    first, second = Program("a"), Program("b")
    a0 = first.name(sympy.cos(x) * y)
    a1 = first.name(a0 * x + y)
    b0 = second.name(sympy.cos(x) * y)                   # a0's value under another name
    b1 = second.name(b0 * x + y)                         # then a1's, through it
    b2 = second.name(-(a0 * x + y) * x)                  # a1's negation inside a new value
    outputs = [a1 + b1, b2 * b0]
    assignments, merged = value_numbered(first.assignments + second.assignments, outputs)
    assert [symbol for symbol, _ in assignments] == [a0, a1, b2]
    assert merged == [2 * a1, b2 * a0]
    before = inline(first.assignments + second.assignments, outputs)
    after = inline(assignments, merged)
    values = {x: 0.7, y: -1.3}
    for old, new in zip(before, after):
        assert abs(float(old.subs(values)) - float(new.subs(values))) < 1e-14


def tree_mass_matrix(parents, rng) -> np.ndarray:
    """A random positive definite M with the tree's sparsity: B^T B with B non-zero only at
    (i, j), j an ancestor of i or i itself."""
    n = len(parents)
    factor = np.zeros((n, n))
    for i in range(n):
        j = i
        while j >= 0:
            factor[i, j] = rng.normal()
            j = parents[j]
        factor[i, i] = 2.0 + abs(factor[i, i])
    return factor.T @ factor            # (B^T B)_ik = sum_j B_ji B_jk: zero off the paths


def test_tree_inverse_from_the_factor_is_numpys_inverse():
    rng = np.random.default_rng(3)
    # a floating base with two legs of three joints and one of one: nv = 13
    robot = SimpleNamespace(floating=True, parents=[-1, 0, 1, -1, 3, 4, -1])
    parents = velocity_parents(robot)
    mass = tree_mass_matrix(parents, rng)
    assert np.count_nonzero(mass == 0.0) > 0            # two branches: exact zeros
    program = Program("w")
    factor = ltdl_factor_program(robot, sympy.Matrix(mass), program)
    inverse = ltdl_inverse(factor, program)
    values = np.array(inline(program.assignments, list(inverse)), dtype=float)
    expected = np.linalg.inv(mass)
    assert np.max(np.abs(values.reshape(mass.shape) - expected)) <= 1e-12 * np.max(
        np.abs(expected))
    assert inverse == inverse.T                          # each entry formed once, mirrored
