"""The jax backend: pure jax.numpy functions from the same programs as the C code; jit,
vmap, grad and jacfwd compose with them, and JAX's derivatives agree with the emitted
dtau and dfd."""
import sys

import numpy as np
import pytest

import symdyn
from helpers import derived, framework_modules, uniform_states
from symdyn.checks.backends import backend_checks

jax = pytest.importorskip("jax")


emitted = framework_modules("jax")
states = uniform_states


def load(emitted, name, backend="jax"):
    return symdyn.runtime.load(emitted / name, backend=backend)


PLANAR_PARAMETERS = np.array([0.1, 0.2, 9.81, 1.0, 0.8, 0.5, 0.4, 1.5, 1.2])


def test_functions_agree_with_the_model(emitted):
    dynamics = load(emitted, "scara")
    assert dynamics.backend == "jax"
    failed = [str(c) for c in backend_checks(derived("scara"), dynamics, count=4, seed=3)
              if not c.passed]
    assert not failed, failed


def test_float64_and_jit_vmap_compose(emitted):
    dynamics, reference = load(emitted, "scara"), load(emitted, "scara", "c")
    tau = dynamics.jax_function("tau")
    q, dq, ddq = states(3, 6, 1)
    single = jax.jit(tau)(q[0], dq[0], ddq[0])
    assert single.dtype == np.float64 and single.shape == (3,)
    batch = jax.jit(jax.vmap(tau))(q, dq, ddq)
    np.testing.assert_allclose(np.asarray(batch), reference.tau(q, dq, ddq), rtol=1e-13,
                               atol=1e-12)
    np.testing.assert_allclose(np.asarray(single), reference.tau(q[0], dq[0], ddq[0]),
                               rtol=1e-13, atol=1e-12)


