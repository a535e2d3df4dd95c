"""``symdyn regressor``: the base parameters of a manipulator (count, rank, each as a
combination of the standard parameters) and, with ``-o``, the base regressor Y_b as C and
numba code in OUTPUT/<name>_regressor/."""
from __future__ import annotations

import json

import click

from .common import LateOption, load_model, main, output_folder, robot_options


def column_options(function):
    """``--no-rotor``, ``--no-friction``, ``--offset``: which columns besides the ten
    inertial parameters of each link."""
    function = click.option("--offset", is_flag=True,
                            help="Add a constant torque offset per joint (OFFk).")(function)
    function = click.option("--friction/--no-friction", default=True, show_default=True,
                            help="Viscous and Coulomb friction per joint (FVk, FCk).")(function)
    function = click.option("--rotor/--no-rotor", default=True, show_default=True,
                            help="Rotor inertia seen at each joint (IAk).")(function)
    return function


def _targets() -> dict:
    from ..codegen.backends import ALL_TARGETS
    return {"type": click.Choice([*ALL_TARGETS, "all"])}


@main.command()
@click.argument("robot")
@robot_options
@column_options
@click.option("-o", "--output", "out_dir", type=click.Path(), callback=output_folder,
              help="Emit Y_b (and Y) into OUTPUT/<name>_regressor/.")
@click.option("--target", cls=LateOption, late=_targets, default="all", show_default=True)
@click.option("--json", "as_json", is_flag=True, help="Print the base parameters as JSON.")
def regressor(robot, rotor, friction, offset, out_dir, target, as_json):
    """The base parameters of ROBOT; with -o, its base regressor as code."""
    from ..codegen.base_regressor import base_parameters_document, emit_base_regressor
    from ..programs.base_parameters import RANK_TOLERANCE, base_parameters
    model = load_model(robot)
    base = base_parameters(model, rotor=rotor, friction=friction, offset=offset)
    document = base_parameters_document(base)
    if as_json:
        click.echo(json.dumps(document, indent=1))
    else:
        click.echo(f"{model.name}: {base.count} base parameters of {base.standard.count} "
                   f"standard ones (numeric rank {base.rank} by column-pivoted QR, tolerance "
                   f"{RANK_TOLERANCE:g}; combinations "
                   f"{'exact' if base.exact else 'from floats'})")
        width = max(len(name) for name in base.names)
        for name, text in zip(base.names, base.formatted()):
            click.echo(f"  {name:<{width}s} = {text}")
        if base.zero_columns:
            click.echo(f"no effect on tau: {', '.join(base.zero_columns)}")
    if out_dir:
        for path in emit_base_regressor(base, target, out_dir):
            click.echo(f"wrote {path}", err=as_json)
