"""The casadi backend's two targets: ``casadi_function(name, target="c")`` (built for
generate() and a C compiler: sin and cos by polynomials, squares as products; fd and dfd
solve by LDLᵀ on both targets)
checked against the C module, CasADi's AD of it against the analytic dfd and the
default target's Hessian, its polynomial against libm over the reduction's range, and the C
that generate() writes for it compiled and run."""
import shutil
import subprocess

import numpy as np
import pytest

import symdyn
from helpers import framework_modules, uniform_states
from symdyn.runtime.numba_module import import_module_file

casadi = pytest.importorskip("casadi")

emitted = framework_modules("casadi")

#: The libm calls, and CasADi's helpers of a square and a minimum, that C written for target "c"
#: has none of.
CALLS = ("sin(", "cos(", "sqrt(", "casadi_sq(", "pow(", "fmin(")


def load(emitted, name, backend="casadi"):
    return symdyn.runtime.load(emitted / name, backend=backend)


def parameters(dynamics):
    return ([] if not dynamics.param_names
            else [np.random.default_rng(5).uniform(0.5, 1.5, len(dynamics.param_names))])


@pytest.mark.parametrize("name", ["scara", "planar2r"])
def test_the_c_target_agrees_with_the_c_module_and_has_no_calls(emitted, name):
    dynamics, reference = load(emitted, name), load(emitted, name, "c")
    params = parameters(dynamics)
    calls = {casadi.OP_SIN, casadi.OP_COS, casadi.OP_SQ, casadi.OP_SQRT}
    for q, dq, a in zip(*uniform_states(dynamics.n, 4, 11)):
        for function in ("M", "g", "tau", "fd", "dfd"):
            built = dynamics.casadi_function(function, target="c")
            operations = {built.instruction_id(k) for k in range(built.n_instructions())}
            assert not operations & calls, function
            inputs = {"M": [q], "g": [q], "tau": [q, dq, a]}.get(function, [q, dq, a])
            ours = np.concatenate([np.array(part).reshape(-1)
                                   for part in built.call([*inputs, *params])])
            theirs = reference.call(function, *inputs, params=params[0] if params else None)
            theirs = np.concatenate([np.asarray(part).reshape(-1) for part in (
                theirs if isinstance(theirs, tuple) else (theirs,))])
            np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", ["scara", "planar2r"])
def test_ad_through_the_c_target_agrees_with_dfd_and_the_vm_hessian(emitted, name):
    dynamics = load(emitted, name)
    n, params = dynamics.n, parameters(dynamics)
    x = casadi.SX.sym("x", 3 * n)
    extra = [casadi.SX.sym("p", len(p)) for p in params]
    built = {target: dynamics.casadi_function("fd", target=target) for target in ("vm", "c")}
    values = {target: fd(x[:n], x[n:2 * n], x[2 * n:], *extra) for target, fd in built.items()}
    jacobian = casadi.Function("J", [x, *extra], [casadi.jacobian(values["c"], x)])
    weights = np.arange(1.0, n + 1.0)
    hessians = {target: casadi.Function("H", [x, *extra], [casadi.hessian(
        casadi.dot(weights, value), x)[0]]) for target, value in values.items()}
    dfd = dynamics.casadi_function("dfd")
    for q, dq, tau in zip(*uniform_states(n, 4, 7)):
        point = np.concatenate([q, dq, tau])
        by_ad = np.array(jacobian(point, *params))
        analytic = np.hstack([np.array(part) for part in dfd.call([q, dq, tau, *params])[1:]])
        assert np.abs(analytic - by_ad).max() <= 1e-10 * max(1.0, np.abs(by_ad).max())
        second = [np.array(hessians[target](point, *params)) for target in ("vm", "c")]
        assert np.abs(second[0] - second[1]).max() <= 1e-9 * max(1.0, np.abs(second[0]).max())


