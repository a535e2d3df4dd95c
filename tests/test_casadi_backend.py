"""The casadi backend: casadi.Functions from the same programs as the C code, checked
against the model, the C module, CasADi's own AD, and C written by ``generate()``."""
import shutil
import subprocess
import sys

import numpy as np
import pytest

import symdyn
from helpers import derived, framework_modules, uniform_states
from symdyn.checks.backends import backend_checks

casadi = pytest.importorskip("casadi")


def assert_passed(checks):
    failed = [str(check) for check in checks if not check.passed]
    assert not failed, failed


emitted = framework_modules("casadi")
states = uniform_states


def load(emitted, name, backend="casadi"):
    return symdyn.runtime.load(emitted / name, backend=backend)


@pytest.mark.parametrize("name", ["scara", "planar2r"])
def test_functions_agree_with_the_model(emitted, name):
    dynamics = load(emitted, name)
    assert dynamics.backend == "casadi"
    assert_passed(backend_checks(derived(name), dynamics, count=4, seed=3))


def test_inputs_and_outputs_are_named_and_free_parameters_are_an_input(emitted):
    scara = load(emitted, "scara")
    fd = scara.casadi_function("fd")
    assert fd.name_in() == ["q", "dq", "tau"] and fd.name_out() == ["fd"]
    parts = [part["name"] for part in symdyn.runtime.manifest.read_manifest(
        emitted / "scara")["functions"]["dfd"]["outputs"]]
    assert scara.casadi_function("dfd").name_out() == parts
    planar = load(emitted, "planar2r")
    assert planar.casadi_function("tau").name_in() == ["q", "dq", "ddq", "params"]
    assert planar.casadi_function("tau").size1_in("params") == len(planar.param_names)


def test_functions_take_sx_mx_and_dm(emitted):
    fd = load(emitted, "scara").casadi_function("fd")
    reference = load(emitted, "scara", "c")
    q, dq, tau = (row[0] for row in states(3, 1, 1))
    symbolic = casadi.MX.sym("x", 9)
    through_mx = casadi.Function("mx", [symbolic], [fd(symbolic[:3], symbolic[3:6],
                                                       symbolic[6:])])
    symbolic = casadi.SX.sym("x", 9)
    through_sx = casadi.Function("sx", [symbolic], [fd(symbolic[:3], symbolic[3:6],
                                                       symbolic[6:])])
    x = np.concatenate([q, dq, tau])
    expected = reference.fd(q, dq, tau)
    for function in (through_mx, through_sx):
        np.testing.assert_allclose(np.array(function(x)).ravel(), expected, rtol=1e-13,
                                   atol=1e-13)
    by_name = fd(q=q, dq=dq, tau=tau)["fd"]
    np.testing.assert_allclose(np.array(by_name).ravel(), expected, rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("name", ["scara", "planar2r"])
def test_casadi_ad_of_fd_agrees_with_the_analytic_dfd(emitted, name):
    dynamics = load(emitted, name)
    n = dynamics.n
    fd, dfd = dynamics.casadi_function("fd"), dynamics.casadi_function("dfd")
    params = ([] if not dynamics.param_names
              else [np.random.default_rng(5).uniform(0.5, 1.5, len(dynamics.param_names))])
    x = casadi.SX.sym("x", 3 * n)
    extra = [casadi.SX.sym("p", len(p)) for p in params]
    jacobian = casadi.Function("J", [x, *extra], [casadi.jacobian(
        fd(x[:n], x[n:2 * n], x[2 * n:], *extra), x)])
    for q, dq, tau in zip(*states(n, 5, 7)):
        by_ad = np.array(jacobian(np.concatenate([q, dq, tau]), *params))
        analytic = [np.array(part) for part in dfd.call([q, dq, tau, *params])]
        np.testing.assert_allclose(np.array(analytic[0]).ravel(),
                                   np.array(fd.call([q, dq, tau, *params])[0]).ravel(),
                                   rtol=1e-13, atol=1e-13)
        scale = max(1.0, np.abs(by_ad).max())
        assert np.abs(np.hstack(analytic[1:]) - by_ad).max() <= 1e-10 * scale


def test_free_parameters_are_differentiable_inputs(emitted):
    planar = load(emitted, "planar2r")
    reference = load(emitted, "planar2r", "c")
    g = planar.casadi_function("g")
    params = casadi.SX.sym("p", len(planar.param_names))
    q = np.array([0.3, -0.7])
    sensitivity = casadi.Function("s", [params], [casadi.jacobian(g(q, params), params)])
    values = np.array([0.1, 0.2, 9.81, 1.0, 0.8, 0.5, 0.4, 1.5, 1.2])
    step = 1e-6
    for index in range(len(values)):
        up, down = values.copy(), values.copy()
        up[index] += step
        down[index] -= step
        central = (reference.g(q, params=up) - reference.g(q, params=down)) / (2 * step)
        np.testing.assert_allclose(np.array(sensitivity(values))[:, index], central,
                                   rtol=1e-6, atol=1e-8)


def test_batches_map_over_states(emitted):
    dynamics, reference = load(emitted, "scara"), load(emitted, "scara", "c")
    q, dq, tau = states(3, 7, 2)
    np.testing.assert_allclose(dynamics.fd(q, dq, tau), reference.fd(q, dq, tau),
                               rtol=1e-12, atol=1e-12)
    for ours, theirs in zip(dynamics.dfd(q, dq, tau), reference.dfd(q, dq, tau)):
        np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(dynamics.M(q, threads=2), reference.M(q), rtol=1e-13,
                               atol=1e-13)


def test_a_mass_matrix_that_is_not_positive_definite_is_an_error(emitted):
    planar = load(emitted, "planar2r")
    values = np.array([-5.0, -5.0, 9.81, 1.0, 0.8, 0.5, 0.4, 1.5, 1.2])
    with pytest.raises(symdyn.SymdynError, match="positive definite"):
        planar.fd([0.1, 0.2], [0.0, 0.0], [0.0, 0.0], params=values)


def test_quadrotor_functions_and_clamped_rotors(emitted):
    dynamics, reference = load(emitted, "crazyflie_x"), load(emitted, "crazyflie_x", "c")
    generator = np.random.default_rng(4)
    x, u = generator.uniform(-0.5, 0.5, 12), generator.uniform(1500, 2500, 4)
    np.testing.assert_allclose(dynamics.f(x, u), reference.f(x, u), rtol=1e-12, atol=1e-12)
    f = dynamics.casadi_function("f")
    state, speeds = casadi.SX.sym("x", 12), casadi.SX.sym("u", 4)
    jacobian = casadi.Function("J", [state, speeds], [casadi.jacobian(f(state, speeds),
                                                                      casadi.vertcat(state, speeds))])
    A, B = dynamics.linearize(x, u)
    by_ad = np.array(jacobian(x, u))
    np.testing.assert_allclose(np.hstack([A, B]), by_ad, rtol=1e-10, atol=1e-10)
    for wrench in ([0.3, 0.0, 0.0, 0.0], [0.3, 0.05, 0.0, 0.0], [-0.1, 0.0, 0.0, 0.0]):
        ours, clamped = dynamics.rotor_speeds(np.array(wrench))
        theirs, expected = reference.rotor_speeds(np.array(wrench))
        np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-9)
        assert clamped == expected
    np.testing.assert_allclose(dynamics.hover(), reference.hover(), rtol=1e-13)


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_generated_c_compiles_and_agrees(emitted, tmp_path):
    """What an acados user does: Function.generate(), compile, load the library."""
    dynamics, reference = load(emitted, "scara"), load(emitted, "scara", "c")
    for name in ("fd", "dfd"):
        function = dynamics.casadi_function(name)
        source = tmp_path / f"scara_{name}.c"
        function.generate(source.name, {"with_header": True})
        shutil.move(source.name, source)
        shutil.move(f"scara_{name}.h", tmp_path / f"scara_{name}.h")
        library = tmp_path / f"scara_{name}.so"
        subprocess.run(["gcc", "-std=c99", "-O1", "-fPIC", "-shared", "-Wall", "-Werror",
                        "-Wno-unused-variable", str(source), "-o", str(library), "-lm"],
                       check=True, capture_output=True, timeout=300)
        compiled = casadi.external(name, str(library))
        q, dq, tau = (row[0] for row in states(3, 1, 9))
        results = np.concatenate([np.array(r).reshape(-1) for r in compiled.call([q, dq, tau])])
        np.testing.assert_allclose(results, reference.call(name, q, dq, tau).reshape(-1),
                                   rtol=1e-12, atol=1e-12)


