"""Base parameters against independent routes: the rank of a regressor built from the
numeric RNEA alone, Y_b beta_b = tau, Khalil's regrouping rules as the Newton–Euler
program applies them (symdyn.programs.body_frames), the published count for the Puma 560,
and the emitted base regressor (C and numba) against the program."""
from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
import sympy

from helpers import BUNDLED_MANIPULATORS, random, robot
from symdyn.codegen.base_regressor import emit_base_regressor
from symdyn.model.standard_parameters import StandardParameters
from symdyn.numeric.rnea import rnea
from symdyn.programs.base_parameters import base_parameters
from symdyn.programs.body_frames import BodyFrames
from symdyn.symbolic.conventions import joint_symbols


def numeric(name):
    """The bundled robot with numbers for its free parameters (planar2r's l1, m1 ...)."""
    model = robot(name)
    rng = np.random.default_rng(5)
    return model.substitute({p: float(rng.uniform(0.3, 1.2)) for p in model.parameters})


def states(n, count, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(-2, 2, (3, count, n))


def rnea_regressor(model, standard, q, dq, ddq):
    """Y (N, n, P) from the numeric RNEA alone: tau is linear in beta, so column j is
    tau(beta_0 + e_j) - tau(beta_0) for a beta_0 with unit masses (a COM exists)."""
    base = np.zeros(standard.count)
    base[[i for i, name in enumerate(standard.names) if name.rstrip("0123456789") == "M"]] = 1
    reference = rnea(standard.robot_with(base), q, dq, ddq)
    columns = []
    for j in range(standard.count):
        shifted = base.copy()
        shifted[j] += 1.0
        columns.append(rnea(standard.robot_with(shifted), q, dq, ddq) - reference)
    return np.stack(columns, axis=-1)


@lru_cache(maxsize=None)
def bundled_base(name):
    return base_parameters(numeric(name))


@pytest.mark.parametrize("name", BUNDLED_MANIPULATORS)
def test_base_parameter_count_equals_numeric_rank_on_every_bundled_arm(name):
    model = numeric(name)
    base = bundled_base(name)
    assert base.count == base.rank
    q, dq, ddq = states(model.dof, 40, 1)
    independent = rnea_regressor(model, base.standard, q, dq, ddq)
    stacked = independent.reshape(-1, base.standard.count)
    assert np.linalg.matrix_rank(stacked) == base.count
    program = base.evaluate(q, dq, ddq, base=False)
    assert np.abs(program - independent).max() <= 1e-9 * np.abs(independent).max()
    beta = base.values(base.standard.values())
    tau = rnea(model, q, dq, ddq)
    assert np.abs(base.evaluate(q, dq, ddq) @ beta - tau).max() <= 1e-12 * np.abs(tau).max()


def test_symbolic_geometry_gives_symbolic_base_parameters():
    """planar2r keeps l1, l2, g as symbols: ZZR1 = ZZ1 + IA1 - l1^2 (M1 + M2) and
    MXR1 = MX1 + l1 (M1 + M2) (standard DH: frame 1 at the end of link 1, so the joint
    axis is at x = -l1), and the count is that of the numeric robot."""
    model = robot("planar2r")
    base = base_parameters(model)
    assert base.exact and base.count == bundled_base("planar2r").count == 11
    l1 = sympy.Symbol("l1", real=True)
    values = dict(zip(base.names, base.expressions))
    s = {name: sympy.Symbol(name, real=True) for name in base.standard.names}
    assert sympy.expand(values["ZZR1"] - (s["ZZ1"] + s["IA1"] - l1 ** 2 * (s["M1"] + s["M2"]))) == 0
    assert sympy.expand(values["MXR1"] - (s["MX1"] + l1 * (s["M1"] + s["M2"]))) == 0


def test_exact_combinations_are_the_khalil_grouping_of_the_newton_euler_program():
    """Modified DH (the Panda): body frames are the link frames, and every base parameter
    of links 2..n is exactly the grouped parameter that programs/body_frames.py's
    _group_parameters forms (Khalil & Gautier's rules: YY_j, MZ_j, M_j of each revolute
    link moved into link j-1), to the rounding of its float geometry."""
    model = robot("panda")
    base = base_parameters(model)
    assert base.exact
    frames = BodyFrames(base.standard.parametrised_robot(), joint_symbols(model.dof)[0],
                        group=True)
    expressions = dict(zip(base.names, base.expressions))
    pivot = {base.standard.names[i]: name for i, name in zip(base.independent, base.names)}
    compared = 0
    for k in range(1, model.dof):
        inertia, moment = frames.inertias[k], frames.first_moments[k]
        grouped = {"XX": inertia[0, 0], "XY": inertia[0, 1], "XZ": inertia[0, 2],
                   "YZ": inertia[1, 2], "ZZ": inertia[2, 2], "MX": moment[0], "MY": moment[1]}
        for kind, value in grouped.items():
            name = f"{kind}{k + 1}"
            if name not in pivot:                    # link 2's MZ, M: no effect at all
                continue
            mine = expressions[pivot[name]]
            mine = mine.xreplace({s: 0 for s in mine.free_symbols
                                  if s.name.startswith(("IA", "FV", "FC"))})
            difference = sympy.expand(mine - value)
            for coefficient in difference.as_coefficients_dict().values():
                assert abs(float(coefficient)) < 1e-15, (name, difference)
            compared += 1
    assert compared == 6 * 7                         # XXR, XY, XZ, YZ, ZZR, MXR, MYR of 2..7


@pytest.mark.parametrize("name", ["puma560", "ur5", "scara"])
def test_base_parameters_are_combinations_of_the_grouped_parameters(name):
    """Standard DH: every base parameter is a linear combination of the grouped body-frame
    parameters that the Newton–Euler program uses (they determine tau)."""
    model = numeric(name)
    base = bundled_base(name)
    standard = base.standard
    frames = BodyFrames(standard.parametrised_robot(), joint_symbols(model.dof)[0], group=True)
    symbols = standard.symbols
    rows = []
    for k in range(model.dof):
        entries = [*frames.inertias[k], *frames.first_moments[k], frames.masses[k]]
        for entry in entries:
            entry = sympy.expand(entry)
            rows.append([float(entry.coeff(s)) for s in symbols])
    for k in range(model.dof):                       # rotor and friction: their own columns
        for kind in ("IA", "FV", "FC"):
            rows.append([1.0 if s.name == f"{kind}{k + 1}" else 0.0 for s in symbols])
    grouped = np.array(rows)
    combination = base.combination_matrix()
    rank = np.linalg.matrix_rank(grouped)
    assert np.linalg.matrix_rank(np.vstack([grouped, combination])) == rank


def test_puma_560_count_against_the_literature():
    """36 base inertial parameters (60 standard) for the Puma 560 with its first axis
    vertical: Gautier, "Numerical calculation of the base inertial parameters of robots",
    J. Robotic Systems 8(4), 1991 (its PUMA 560 application), the general count 7n - 6 of
    a 6R arm whose first axis is parallel to gravity (Mayeda, Yoshida & Osuka, IEEE TRA
    6(3), 1990: 7n - 4, less MX1, MY1); with rotor inertias (IA1 and IA2 regroup into the
    first two links' axis inertias) and viscous and Coulomb friction: 36 + 4 + 12 = 52."""
    model = robot("puma560")
    assert base_parameters(model, rotor=False, friction=False).count == 36
    assert base_parameters(model).count == 52
    assert base_parameters(model, offset=True).count == 58


def test_float_combinations_where_the_geometry_is_not_exact():
    """A random robot with angles such as 0.7 rad: the combination comes from floats and
    still reproduces tau."""
    model = random(13, 4, "standard")
    base = base_parameters(model)
    assert not base.exact and base.count == base.rank
    q, dq, ddq = states(model.dof, 30, 2)
    tau = rnea(model, q, dq, ddq)
    predicted = base.evaluate(q, dq, ddq) @ base.values(base.standard.values())
    assert np.abs(predicted - tau).max() <= 1e-10 * np.abs(tau).max()


def test_offset_columns_and_free_parameter_names_are_refused_when_they_clash():
    import symdyn
    base = base_parameters(numeric("scara"), offset=True)
    q, dq, ddq = states(3, 5, 3)
    offsets = [base.names.index(name) for name in ("OFF1", "OFF2")]
    regressor = base.evaluate(q, dq, ddq)
    assert np.all(regressor[:, :, offsets] == np.eye(3)[None, :, :2])
    # joint 3 slides along gravity: its offset is a weight, M3 g (tau3 = M3 (ddq3 + 9.81)..)
    mass = dict(zip(base.names, base.expressions))["MR3"]
    off3 = sympy.Symbol("OFF3", real=True)
    assert mass.coeff(off3) == -sympy.Rational(100, 981)
    renamed = robot("planar2r").substitute({"m1": sympy.Symbol("M2", real=True)})
    with pytest.raises(symdyn.SymdynError, match="names of standard dynamic parameters"):
        StandardParameters(renamed)


@pytest.mark.parametrize("name,backend", [("puma560", "c"), ("scara", "numba")])
def test_emitted_base_regressor_matches_the_program(tmp_path, name, backend):
    """Y_b and Y as generated code (the Puma's in C; numba on the small SCARA, whose
    compile time is short), one state and a batch."""
    import symdyn.runtime
    model = numeric(name)
    base = bundled_base(name)
    n = model.dof
    folder = emit_base_regressor(base, backend, tmp_path)[0].parent
    q, dq, ddq = states(n, 20, 4)
    expected = base.evaluate(q, dq, ddq)
    beta = base.values(base.standard.values())
    tau = rnea(model, q, dq, ddq)
    dynamics = symdyn.runtime.load(folder, backend=backend)
    batch = dynamics.call("Yb", q, dq, ddq)
    assert batch.shape == (20, n, base.count)
    assert np.abs(batch - expected).max() <= 1e-13 * np.abs(expected).max()
    single = dynamics.call("Yb", q[0], dq[0], ddq[0])
    assert np.abs(single - expected[0]).max() <= 1e-13 * np.abs(expected).max()
    assert np.abs(batch @ beta - tau).max() <= 1e-12 * np.abs(tau).max()
    if backend == "c":
        standard = dynamics.call("Y", q, dq, ddq)
        program = base.evaluate(q, dq, ddq, base=False)
        assert np.abs(standard - program).max() <= 1e-13 * np.abs(program).max()
        document = (folder / "base_parameters.json").read_text()
        assert "YYR1" in document and "0.18645124*M2" in document


def test_latex_export_shows_the_base_parameters_and_regressor(tmp_path):
    import os
    import shutil

    from helpers import derived
    from symdyn.latex import compile_pdf, write_latex
    eom = derived("planar2r")
    tex = write_latex(eom, tmp_path / "base.tex", what=("base",), budget_seconds=20)
    text = tex.read_text()
    assert r"\subsection*{Base parameters (11 of 26)}" in text
    assert (r"\mathrm{ZZR}_{1} &= \mathrm{IA}_{1} - \mathrm{M}_{1} l_{1}^{2} - \mathrm{M}_{2} "
            r"l_{1}^{2} + \mathrm{ZZ}_{1}") in text
    base = base_parameters(eom.robot)
    nonzero = sum(1 for value in base.base_regressor if value != 0)
    import re
    assert len(re.findall(r"Y_\{\d+,\d+\} &?=", text)) == nonzero
    if shutil.which("pdflatex"):
        assert compile_pdf(tex).read_bytes()[:4] == b"%PDF"
    elif os.environ.get("CI"):
        pytest.fail("pdflatex is missing in CI")
