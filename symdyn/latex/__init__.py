"""LaTeX export: a complete, compilable document (or a fragment) of a model's equations.

Pure rendering (:func:`render_latex` returns text, by the model's kind), writing
(:func:`write_latex`, atomic) and compiling (:func:`compile_pdf`, with pdflatex) are
separate steps.
"""
from __future__ import annotations

from pathlib import Path

from .. import registry
from ..files import write_atomic
from .document import (DEFAULT_DIGITS, DEFAULT_ITEMS, ITEMS, build_report,
                       render_manipulator_latex, render_report)
from .pdf import compile_pdf
from .quadrotor import render_quadrotor_latex
from .readable import align_lines, reading_form
from .tree import render_tree_latex

registry.register("manipulator", latex=render_manipulator_latex)
registry.register("quadrotor", latex=render_quadrotor_latex)
registry.register("tree", latex=render_tree_latex)


def render_latex(eom, what=None, fragment: bool = False, simplify: bool = True,
                 budget_seconds: float = 60.0, max_terms: int = 120,
                 digits: int = DEFAULT_DIGITS, grouped: bool = True,
                 figure: str | None = None) -> str:
    """The LaTeX text of ``eom``'s equations (a document, or a fragment to ``\\input``).

    Parameters
    ----------
    what : sequence of {"M", "C", "g", "tau", "christoffel", "fk", "base"}, optional
        The kind's default when not given.  For a manipulator (default M, C, g): ``"C"`` is the Coriolis and centrifugal
        terms C q̇ = B(q)[q̇q̇] + C'(q)[q̇²], ``"christoffel"`` the matrix C(q, q̇) itself,
        ``"tau"`` the torques collected by q̈_j and velocity products, ``"fk"`` the tool
        pose, ``"base"`` the base parameters and the base regressor.  A quadrotor's
        document always has f, the mixer, hover, A, B; a tree's has M and g (the default)
        or one of them.
    fragment : bool
        Only the sections, no preamble or ``\\begin{document}``.
    simplify : bool
        Angle sums (s₂₃, c₂₃), the shorter Pythagorean forms and common factors for
        reading (else the plain expanded polynomial in each joint's sine and cosine).
    budget_seconds, max_terms : float, int
        Time budget and entry length of the SymPy simplification of quadrotor documents.
    digits : int
        Significant digits of printed numbers.
    grouped : bool
        Write a manipulator's entries in grouped constants Ī_k, ḡ_k (listed once with
        their values, or their expressions in the link parameters); else every coefficient
        in place.
    figure : str, optional
        A picture of the robot at rest (a file name relative to the document, e.g. from
        :func:`symdyn.view.write_picture`), included as a figure (with ``graphicx``).
    """
    render = registry.slot(eom, "latex", "LaTeX export")
    chosen = {} if what is None else {"what": tuple(what)}
    return render(eom, **chosen, fragment=fragment, simplify=simplify,
                  budget_seconds=budget_seconds, max_terms=max_terms, digits=digits,
                  grouped=grouped, figure=figure)


def write_latex(eom, path, **options) -> Path:
    """Render and write the document atomically; returns the path."""
    return write_atomic(path, render_latex(eom, **options))


__all__ = ["DEFAULT_DIGITS", "DEFAULT_ITEMS", "ITEMS", "align_lines", "build_report", "compile_pdf", "reading_form",
           "render_latex", "render_manipulator_latex", "render_quadrotor_latex", "render_report",
           "render_tree_latex",
           "write_latex"]
