"""How the JAX module stacks a program's entries (`_stack`, a chain of selects) and
separates fd's entries from its Cholesky factor (`_barrier`, a two-step scan): the same
values as a plain stack, derivatives through both, and the property they exist for — in
XLA:CPU's compiled vmapped batch every sine and cosine of the program appears once, not
once per output entry that uses it (now all of them in one `_sincos`)."""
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


def test_stack_is_a_plain_stack_of_its_values(module):
    values = [1.5, -2.0, 3.25, 0.0, 7.0, -1e-300]
    np.testing.assert_array_equal(np.asarray(module._stack(values)), values)
    np.testing.assert_array_equal(np.asarray(module._stack(values, (2, 3))),
                                  np.reshape(values, (2, 3)))
    rows = [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]]
    np.testing.assert_array_equal(np.asarray(module._stack(rows)), rows)
    assert module._stack([2.5], ()).shape == ()
    batch = np.random.default_rng(4).uniform(-1, 1, (5, 6))
    stacked = jax.vmap(lambda x: module._stack([x[i] for i in range(6)], (3, 2)))(batch)
    np.testing.assert_array_equal(np.asarray(stacked), batch.reshape(5, 3, 2))


def test_barrier_is_the_identity_for_values_and_derivatives(module):
    x = jnp.array([[0.5, -1.5, 2.0], [3.0, 4.0, -0.25]])
    np.testing.assert_array_equal(np.asarray(module._barrier(x)), np.asarray(x))
    weights = jnp.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    gradient = jax.grad(lambda y: jnp.sum(module._barrier(y) ** 2 * weights))(x)
    np.testing.assert_allclose(np.asarray(gradient), np.asarray(2 * x * weights), rtol=1e-15)
    forward = jax.jacfwd(module._barrier)(x)
    np.testing.assert_array_equal(np.asarray(forward).reshape(6, 6), np.eye(6))


def _source_count(module, name: str, call: str) -> int:
    source = open(module.__file__).read()
    body = source[source.index(f"def {name}("):]
    body = body[:body.index("\ndef ", 1)]
    return body.count(call)


def test_a_vmapped_fd_computes_each_sine_once(module):
    """scara's fd (one sine and one cosine in its program): with the entries concatenated
    and no barrier, XLA:CPU computed the sine twice and the cosine three times.  Its sin
    and cos are one _sincos of its angles (the polynomial; XLA's sine and cosine only in
    the branch for angles beyond _TRIG_LIMIT): in the compiled vmapped batch one sine and
    one cosine, each over the batch's angles together."""
    assert _source_count(module, "fd", "jnp.sin(") == _source_count(module, "fd", "jnp.cos(") == 0
    assert _source_count(module, "fd", "_sincos(") == 1
    inputs = [np.zeros((64, module.DOF))] * 3
    text = module.jit(jax.vmap(module.fd)).lower(*inputs).compile().as_text()
    for op in ("sine", "cosine"):
        compiled = re.findall(rf"= f64\[([^\]]*)\]\S* {op}\(", text)
        assert len(compiled) == 1 and compiled[0].startswith("64"), (op, compiled)
