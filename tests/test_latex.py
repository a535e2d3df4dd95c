"""LaTeX export: documents that compile within their page budgets, the 2R arm in its
grouped textbook form, and every printed equation evaluated back against the numeric RNEA."""
import os
import re
import shutil
import subprocess
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
import sympy
from click.testing import CliRunner

from helpers import BUNDLED_MANIPULATORS, derived, robot
from symdyn.cli import main
from symdyn.latex import (build_report, compile_pdf, reading_form, render_latex,
                          render_report, write_latex)
from symdyn.model.random_robots import random_robot
from symdyn.numeric.rnea import mass_matrix_from_rnea, rnea

ROOT = Path(__file__).resolve().parent.parent
OVERFULL_LIMIT = 2
#: issue 16's size targets at default settings, pages by pdfinfo
PAGE_LIMITS = {"puma560": 8, "panda": 15}
#: the random arm with products of inertia checked back against the RNEA (modified DH, two
#: prismatic joints, two skew twist angles, inexact cosines, offsets of both revolute
#: joints): four joints, its size not the point (puma560, panda and stanford are the six-
#: and seven-joint documents read back)
RANDOM_ARM = (82, 4)
#: the one of the size target: the largest document of seeds 1-20 (six revolute joints, two
#: skew twists; benchmarks/latex.py --seeds 1,...,20 gives 2-19 pages)
DENSE_ARM = (15, 6)


def need_tool(tool: str, package: str):
    if shutil.which(tool):
        return
    if os.environ.get("CI"):
        pytest.fail(f"{tool} is missing in CI (.ci/run installs {package})")
    pytest.skip(f"{tool} is not installed here")


def need_pdflatex():
    need_tool("pdflatex", "texlive-latex-base and texlive-latex-recommended")


def normalise(text: str) -> str:
    """Whitespace and alignment marks removed, so that a golden line matches wherever
    the layout put it."""
    text = text.replace(r"\qquad", " ").replace("&", " ").replace(r"\\", " ")
    return re.sub(r"\s+", " ", text).strip()


@lru_cache(maxsize=None)
def stanford_arm():
    import symdyn
    return symdyn.derive(symdyn.load_robot(ROOT / "tests" / "data" / "stanford_float_angles.yaml"))


@lru_cache(maxsize=None)
def random_arm(seed, dof):
    import symdyn
    return symdyn.derive(random_robot(seed, dof))


def model(name):
    if name == "stanford":
        return stanford_arm()
    if name == "random4":
        return random_arm(*RANDOM_ARM)
    if name == "dense6":
        return random_arm(*DENSE_ARM)
    return derived(name)


@lru_cache(maxsize=None)
def report(name, what):
    """(report, sections) of a document, built once per session."""
    return build_report(model(name), what)


def pages(pdf: Path) -> int:
    need_tool("pdfinfo", "poppler-utils")
    info = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True,
                          check=True, timeout=60).stdout
    return int(re.search(r"^Pages:\s+(\d+)", info, re.M).group(1))


def compiled(name, tmp_path, what=("M", "C", "g")) -> Path:
    tex = tmp_path / f"{name}.tex"
    tex.write_text(render_report(*report(name, what)))
    pdf = compile_pdf(tex)
    assert pdf.read_bytes()[:4] == b"%PDF"
    log = tex.with_suffix(".log").read_text(errors="replace")
    assert not [line for line in log.splitlines() if line.startswith("!")]
    overfull = log.count("Overfull \\hbox")
    assert overfull <= OVERFULL_LIMIT, f"{overfull} overfull boxes"
    return pdf


@pytest.mark.parametrize("name", BUNDLED_MANIPULATORS)
def test_document_compiles_within_its_page_budget(name, tmp_path):
    need_pdflatex()
    what = ("M", "C", "g", "tau", "christoffel", "fk") if name in ("planar2r", "scara") \
        else ("M", "C", "g")
    pdf = compiled(name, tmp_path, what)
    if name in PAGE_LIMITS:
        assert pages(pdf) <= PAGE_LIMITS[name]


def test_random_arm_document_within_twenty_pages(tmp_path):
    need_pdflatex()
    assert pages(compiled("dense6", tmp_path)) <= 20