def test_emitting_casadi_imports_neither_framework(tmp_path):
    script = ("import sys, symdyn;"
              "symdyn.emit(symdyn.derive(symdyn.load_robot('planar2r')), ('casadi', 'jax'), "
              f"{str(tmp_path)!r});"
              "import symdyn.runtime;"
              "print('casadi' in sys.modules, 'jax' in sys.modules)")
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                            timeout=300, check=True)
    assert result.stdout.split() == ["False", "False"]
    assert sorted(p.name for p in (tmp_path / "planar2r").iterdir()) == [
        "manifest.json", "planar2r_casadi.py", "planar2r_jax.py"]


def test_all_keeps_meaning_c_and_numba_and_keeps_casadi_files(tmp_path):
    eom = derived("scara")
    symdyn.emit(eom, "all", tmp_path)
    assert sorted(p.name for p in (tmp_path / "scara").iterdir()) == [
        "manifest.json", "scara_core.c", "scara_core_blocked.c", "scara_derivatives.c",
        "scara_derivatives_blocked.c", "scara_dynamics.c", "scara_dynamics.h",
        "scara_numba.py", "scara_support.h"]
    symdyn.emit(eom, "casadi", tmp_path)
    symdyn.emit(eom, "all", tmp_path)
    assert (tmp_path / "scara" / "scara_casadi.py").is_file()
    load(tmp_path, "scara")           # its sha256 is in the manifest


def test_a_missing_casadi_is_one_clear_error(emitted, monkeypatch):
    monkeypatch.setitem(sys.modules, "casadi", None)
    with pytest.raises(symdyn.SymdynError, match=r"pip install 'symdyn\[casadi\]'"):
        symdyn.runtime.load(emitted / "scara", backend="casadi")


def test_native_functions_belong_to_their_backend(emitted):
    with pytest.raises(symdyn.SymdynError, match="backend='casadi'"):
        load(emitted, "scara", "c").casadi_function("fd")
    with pytest.raises(symdyn.SymdynError, match="no generated function"):
        load(emitted, "scara").casadi_function("nothing")


def test_the_command_line_emits_casadi_and_refuses_unknown_targets(tmp_path):
    from click.testing import CliRunner
    from symdyn.cli import main
    result = CliRunner().invoke(main, ["emit", "planar2r", "--target", "casadi", "-o",
                                       str(tmp_path)])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "planar2r" / "planar2r_casadi.py").is_file()
    assert not (tmp_path / "planar2r" / "planar2r_dynamics.c").exists()
    assert load(tmp_path, "planar2r").casadi_function("M").name_in() == ["q", "params"]
    result = CliRunner().invoke(main, ["emit", "planar2r", "--target", "fortran", "-o",
                                       str(tmp_path)])
    assert result.exit_code == 2
