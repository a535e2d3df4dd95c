"""The JAX module's helpers: its sin and cos (`_sincos`: the C blocked kernels' polynomial
in jax.numpy, jnp.sin/jnp.cos beyond `_TRIG_LIMIT` by a branch over the whole batch):
values within a few ulp of libm (numpy), libm's own beyond the limit, NaN and infinity as
libm, derivatives cos and -sin to any order through grad, jacfwd, jacrev and vmap, and the
branch kept a branch (not a select of both sides) under vmap; `_gather` (the outputs of
more than n entries: each distinct entry into an array of its own through `_barrier`,
then concatenated) and `_negated_product` (dfd's -M^-1 products by scalar sums): the same
values as a plain stack and a matmul, repeated entries kept, derivatives, under vmap."""
import re

import numpy as np
import pytest

from helpers import rendered_jax_module

jax = pytest.importorskip("jax")
jnp = pytest.importorskip("jax.numpy")


@pytest.fixture(scope="module")
def module():
    """scara's JAX module."""
    return rendered_jax_module("scara")


def _angles():
    generator = np.random.default_rng(7)
    quadrants = np.arange(-40, 41) * (np.pi / 4)          # the reduction's boundaries
    return np.concatenate([generator.uniform(-4, 4, 400), generator.uniform(-1e5, 1e5, 400),
                           quadrants, np.nextafter(quadrants, 0.0), [0.0, -0.0, 1e-300]])


def test_values_are_libm_to_a_few_ulp(module):
    angles = _angles()
    sines, cosines = (np.asarray(x) for x in jax.jit(module._sincos)(angles))
    for ours, theirs in ((sines, np.sin(angles)), (cosines, np.cos(angles))):
        assert np.max(np.abs(ours - theirs)) <= 4 * np.finfo(float).eps
    small = np.abs(angles) < 0.7
    np.testing.assert_allclose(sines[small], np.sin(angles[small]), rtol=4e-16, atol=0)


def test_beyond_the_limit_libm_and_special_values(module):
    angles = np.array([0.5, 1e5, np.nextafter(1e5, np.inf), -3e7, 1e300, np.nan, np.inf,
                       -np.inf])
    sincos = jax.jit(module._sincos)
    sines, cosines = (np.asarray(x) for x in sincos(angles))
    beyond = np.abs(angles) > module._TRIG_LIMIT
    exact = jax.jit(lambda x: (jnp.sin(x), jnp.cos(x)))(angles)
    np.testing.assert_array_equal(sines[beyond], np.asarray(exact[0])[beyond])
    np.testing.assert_array_equal(cosines[beyond], np.asarray(exact[1])[beyond])
    assert np.isnan(sines[5:]).all() and np.isnan(cosines[5:]).all()
    assert abs(sines[1] - np.sin(1e5)) <= 4 * np.finfo(float).eps
    # one large angle in a vmapped batch: libm for it, the polynomial for the others
    batch = jax.jit(jax.vmap(sincos))(angles[:5].reshape(5, 1))
    np.testing.assert_array_equal(np.asarray(batch[0]).ravel(), sines[:5])
    alone = np.asarray(jax.jit(jax.vmap(sincos))(angles[:1].reshape(1, 1))[0]).ravel()
    np.testing.assert_array_equal(alone, sines[:1])


def test_derivatives_to_second_order_and_under_vmap(module):
    angles = _angles()[::97]
    sine = lambda x: module._sincos(x)[0]               # noqa: E731
    cosine = lambda x: module._sincos(x)[1]             # noqa: E731
    scalar_sine = lambda x: sine(jnp.reshape(x, (1,)))[0]  # noqa: E731
    derivatives = jax.jit(lambda x: (jax.grad(lambda y: jnp.sum(sine(y)))(x),
                                     jax.jacfwd(cosine)(x), jax.jacrev(sine)(x),
                                     jax.vmap(jax.grad(jax.grad(scalar_sine)))(x)))
    first, forward, reverse, second = (np.asarray(x) for x in derivatives(angles))
    sines, cosines = (np.asarray(x) for x in jax.jit(module._sincos)(angles))
    np.testing.assert_array_equal(first, cosines)
    np.testing.assert_array_equal(forward, np.diag(-sines))
    np.testing.assert_array_equal(reverse, np.diag(cosines))
    np.testing.assert_array_equal(second, -sines)