# The 2R arm in grouped constants: Ī₁ = m₁l_c1² + m₂(l₁² + l_c2²) + I₁ + I₂, Ī₂ = m₂l₁l_c2,
# Ī₃ = m₂l_c2² + I₂, ḡ₁ = g(m₁l_c1 + m₂l₁), ḡ₂ = g m₂l_c2 (the linear-in-parameters grouping of
# adaptive control), M₁₁ = Ī₁ + 2Ī₂c₂ ... (whitespace and alignment normalised).
GOLDEN = r"""
\bar{I}_{1} = I_{1} + I_{2} + l_{1}^{2} m_{2} + l_{c1}^{2} m_{1} + l_{c2}^{2} m_{2}
\bar{I}_{2} = l_{1} l_{c2} m_{2}
\bar{I}_{3} = I_{2} + l_{c2}^{2} m_{2}
\bar{g}_{1} = g (l_{1} m_{2} + l_{c1} m_{1})
\bar{g}_{2} = g l_{c2} m_{2}
M_{11} = \bar{I}_{1} + 2 \bar{I}_{2} c_{2}
M_{12} = \bar{I}_{3} + \bar{I}_{2} c_{2}
M_{22} = \bar{I}_{3}
b_{112} = -2 \bar{I}_{2} s_{2}
C'_{12} = -\bar{I}_{2} s_{2}
C'_{21} = \bar{I}_{2} s_{2}
g_{1} = \bar{g}_{1} c_{1} + \bar{g}_{2} c_{12}
g_{2} = \bar{g}_{2} c_{12}
\tau_{1} = (\bar{I}_{1} + 2 \bar{I}_{2} c_{2}) \ddot{q}_{1} + (\bar{I}_{3} + \bar{I}_{2} c_{2}) \ddot{q}_{2} - 2 \bar{I}_{2} s_{2} \dot{q}_{1} \dot{q}_{2} - \bar{I}_{2} s_{2} \dot{q}_{2}^{2} + \bar{g}_{1} c_{1} + \bar{g}_{2} c_{12}
"""

# The same arm with every coefficient in the link parameters (Spong, Hutchinson and
# Vidyasagar 2006, sec. 7.4.1, in symdyn's notation).
GOLDEN_EXPANDED = r"""
M_{11} = I_{1} + I_{2} + l_{1}^{2} m_{2} + l_{c1}^{2} m_{1} + l_{c2}^{2} m_{2} + 2 l_{1} l_{c2} m_{2} c_{2}
M_{22} = I_{2} + l_{c2}^{2} m_{2}
b_{112} = -2 l_{1} l_{c2} m_{2} s_{2}
g_{2} = g l_{c2} m_{2} c_{12}
"""


def test_two_link_reads_like_the_textbook():
    text = normalise(render_latex(derived("planar2r"), what=("M", "C", "g", "tau"),
                                  fragment=True))
    for line in GOLDEN.strip().splitlines():
        assert normalise(line) in text, line
    assert "C'_{22}" not in text and "b_{212}" not in text      # identically zero
    assert r"\documentclass" not in text
    expanded = normalise(render_latex(derived("planar2r"), fragment=True, grouped=False))
    for line in GOLDEN_EXPANDED.strip().splitlines():
        assert normalise(line) in expanded, line
    assert r"\bar{I}" not in expanded


def rnea_model(name, parameters):
    """M, C q̇ and g from the numeric RNEA (an independent route)."""
    arm = model(name).robot

    def at(q, dq):
        n = arm.dof
        zeros = np.zeros(n)
        mass = mass_matrix_from_rnea(arm, q, parameters)
        gravity = rnea(arm, q, zeros, zeros, parameters, friction=False)
        coriolis = rnea(arm, q, dq, zeros, parameters, gravity=False, friction=False)
        return mass, coriolis, gravity
    return at


@pytest.mark.parametrize("name", ["planar2r", "puma560", "panda", "random4"])
def test_printed_equations_evaluate_back_to_the_model(name):
    """Every entry's display expression (what is printed, over the printer's symbols),
    with the shorthands, constants and intermediate quantities replaced by what they stand
    for, equals M, C q̇ and g of the numeric RNEA at random states (1e-10 relative); entries
    not printed are zero there."""
    eom = model(name)
    built, _ = report(name, ("M", "C", "g"))
    n = eom.dof
    rng = np.random.default_rng(16)
    parameters = {p.name: float(v) for p, v in zip(eom.params, rng.uniform(0.5, 2.0, 99))}
    reference = rnea_model(name, parameters)
    printed = {entry.key: entry for entry in built.entries}
    for _ in range(2):
        q, dq = rng.uniform(-3, 3, n), rng.uniform(-2, 2, n)
        values = dict(zip(eom.q, q)) | dict(zip(eom.dq, dq)) | \
            {p: parameters[p.name] for p in eom.params}

        def value(key):
            entry = printed.get(key)
            return 0.0 if entry is None else built.evaluate(built.display(entry), values)
        mass, coriolis, gravity = reference(q, dq)
        document_mass = np.array([[value(("M", min(i, j), max(i, j))) for j in range(n)]
                                  for i in range(n)])
        document_coriolis = np.array([
            sum(value(("b", i, j, k)) * dq[j] * dq[k] for j in range(n)
                for k in range(j + 1, n)) + sum(value(("C'", i, j)) * dq[j] ** 2
                                                for j in range(n)) for i in range(n)])
        document_gravity = np.array([value(("g", i)) for i in range(n)])
        for mine, theirs in ((document_mass, mass), (document_coriolis, coriolis),
                             (document_gravity, gravity)):
            scale = max(np.abs(theirs).max(), 1e-300)
            assert np.abs(mine - theirs).max() <= 1e-10 * scale