def test_jax_derivatives_agree_with_the_emitted_dtau_and_dfd(emitted):
    dynamics, reference = load(emitted, "scara"), load(emitted, "scara", "c")
    tau, fd = dynamics.jax_function("tau"), dynamics.jax_function("fd")
    by_jax_tau = jax.jit(jax.jacfwd(tau, argnums=(0, 1, 2)))
    by_jax_fd = jax.jit(jax.jacrev(fd, argnums=(0, 1, 2)))
    for q, dq, ddq in zip(*states(3, 3, 2)):
        dtau_dq, dtau_dv = reference.dtau(q, dq, ddq)
        jq, jv, ja = (np.asarray(x) for x in by_jax_tau(q, dq, ddq))
        np.testing.assert_allclose(jq, dtau_dq, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(jv, dtau_dv, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(ja, reference.M(q), rtol=1e-12, atol=1e-12)
        torque = reference.tau(q, dq, ddq)
        analytic = reference.dfd(q, dq, torque)
        for ours, theirs in zip(by_jax_fd(q, dq, torque), analytic):
            np.testing.assert_allclose(np.asarray(ours), theirs, rtol=1e-10, atol=1e-10)
        for ours, theirs in zip(dynamics.dfd(q, dq, torque), analytic):
            np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-12)


def test_grad_of_a_scalar_and_free_parameters(emitted):
    planar, reference = load(emitted, "planar2r"), load(emitted, "planar2r", "c")
    V = planar.jax_function("V")
    q = np.array([0.3, -0.7])
    gradient = jax.grad(lambda x, p: V(x, p)[0])(q, PLANAR_PARAMETERS)
    np.testing.assert_allclose(np.asarray(gradient), reference.g(q, params=PLANAR_PARAMETERS),
                               rtol=1e-12, atol=1e-12)
    q, dq, ddq = states(2, 5, 3)
    np.testing.assert_allclose(planar.fd(q, dq, ddq, params=PLANAR_PARAMETERS),
                               reference.fd(q, dq, ddq, params=PLANAR_PARAMETERS),
                               rtol=1e-12, atol=1e-12)


def test_quadrotor_jacobians_and_clamped_rotors(emitted):
    dynamics, reference = load(emitted, "crazyflie_x"), load(emitted, "crazyflie_x", "c")
    generator = np.random.default_rng(4)
    x, u = generator.uniform(-0.5, 0.5, 12), generator.uniform(1500, 2500, 4)
    A, B = reference.linearize(x, u)
    by_jax = jax.jacfwd(dynamics.jax_function("f"), argnums=(0, 1))(x, u)
    np.testing.assert_allclose(np.asarray(by_jax[0]), A, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(np.asarray(by_jax[1]), B, rtol=1e-10, atol=1e-10)
    for wrench in ([0.3, 0.05, 0.0, 0.0], [-0.1, 0.0, 0.0, 0.0]):
        ours, clamped = dynamics.rotor_speeds(np.array(wrench))
        theirs, expected = reference.rotor_speeds(np.array(wrench))
        np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-9)
        assert clamped == expected


def test_a_missing_jax_is_one_clear_error(emitted, monkeypatch):
    monkeypatch.setitem(sys.modules, "jax", None)
    with pytest.raises(symdyn.SymdynError, match=r"pip install 'symdyn\[jax\]'"):
        symdyn.runtime.load(emitted / "scara", backend="jax")


def test_the_module_jit_agrees_with_jax_jit_and_keeps_other_options(emitted):
    """The module's jit (jax.jit with its COMPILER_OPTIONS, XLA:CPU's classic fusion
    emitters) computes what jax.jit does; options of the caller's own pass through."""
    from symdyn.runtime.numba_module import import_module_file
    module = import_module_file(emitted / "scara" / "scara_jax.py")
    reference = load(emitted, "scara", "c")
    q, dq, ddq = states(3, 5, 8)
    torque = reference.tau(q, dq, ddq)
    batch = module.jit(jax.vmap(module.FUNCTIONS["fd"]))(q, dq, torque)
    np.testing.assert_allclose(np.asarray(batch), reference.fd(q, dq, torque), rtol=1e-12,
                               atol=1e-12)
    np.testing.assert_allclose(np.asarray(batch), np.asarray(jax.jit(jax.vmap(
        module.FUNCTIONS["fd"]))(q, dq, torque)), rtol=1e-12, atol=1e-12)
    static = module.jit(lambda x, power: x ** power, static_argnums=1)
    assert float(static(3.0, 2)) == 9.0


def test_the_module_jit_keeps_the_options_this_jaxlib_knows(emitted, monkeypatch):
    """An XLA option this jaxlib does not know is left out of the module's jit, and the
    ones it knows are kept (before, one unknown option dropped them all)."""
    from symdyn.runtime.numba_module import import_module_file
    module = import_module_file(emitted / "scara" / "scara_jax.py")
    known = dict(module.COMPILER_OPTIONS)
    monkeypatch.setattr(module, "COMPILER_OPTIONS",
                        {**known, "xla_no_such_option_of_symdyn": 1})
    monkeypatch.setattr(module, "_ACCEPTED_OPTIONS", [])
    assert float(module.jit(lambda x: 2.0 * x)(3.0)) == 6.0
    accepted, = module._ACCEPTED_OPTIONS
    assert "xla_no_such_option_of_symdyn" not in accepted
    assert accepted.items() <= known.items()
    # every jaxlib this project supports knows the classic-emitter option
    assert accepted["xla_cpu_use_fusion_emitters"] is False


def test_the_c_backed_jax_functions_agree_and_differentiate(emitted):
    """c_jax_function (opt-in: pure_callback into the C module, custom_jvp from the emitted
    dtau/dfd): jit and vmap give the C module's values; jacfwd, jacrev and a vmapped grad
    give what JAX's AD of the pure jax.numpy functions gives; a module loaded for another
    backend, and a robot with free parameters, are one clear error."""
    from symdyn.runtime.frameworks import c_jax_function
    dynamics, reference = load(emitted, "scara"), load(emitted, "scara", "c")
    q, dq, ddq = states(3, 4, 9)
    torque = reference.tau(q, dq, ddq)
    for name, inputs in (("tau", (q, dq, ddq)), ("fd", (q, dq, torque)), ("M", (q,))):
        ours, pure = c_jax_function(reference, name), dynamics.jax_function(name)
        np.testing.assert_allclose(np.asarray(jax.jit(jax.vmap(ours))(*inputs)),
                                   reference.call(name, *inputs), rtol=1e-14, atol=1e-14)
        one = [x[0] for x in inputs]
        np.testing.assert_allclose(np.asarray(jax.jit(ours)(*one)), reference.call(name, *one),
                                   rtol=1e-14, atol=1e-14)
        if name == "M":
            continue
        for jacobian in (jax.jacfwd, jax.jacrev):
            for by_c, by_jax in zip(jax.jit(jacobian(ours, argnums=(0, 1, 2)))(*one),
                                    jacobian(pure, argnums=(0, 1, 2))(*one)):
                np.testing.assert_allclose(np.asarray(by_c), np.asarray(by_jax), rtol=1e-10,
                                           atol=1e-10)
        def square(f):
            return jax.vmap(jax.grad(lambda *x: jax.numpy.sum(f(*x) ** 2), argnums=(0, 1, 2)))
        for by_c, by_jax in zip(square(ours)(*inputs), square(pure)(*inputs)):
            np.testing.assert_allclose(np.asarray(by_c), np.asarray(by_jax), rtol=1e-10,
                                       atol=1e-10)
    with pytest.raises(symdyn.SymdynError, match="backend='c'"):
        c_jax_function(dynamics, "tau")
    with pytest.raises(symdyn.SymdynError, match="free parameters"):
        c_jax_function(load(emitted, "planar2r", "c"), "tau")
    with pytest.raises(symdyn.SymdynError, match="no generated function 'nothing'"):
        c_jax_function(reference, "nothing")
