"""The JAX backend's choice of temporaries computed into arrays of their own
(`codegen/backends/jax_materialisation`): the one-pass rule c (u - 1) >= least, the
`_barrier` statements placed before a member's first use, the values unchanged (the
rewritten program under jax.vmap equals the plain one to 1e-13: not bit for bit, since the
barriers move XLA's fusion boundaries and with them its rounding; on an AVX-512 host the
two differed by up to 2.2e-15 relative in 18 of 256 entries), and the backend rewriting
only the gathered functions without an epilogue."""
import numpy as np
import pytest

from helpers import rendered_jax_module
from symdyn.codegen.backends.jax import JaxBackend
from symdyn.codegen.backends.jax_materialisation import materialised, with_barriers

#: a: 4 operations on inputs only; b = a a + a: 2 + 4 = 6 operations, used 3 times
#: (d, e and an output), saving 6 (3 - 1) = 12; c: inputs only; d, e: used once.
PROGRAM = [("a", "q[0]*q[1] + q[2]*q[3] - q[4]"), ("b", "a*a + a"), ("c", "2*q[0]"),
           ("d", "b + c"), ("e", "b - c")]
OUTPUTS = ["d", "e*b", "c", "d"]


def test_the_temporary_whose_reuse_saves_enough_is_chosen():
    assert materialised(PROGRAM, OUTPUTS, least=12) == {"b"}
    assert materialised(PROGRAM, OUTPUTS, least=13) == set()
    # a repeated output is one array: d is still used once
    assert "d" not in materialised(PROGRAM, OUTPUTS, least=0)


def test_the_barrier_comes_before_the_first_use_and_last_at_the_end():
    rewritten = with_barriers(PROGRAM, {"b", "e"})
    names = [name for name, _ in rewritten]
    assert names == ["a", "b", "c", "b,", "d", "e", "e,"]
    assert dict(rewritten)["b,"] == "_barrier((b,))"


def _run(program, outputs, barrier, q):
    scope = {"q": q, "_barrier": barrier}
    for name, code in program:
        exec(f"{name} = {code}", scope)
    return [eval(code, scope) for code in outputs]


def test_values_are_unchanged_under_vmap():
    jax = pytest.importorskip("jax")
    module = rendered_jax_module("scara")
    rewritten = with_barriers(PROGRAM, materialised(PROGRAM, OUTPUTS, least=0))
    assert len(rewritten) > len(PROGRAM)
    q = np.random.default_rng(3).uniform(-2, 2, (64, 5))
    plain = jax.vmap(lambda x: module.jnp.stack(_run(PROGRAM, OUTPUTS, module._barrier, x)))
    barriers = jax.vmap(lambda x: module.jnp.stack(_run(rewritten, OUTPUTS, module._barrier, x)))
    expected = np.asarray(module.jit(plain)(q))
    np.testing.assert_allclose(np.asarray(module.jit(barriers)(q)), expected, rtol=1e-13,
                               atol=1e-13 * np.abs(expected).max())


#: h: 1 + 41 operations (g inlined), used by four outputs and k: a saving of 42 * 4
#: >= MATERIALISE_LEAST; g (read only by h) is not chosen.
HEAVY = [("g", "q[0] + q[1]"),
         ("h", " + ".join(f"g*q[{k % 5}]" for k in range(21))), ("k", "h*h")]
HEAVY_OUTPUTS = ["h + 1", "k", "h - q[0]", "2*h"]


def _context(**fields):
    context = {"parts": [], "size": 4, "sizes": [5], "epilogue": None,
               "temporaries": HEAVY, "outputs": HEAVY_OUTPUTS}
    context.update(fields)
    return context


def test_only_gathered_functions_without_an_epilogue_are_rewritten():
    backend = JaxBackend()
    assert backend.refine_program(_context()) == {}                      # a vector: _stack
    assert backend.refine_program(_context(size=25, epilogue="cholesky_solve")) == {}
    rewritten = HEAVY[:2] + [("h,", "_barrier((h,))")] + HEAVY[2:]
    assert backend.refine_program(_context(size=25)) == {"temporaries": rewritten}
    assert backend.refine_program(_context(parts=[{"name": "x"}])) == {"temporaries": rewritten}