def test_torque_and_christoffel_sections_evaluate_back():
    eom = derived("puma560")
    built, _ = report("puma560", ("tau", "christoffel"))
    rng = np.random.default_rng(3)
    n = eom.dof
    q, dq, ddq = rng.uniform(-3, 3, n), rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
    values = dict(zip(eom.q, q)) | dict(zip(eom.dq, dq)) | dict(zip(eom.ddq, ddq))
    printed = {entry.key: entry for entry in built.entries}
    tau = [built.evaluate(built.display(printed[("tau", i)]), values) for i in range(n)]
    assert np.allclose(tau, rnea(eom.robot, q, dq, ddq), rtol=0, atol=1e-10 * np.abs(tau).max())
    coriolis = rnea(eom.robot, q, dq, np.zeros(n), gravity=False, friction=False)
    matrix = np.array([[built.evaluate(built.display(printed[("C", i, j)]), values)
                        if ("C", i, j) in printed else 0.0 for j in range(n)] for i in range(n)])
    assert np.allclose(matrix @ dq, coriolis, rtol=0, atol=1e-10 * np.abs(coriolis).max())


def test_structured_arm_is_explicit_and_a_long_one_uses_intermediates():
    puma, _ = report("puma560", ("M", "C", "g"))
    assert not puma.nodes and puma.table.named               # Armstrong's explicit form
    assert len(puma.table.named) < 60
    panda, _ = report("panda", ("M", "C", "g"))
    assert panda.nodes                                       # A_{j,m} shared parts
    text = render_report(*report("panda", ("M", "C", "g")))
    assert r"\subsection*{Intermediate quantities}" in text and "A_{7,1}" in text


def test_angle_sums_for_parallel_joints():
    text = render_report(*report("puma560", ("M", "C", "g")))
    assert "s_{23}" in text and "c_{23}" in text             # joints 2 and 3 are parallel
    assert r"s_{23} = \sin(q_{2} + q_{3})" in text
    panda = render_report(*report("panda", ("M", "C", "g")))
    assert not re.search(r"[sc]_\{\d\d+\}", panda)           # no parallel axes there


def test_what_gives_only_what_was_asked():
    text = render_latex(derived("puma560"), what=("g",), fragment=True)
    assert "g_{2} &=" in text and r"\bar{g}_{1}" in text
    assert "M_{11}" not in text and "b_{1" not in text and r"\bar{I}" not in text
    assert text.count(r"\subsection*") == 4       # model, definitions, constants, gravity
    text = render_latex(derived("puma560"), what=("M",), fragment=True)
    assert "M_{11}" in text and "b_{1" not in text and "C'_{" not in text
    assert r"\bar{g}" not in text and r"\tau_{" not in text
    text = render_latex(derived("planar2r"), what=("christoffel",), fragment=True)
    assert r"C_{11} &= -\bar{I}_{1} s_{2} \dot{q}_{2}" in text and "b_{112}" not in text


def test_numbers_to_the_digits_asked_and_no_round_off_residue():
    text = render_latex(derived("puma560"), digits=3)
    numbers = re.findall(r"(?<![_{\d.])\d+\.\d+", text.split(r"\subsection*{Definitions}")[1])
    assert numbers and all(len(n.replace(".", "").lstrip("0")) <= 3 for n in numbers)
    for name in ("puma560", "random4"):                     # random4: inexact cos(alpha)
        text = render_report(*report(name, ("M", "C", "g")))
        exponents = [int(e) for e in re.findall(r"10\^\{(-?\d+)\}", text)]
        assert not [e for e in exponents if e < -9], exponents


