"""The JAX module's `_gather` (the outputs of more than n entries: each distinct entry into
an array of its own through `_barrier`, then concatenated) and `_negated_product` (dfd's
-M^-1 products by scalar sums): the same values as a plain stack and a matmul, repeated
entries kept, derivatives through both, under vmap."""
import numpy as np
import pytest

from helpers import rendered_jax_module

jax = pytest.importorskip("jax")
jnp = pytest.importorskip("jax.numpy")


@pytest.fixture(scope="module")
def module():
    """scara's JAX module."""
    return rendered_jax_module("scara")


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
