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


#: Values where floating point and real numbers part (CasADi's build-time rules hold in
#: the latter: x - x = 0, x / x = 1).
SPECIALS = (np.inf, -np.inf, np.nan, 0.0, -0.0, 1e300, -1e300)


def same_values_but_zero_sign(ours, theirs):
    """Whether two float arrays agree entry by entry, NaN with NaN, zeros of either sign
    with zeros."""
    return np.array_equal(np.asarray(ours, float).ravel(), np.asarray(theirs, float).ravel(),
                          equal_nan=True)


def values(function, arguments):
    return np.concatenate([np.array(part).ravel() for part in function.call(arguments)])


@pytest.mark.parametrize("name", ["scara", "planar2r"])
def test_the_vm_rebuild_is_the_function_to_the_bit_at_inf_nan_and_zeros(emitted, name,
                                                                      monkeypatch):
    """for_target(f, "vm") (signs carried, one node per structure) against f as the
    program builds it (for_target the identity), for every function of the module: each
    input entry set in turn to each of SPECIALS, the rest uniform; only the sign of a zero
    may differ."""
    module = import_module_file(emitted / name / f"{name}_casadi.py")
    rebuild = module.for_target
    generator = np.random.default_rng(8)
    for function_name, builder in module.FUNCTIONS.items():
        rebuilt = builder()
        monkeypatch.setattr(module, "for_target", lambda function, target: function)
        original = builder()
        monkeypatch.setattr(module, "for_target", rebuild)
        sizes = [original.nnz_in(i) for i in range(original.n_in())]
        for index in range(sum(sizes)):
            for special in SPECIALS:
                flat = generator.uniform(-2.0, 2.0, sum(sizes))
                flat[index] = special
                arguments = np.split(flat, np.cumsum(sizes)[:-1])
                assert same_values_but_zero_sign(values(rebuilt, arguments),
                                               values(original, arguments)), (
                    function_name, index, special)


@pytest.mark.parametrize("target", ["vm", "c"])
def test_a_rebuild_does_not_fold_what_carried_signs_make_equal(emitted, target):
    """0.3 y + (-0.3) y, (-0.3 y) / (0.3 y) and 0.3 e^y - (-0.3)(-e^y) (two nodes e^y):
    carried, the signs make the two operands one product, which CasADi would fold to 0
    and -1; the rebuild keeps the Function's NaN at y = inf, NaN (and 0 for the
    quotient)."""
    module = import_module_file(emitted / "scara" / "scara_casadi.py")
    y = casadi.SX.sym("y")
    for expression in (0.3 * y + (-0.3) * y, ((-0.3) * y) / (0.3 * y),
                       casadi.exp(y) * 0.3 - (-0.3) * (-casadi.exp(y))):
        original = casadi.Function("f", [y], [expression])
        rebuilt = module.for_target(original, target)
        for value in (*SPECIALS, 1.5):
            assert same_values_but_zero_sign(rebuilt(value), original(value)), (expression, value)


def test_a_function_that_calls_a_function_is_kept_for_vm_and_refused_for_c(emitted):
    module = import_module_file(emitted / "scara" / "scara_casadi.py")
    x, y = casadi.SX.sym("x", 2), casadi.SX.sym("y", 2)
    inner = casadi.Function("inner", [x], [casadi.sin(x[0]) * x[1], x[0] - 3.0],
                            {"never_inline": True})
    first, second = inner(y)
    caller = casadi.Function("caller", [y], [first + 2 * second])
    assert casadi.OP_CALL in {caller.instruction_id(k) for k in range(caller.n_instructions())}
    assert module.for_target(caller, "vm") is caller
    with pytest.raises(ValueError, match=r"caller: instruction \d+ calls a Function"):
        module.for_target(caller, "c")


@pytest.mark.parametrize("target", ["vm", "c"])
def test_the_ldlt_guard_survives_a_nan_pivot_after_a_non_positive_one(emitted, target):
    """M = [[a,0,0],[0,b,c],[0,c,d]] (and with a fourth joint of constant pivot 1, which
    the guard leaves out) at a = b = 1, c = d = 0: the reversed factor's first pivot d is
    0, the next b - c²/d NaN (0 · inf), and ddq_0 must be NaN (the runtime's check), as
    fmin(0, NaN) = 0 keeps the guard; at a definite M the solve is numpy's.  And fmin as
    target "c" writes it: fmin's value where an operand is NaN."""
    module = import_module_file(emitted / "scara" / "scara_casadi.py")
    a, b, c, d, t = (casadi.SX.sym(name) for name in "abcdt")
    zero = casadi.SX(0)
    for lower, n in (([a, zero, b, zero, c, d], 3),
                     ([a, zero, b, zero, c, d, zero, zero, zero, casadi.SX(1.0)], 4)):
        solve = module.for_target(casadi.Function("fd", [a, b, c, d, t], [casadi.vertcat(
            *module._ldlt_solve(module._ldlt(lower, n), [t] * n, n))]), target)
        assert np.isnan(np.array(solve(1.0, 1.0, 0.0, 0.0, 1.0)).ravel()[0])
        mass = np.eye(n)
        mass[:3, :3] = [[2.0, 0.0, 0.0], [0.0, 1.0, 0.5], [0.0, 0.5, 1.0]]
        np.testing.assert_allclose(np.array(solve(2.0, 1.0, 0.5, 1.0, 1.0)).ravel(),
                                   np.linalg.solve(mass, np.ones(n)), rtol=1e-14, atol=1e-14)
    x, y = casadi.SX.sym("x"), casadi.SX.sym("y")
    least = module.for_target(casadi.Function("least", [x, y], [casadi.fmin(x, y)]), target)
    for pair in ((np.nan, 1.0), (1.0, np.nan), (-1.0, 2.0), (2.0, -1.0), (np.nan, np.nan)):
        assert same_values_but_zero_sign(least(*pair), np.fmin(*pair)), pair