def test_long_entries_use_intermediates_in_the_reading_form():
    display, meaning, latex = reading_form(derived("planar2r"), derived("planar2r").M[0, 0])
    assert latex and display is not None


def test_printed_forms_map_back_to_the_exact_expressions():
    eom = derived("planar2r", "lagrange")
    entries = [eom.M[0, 0], eom.M[0, 1], eom.M[1, 1], *eom.C, *eom.g]
    for expression in entries:
        display, meaning, latex = reading_form(eom, expression)
        assert display is not None and latex
        assert not (display.free_symbols - set(meaning) - set(eom.q) - set(eom.dq)
                    - set(eom.params)), display.free_symbols
        assert sympy.simplify(display.xreplace(meaning) - expression) == 0


def test_pdf_first_page_renders_to_png(tmp_path):
    need_pdflatex()
    need_tool("pdftoppm", "poppler-utils")
    tex = write_latex(derived("planar2r", "lagrange"), tmp_path / "planar2r.tex")
    pdf = compile_pdf(tex)
    subprocess.run(["pdftoppm", "-png", "-r", "60", "-f", "1", "-l", "1", str(pdf),
                    str(tmp_path / "page")], check=True, timeout=120)
    [png] = list(tmp_path.glob("page*.png"))
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (ROOT / "docs" / "planar2r_latex.png").exists()    # the README's pictures
    assert (ROOT / "docs" / "puma560_latex.png").exists()


def test_cli_latex_fragment_and_errors(tmp_path, monkeypatch):
    target = tmp_path / "eom.tex"
    result = CliRunner().invoke(main, ["latex", "planar2r", "-o", str(target), "--fragment",
                                       "--what", "M,g", "--digits", "3"])
    assert result.exit_code == 0, result.stderr
    text = target.read_text()
    assert r"\documentclass" not in text and "M_{11}" in text and "b_{112}" not in text
    result = CliRunner().invoke(main, ["latex", "planar2r", "-o", str(target), "--fragment",
                                       "--expanded"])
    assert result.exit_code == 0 and r"\bar{I}" not in target.read_text()
    result = CliRunner().invoke(main, ["latex", "planar2r", "-o", str(tmp_path / "a.txt")])
    assert result.exit_code == 2 and ".tex" in result.stderr
    result = CliRunner().invoke(main, ["latex", "planar2r", "-o", str(target),
                                       "--what", "Q"])
    assert result.exit_code == 2 and "unknown item" in result.stderr
    result = CliRunner().invoke(main, ["latex", "planar2r", "-o", str(target),
                                       "--digits", "0"])
    assert result.exit_code == 2 and "--digits" in result.stderr
    monkeypatch.setenv("PATH", str(tmp_path))            # no pdflatex, no latexmk
    result = CliRunner().invoke(main, ["latex", "planar2r", "-o", str(tmp_path / "b.tex"),
                                       "--pdf"])
    assert result.exit_code == 2 and "needs pdflatex" in result.stderr
    assert not (tmp_path / "b.tex").exists()


def test_too_large_for_a_report_is_one_clear_error(monkeypatch):
    """A fully symbolic 6-DOF arm expands to hundreds of thousands of terms: refused at
    once with what to do (here the budget is lowered to make a small arm stand for it)."""
    import symdyn.latex.report
    from symdyn.errors import SymdynError
    monkeypatch.setattr(symdyn.latex.report, "TERM_BUDGET", 5)
    with pytest.raises(SymdynError, match=r"planar2r: .*too many for a report.*--what g"):
        render_latex(derived("planar2r"))
    monkeypatch.setattr(symdyn.latex.report, "TERM_BUDGET", 10_000)
    assert r"\bar{I}_{1}" in render_latex(derived("planar2r"))


def test_robot_with_offsets_and_symbolic_twist():
    """A joint offset (θ = q + o) becomes the shorthand's angle; a symbolic twist angle
    stays a parameter inside the constants; the equations still evaluate back."""
    import dataclasses

    import symdyn
    source = robot("puma560")
    first, second, third = source.links[:3]
    links = (dataclasses.replace(first, alpha=sympy.Symbol("alpha1", real=True)),
             dataclasses.replace(second, theta=sympy.Rational(3, 10)), third)
    eom = symdyn.derive(dataclasses.replace(source, name="twisted", links=links))
    built, sections = build_report(eom, ("M", "C", "g"))
    text = render_report(built, sections)
    assert r"\sin(q_{2} + 0.3)" in text and r"\alpha_{1}" in text
    values = dict(zip(eom.q + eom.dq, [0.3, -0.7, 1.1, 0.5, -0.4, 0.9]))
    values[eom.params[0]] = 0.4
    exact = {k: sympy.Float(v, 30) for k, v in values.items()}
    checked = 0
    for entry in built.entries:
        if entry.key[0] == "M":
            i, j = entry.key[1:]
            reference = float(eom.M[i, j].xreplace(exact).evalf(30))
            assert abs(built.evaluate(built.display(entry), values) - reference) <= 1e-12
            checked += 1
    assert checked >= 4


