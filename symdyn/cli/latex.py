"""``symdyn latex``: the model as a LaTeX document or fragment (``--pdf`` compiles it)."""
from __future__ import annotations

import shutil
from pathlib import Path

import click

from ..errors import SymdynError, bounded_repr
from .common import (NON_NEGATIVE, LateOption, load_model, main, method_option, output_file,
                     robot_options)


def _items_help() -> dict:
    from ..latex import DEFAULT_ITEMS
    return {"help": "Comma-separated: M, C (Coriolis/centrifugal B, C'), g, tau, "
                    f"christoffel (the matrix C), fk (default {','.join(DEFAULT_ITEMS)}; "
                    "a tree: M,g)."}


def _default_digits() -> dict:
    from ..latex import DEFAULT_DIGITS
    return {"default": DEFAULT_DIGITS}


@main.command()
@click.argument("robot")
@robot_options
@click.option("-o", "--output", required=True, type=click.Path(), callback=output_file,
              help="The .tex file to write.")
@click.option("--pdf", is_flag=True, help="Also run pdflatex (or latexmk).")
@click.option("--what", cls=LateOption, late=_items_help, default=None)
@click.option("--digits", cls=LateOption, late=_default_digits, show_default=True,
              type=click.IntRange(1, 17), help="Significant digits of printed numbers.")
@click.option("--grouped/--expanded", default=True, show_default=True,
              help="Entries in grouped constants, or every coefficient in place.")
@click.option("--simplify/--no-simplify", default=True, show_default=True,
              help="Angle sums, shorter Pythagorean forms and factors for reading.")
@click.option("--fragment", is_flag=True, help="Only the equations, to \\input elsewhere.")
@click.option("--budget", type=NON_NEGATIVE, default=60.0, show_default=True,
              help="Seconds allowed for simplification (quadrotor documents).")
@click.option("--figure", is_flag=True,
              help="Add a picture of the robot at rest with its frames (OUTPUT_figure.png, "
                   "drawn with matplotlib).")
@method_option
def latex(robot, output, pdf, what, digits, grouped, simplify, fragment, budget, method,
          figure):
    """Write ROBOT's equations as a LaTeX document (or fragment)."""
    from ..latex import ITEMS, compile_pdf, write_latex
    from ..symbolic.derivation import derive as derive_equations
    from ..view import model_of, scene_of, write_picture
    items = None if what is None else [w.strip() for w in what.split(",") if w.strip()]
    for item in items or ():
        if item not in ITEMS:
            raise SymdynError(f"--what: unknown item {bounded_repr(item)} "
                              f"(choose from {', '.join(ITEMS)})")
    if not output.endswith(".tex"):
        raise SymdynError(f"-o: expected a .tex file name, got {bounded_repr(output)}")
    if pdf and fragment:
        raise SymdynError("--pdf needs a whole document; leave out --fragment")
    if pdf and not (shutil.which("pdflatex") or shutil.which("latexmk")):
        raise SymdynError("--pdf needs pdflatex or latexmk (Debian: apt-get install "
                          "texlive-latex-base texlive-latex-recommended)")
    model = load_model(robot)
    picture = None
    if figure:
        picture = Path(output).with_name(Path(output).stem + "_figure.png")
        click.echo(f"wrote {write_picture(scene_of(model_of(model)), picture)}")
    eom = derive_equations(model, method, show_progress=True)
    path = write_latex(eom, output, what=None if items is None else tuple(items),
                       fragment=fragment, simplify=simplify,
                       budget_seconds=budget, digits=digits, grouped=grouped,
                       figure=None if picture is None else picture.name)
    click.echo(f"wrote {path}")
    if pdf:
        click.echo(f"wrote {compile_pdf(path)}")