def test_the_fallback_stays_a_branch_under_vmap(module):
    """With a batched predicate, vmap turns a cond into a select of both sides (no cond in
    the jaxpr); _any's batched rule reduces over the batch, so the cond stays."""
    text = str(jax.make_jaxpr(jax.vmap(module._sincos))(np.zeros((16, 3))))
    assert "cond[" in text
    flags = jax.vmap(module._any)(np.array([[False], [True], [False]]))
    assert np.asarray(flags).tolist() == [True] * 3     # the batch's any, for every state


def test_gather_is_a_plain_stack_with_repeats_and_constants(module):
    def symmetric(x):
        a, b, c = x[0], x[1] * x[2], jnp.sin(x[2])
        return module._gather([a, b, 0.0, b, c, a, 0.0, a, 2.5], (3, 3))
    batch = np.random.default_rng(5).uniform(-1, 1, (4, 3))
    gathered = np.asarray(jax.jit(jax.vmap(symmetric))(batch))
    for x, matrix in zip(batch, gathered):
        a, b, c = x[0], x[1] * x[2], np.sin(x[2])
        np.testing.assert_array_equal(matrix, [[a, b, 0.0], [b, c, a], [0.0, a, 2.5]])
    gradient = jax.grad(lambda x: jnp.sum(symmetric(x) * jnp.arange(9.0).reshape(3, 3)))
    x = batch[0]
    expected = np.array([0 + 5 + 7, (1 + 3) * x[2], (1 + 3) * x[1] + 4 * np.cos(x[2])])
    np.testing.assert_allclose(np.asarray(gradient(x)), expected, rtol=1e-15)


def test_negated_product_is_minus_the_matmul(module):
    left, right = np.random.default_rng(6).uniform(-1, 1, (2, 3, 4, 4))
    product = jax.jit(jax.vmap(module._negated_product))(left, right)
    np.testing.assert_allclose(np.asarray(product), -(left @ right), rtol=1e-14, atol=1e-15)


def test_a_tuple_of_angles_gives_tuples_of_the_same_values(module):
    """The functions pass their angles as a tuple (each angle a batch of its own under
    vmap): the same sines, cosines and derivatives as one array of them, also with one
    angle of a vmapped batch beyond the limit."""
    angles = np.array([[0.3, -2.0, 7.5], [1e6, 0.1, -0.4]])
    as_tuple = jax.jit(jax.vmap(lambda x: module._sincos((x[0], x[1], x[2]))))(angles)
    as_array = jax.jit(jax.vmap(module._sincos))(angles)
    for ours, theirs in zip(as_tuple, as_array):
        np.testing.assert_array_equal(np.stack(ours, axis=-1), np.asarray(theirs))
    forward = jax.jacfwd(lambda x: module._sincos((x[0], x[1]))[1])(angles[0, :2])
    np.testing.assert_array_equal(np.asarray(forward), np.diag(-np.sin(angles[0, :2])))


def test_a_vmapped_function_branches_on_one_array_per_angle(module):
    """In the compiled vmapped M, the fallback's conditional returns one (batch,) array per
    sine and cosine: no (batch, angles) array, which XLA:CPU laid out angle-major and
    transposed in the branch."""
    text = module.jit(jax.vmap(module.M)).lower(np.zeros((64, module.DOF))).compile().as_text()
    results = re.findall(r"= \(([^)]*)\) conditional\(", text)
    assert results
    for result in results:
        assert set(re.findall(r"f64\[[^\]]*\]", result)) == {"f64[64]"}, result