def read_back(eom, text):
    """The document's equations parsed from its LaTeX, with every name defined in it
    (constants, intermediate quantities, entries written as multiples of others) resolved:
    ``{left side: SymPy expression in q, q̇ and the parameters}``."""
    from latex_reader import equations, parse
    from symdyn.latex.notation import Notation, RobotLatexPrinter
    printed = equations(text)
    names = {left: sympy.Symbol(f"name{index}") for index, left in enumerate(printed)}
    symbols = dict(names)
    printer = RobotLatexPrinter(Notation(eom.q))
    symbols.update({printer.doprint(p): p for p in eom.params})
    n = eom.dof
    symbols.update({rf"\dot{{q}}_{{{j + 1}}}": eom.dq[j] for j in range(n)})
    symbols.update({f"q_{{{j + 1}}}": eom.q[j] for j in range(n)})     # positions
    legend = re.search(r"Shorthands:\n(.*?)\.\n", text, re.S).group(1)
    for letter, label, argument in re.findall(r"\$([sc])_\{([\d,]+)\} = \\(?:sin|cos)\((.*?)\)\$",
                                              legend):
        function = sympy.sin if letter == "s" else sympy.cos
        symbols[f"{letter}_{{{label}}}"] = function(parse(argument, symbols))
    parsed = {left: parse(right, symbols) for left, right in printed.items()}
    resolved = {}

    def value(left):
        if left not in resolved:
            expression = parsed[left]
            inner = {names[k]: value(k) for k in printed if names[k] in expression.free_symbols}
            resolved[left] = expression.xreplace(inner)
        return resolved[left]
    return {left: value(left) for left in printed}


@pytest.mark.parametrize("name", ["planar2r", "puma560", "panda", "stanford", "random4"])
def test_printed_latex_read_back_equals_the_model(name):
    """The LaTeX text itself (numbers to 17 digits), parsed back, with the shorthands read
    from the document's legend (joint offsets included), equals M, C q̇ and g of the numeric
    RNEA (1e-10 relative): what a reader sees is the model."""
    from symdyn.latex.forms import NumberFormat
    eom = model(name)
    built, sections = report(name, ("M", "C", "g"))
    shown = built.number_format
    built.number_format = NumberFormat(17)            # the same document, every digit
    try:
        text = render_report(built, sections)
    finally:
        built.number_format = shown
    document = read_back(eom, text)
    n = eom.dof
    rng = np.random.default_rng(7)
    parameters = {p.name: float(v) for p, v in zip(eom.params, rng.uniform(0.5, 2.0, 99))}
    q, dq = rng.uniform(-3, 3, n), rng.uniform(-2, 2, n)
    values = {s: sympy.Float(v, 30) for s, v in zip(eom.q + eom.dq, [*q, *dq])}
    values.update({p: sympy.Float(parameters[p.name], 30) for p in eom.params})

    def entry(label):
        expression = document.get(label)
        return 0.0 if expression is None else float(expression.xreplace(values).evalf(30))
    index = (lambda *i: "".join(str(k + 1) for k in i))
    mass, coriolis, gravity = rnea_model(name, parameters)(q, dq)
    mine = np.array([[entry(f"M_{{{index(min(i, j), max(i, j))}}}") for j in range(n)]
                     for i in range(n)])
    assert np.abs(mine - mass).max() <= 1e-10 * np.abs(mass).max()
    mine = np.array([sum(entry(f"b_{{{index(i, j, k)}}}") * dq[j] * dq[k] for j in range(n)
                         for k in range(j + 1, n))
                     + sum(entry(f"C'_{{{index(i, j)}}}") * dq[j] ** 2 for j in range(n))
                     for i in range(n)])
    assert np.abs(mine - coriolis).max() <= 1e-10 * np.abs(coriolis).max()
    mine = np.array([entry(f"g_{{{index(i)}}}") for i in range(n)])
    assert np.abs(mine - gravity).max() <= 1e-10 * max(np.abs(gravity).max(), 1e-300)