def test_the_polynomial_is_libm_to_an_ulp_and_nan_beyond_its_range(emitted):
    module = import_module_file(emitted / "scara" / "scara_casadi.py")
    x = casadi.SX.sym("x")
    pair = casadi.Function("sincos", [x], list(module._sincos_polynomial(x)))
    limit = module._TRIG_LIMIT
    quadrants = np.arange(-4, 5) * (np.pi / 2)
    angles = np.concatenate([
        np.linspace(-limit, limit, 200_001),
        np.random.default_rng(3).uniform(-8.0, 8.0, 50_000),
        quadrants, np.nextafter(quadrants, np.inf), np.nextafter(quadrants, -np.inf),
        [0.0, -0.0, 5e-324, 1e-300, np.pi / 4, -np.pi / 4, limit, -limit]])
    sines, cosines = (np.array(value).ravel() for value in pair.map(angles.size)(angles))
    assert np.abs(sines - np.sin(angles)).max() <= 2.3e-16
    assert np.abs(cosines - np.cos(angles)).max() <= 2.3e-16
    outside = np.array([np.nextafter(limit, np.inf), -2 * limit, 1e300, np.inf, -np.inf, np.nan])
    sines, cosines = (np.array(value).ravel() for value in pair.map(outside.size)(outside))
    assert np.isnan(sines).all() and np.isnan(cosines).all()


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_generated_c_of_the_c_target_calls_nothing_and_agrees(emitted, tmp_path):
    dynamics, reference = load(emitted, "scara"), load(emitted, "scara", "c")
    function = dynamics.casadi_function("fd", target="c")
    source = tmp_path / "scara_fd_c.c"
    function.generate(source.name)
    shutil.move(source.name, source)
    body = source.read_text().split("static int casadi_f0", 1)[1]
    assert not [call for call in CALLS if call in body]
    library = tmp_path / "scara_fd_c.so"
    subprocess.run(["gcc", "-std=c99", "-O1", "-fPIC", "-shared", str(source), "-o",
                    str(library), "-lm"], check=True, capture_output=True, timeout=300)
    compiled = casadi.external("fd", str(library))
    for q, dq, tau in zip(*uniform_states(dynamics.n, 3, 9)):
        np.testing.assert_allclose(np.array(compiled(q, dq, tau)).ravel(),
                                   reference.fd(q, dq, tau), rtol=1e-12, atol=1e-12)


def test_an_unknown_target_is_one_clear_error(emitted):
    with pytest.raises(symdyn.SymdynError, match="casadi target 'gpu'.*vm, c"):
        load(emitted, "scara").casadi_function("fd", target="gpu")


@pytest.mark.parametrize("target", ["vm", "c"])
def test_ldlt_gives_nan_where_the_mass_matrix_is_not_positive_definite(emitted, target):
    """The library's LDLᵀ (both targets): a non-positive pivot makes ddq_0 and (M⁻¹)_00 in
    dfd NaN (what the runtime checks: a NaN entry), as the other backends' Cholesky
    reports it; a positive definite M gives finite values at the same state."""
    planar = load(emitted, "planar2r")
    indefinite = np.array([-5.0, -5.0, 9.81, 1.0, 0.8, 0.5, 0.4, 1.5, 1.2])
    definite = np.array([0.1, 0.2, 9.81, 1.0, 0.8, 0.5, 0.4, 1.5, 1.2])
    state = ([0.1, 0.2], [0.3, -0.4], [0.5, 0.6])
    fd = planar.casadi_function("fd", target=target)
    dfd = planar.casadi_function("dfd", target=target)
    assert np.isnan(np.array(fd(*state, indefinite))[0, 0])
    parts = [np.array(part) for part in dfd.call([*state, indefinite])]
    assert np.isnan(parts[0][0, 0]) and np.isnan(parts[-1][0, 0])
    assert np.isfinite(np.array(fd(*state, definite))).all()
    assert all(np.isfinite(np.array(part)).all() for part in dfd.call([*state, definite]))


def test_a_square_for_the_c_target_is_a_product_of_twins_and_exact(emitted):
    """_square: x (an operation on an operation) times its twin, which CasADi does not fold
    into casadi_sq; (x/2)(2x) for a symbol; both x² to the bit."""
    module = import_module_file(emitted / "scara" / "scara_casadi.py")
    a, b, c = (casadi.SX.sym(name) for name in "abc")
    composite = casadi.sin(a * b) - c
    for x, twinned in ((composite, True), (a, False)):
        square = module._square(x)
        assert square.is_op(casadi.OP_MUL) and not square.is_op(casadi.OP_SQ)
        assert (square.dep(0).is_op(casadi.OP_SUB) and square.dep(1).is_op(casadi.OP_SUB)
                and not casadi.is_equal(square.dep(0), square.dep(1), 0)) == twinned
        evaluate = casadi.Function("f", [a, b, c], [square, casadi.power(x, 2)])
        values = np.random.default_rng(4).uniform(-3, 3, (3, 1000))
        ours, exact = (np.array(value).ravel() for value in evaluate.map(1000)(*values))
        np.testing.assert_array_equal(ours, exact)
