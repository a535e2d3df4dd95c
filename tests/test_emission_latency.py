"""Issue 27's emission cuts that must not change what is emitted: the sign-free key of
Program.name (a negated sum is built only when it can match) and the compiled code
templates kept between processes."""
from __future__ import annotations

import sympy

from symdyn.codegen.templates import CompiledTemplates
from symdyn.programs.program import Program, sign_free_key, value_numbered

import jinja2

a, b, c, d = sympy.symbols("a b c d", real=True)
EXPRESSIONS = [a * b + c * d, a * b - c * d, 2 * a - 3 * b * sympy.sin(c), a * b * c,
               -a * b * c, sympy.Rational(3, 2) * a * sympy.cos(b), a + 1, 1.5 * a - b,
               sympy.sqrt(2) * a * b, sympy.sin(a) * sympy.cos(b) - 1, (a + b) * c,
               -(a + b) * c + d, a ** 2 - b ** 2, sympy.I * a * b + c, a / (b + c)]


def test_a_negation_has_the_same_key():
    for expression in EXPRESSIONS:
        assert sign_free_key(-expression) == sign_free_key(expression), expression


def test_program_names_negations_once():
    program = Program("w")
    first = program.name(a * b - c * d)
    assert program.name(c * d - a * b) == -first
    assert program.name(a * b - c * d) == first
    second = program.name(a * b + c * d)              # the same key, not a negation
    assert second not in (first, -first)
    assert program.name(-a * b - c * d) == -second
    assert [symbol for symbol, _ in program.assignments] == [first, second]


def test_value_numbering_finds_negations():
    w0, w1, w2 = sympy.symbols("w0:3", real=True)
    kept, outputs = value_numbered([(w0, a * b - c), (w1, c - a * b), (w2, a * b + c)],
                                   [w0 + w1 + w2])
    assert kept == [(w0, a * b - c), (w2, a * b + c)]
    assert outputs == [w2]                                 # w0 + (-w0) + w2


SOURCE = {"t.jinja": "{{ x }}:{% for i in y %}{{ i * 2 }},{% endfor %}"}


def _environment(folder, source=SOURCE):
    return jinja2.Environment(loader=jinja2.DictLoader(source),
                              bytecode_cache=CompiledTemplates(folder))


def test_compiled_templates_are_kept_and_reused(tmp_path):
    folder = tmp_path / "templates"
    assert _environment(folder).get_template("t.jinja").render(x="a", y=[1, 2]) == "a:2,4,"
    entries = list(folder.iterdir())
    assert len(entries) == 1 and entries[0].suffix == ".cache"
    stamp = entries[0].stat().st_mtime_ns
    assert _environment(folder).get_template("t.jinja").render(x="b", y=[3]) == "b:6,"
    assert entries[0].stat().st_mtime_ns == stamp           # loaded, not written again
    changed = {"t.jinja": "{{ x }}!"}                        # an edited template: compiled anew
    assert _environment(folder, changed).get_template("t.jinja").render(x="c") == "c!"


def test_a_broken_or_unwritable_cache_only_compiles_anew(tmp_path):
    folder = tmp_path / "templates"
    _environment(folder).get_template("t.jinja")
    for entry in folder.iterdir():
        entry.write_bytes(b"not a compiled template")
    assert _environment(folder).get_template("t.jinja").render(x="a", y=[]) == "a:"
    blocked = tmp_path / "file"
    blocked.write_text("a file where the folder would be")
    assert _environment(blocked / "templates").get_template("t.jinja").render(
        x="b", y=[1]) == "b:2,"

