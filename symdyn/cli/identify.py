"""``symdyn identify``: base parameters from measured torques; OUT/robot.yaml,
OUT/base_parameters.json and OUT/report.png."""
from __future__ import annotations

from pathlib import Path

import click

from .common import (POSITIVE, LateOption, Number, load_model, main, output_folder, parse_parameters,
                     robot_options, robot_options_given)
from .regressor import column_options


def _methods() -> dict:
    from ..identification.physical import METHODS
    return {"type": click.Choice(METHODS)}


@main.command()
@click.argument("robot")
@click.argument("data", type=click.Path(dir_okay=False))
@robot_options
@click.option("-o", "--output", "out_dir", required=True, type=click.Path(),
              callback=output_folder,
              help="Folder for robot.yaml, base_parameters.json and report.png (a new "
                   "folder, or one identify wrote: as emit, it replaces no other).")
@click.option("--physical", is_flag=True,
              help="A physically consistent standard parameter set in robot.yaml.")
@click.option("--physical-method", cls=LateOption, late=_methods,
              default=None,
              help="LMI (cvxpy; the default where installed) or log-Cholesky (scipy).")
@click.option("--weighted", is_flag=True, help="Weighted least squares (per-joint noise).")
@click.option("--cutoff", type=POSITIVE, default=None,
              help="Low-pass cut-off in Hz when dq, ddq come from q (default: rate/5, "
                   "at most 20 Hz).")
@click.option("--min-speed", type=Number(0.0), default=None,
              help="Leave out a joint's equation where |dq| is below this fraction of its "
                   "peak (default 0.01 with friction, else 0).")
@click.option("--params", "params_text", help="Free parameters: name=value,...")
@column_options
def identify(robot, data, out_dir, physical, physical_method, weighted, cutoff, min_speed,
             params_text, rotor, friction, offset):
    """Identify ROBOT's base parameters from DATA (t, q1..qn, tau1..taun [, dq, ddq])."""
    import numpy as np
    from ..identification import identify as identify_robot
    from ..io.load import is_urdf_file
    model = load_model(robot)
    parameters = None
    if getattr(model, "parameters", ()):
        parameters = parse_parameters(params_text, model)
    # a YAML file by name keeps its own keys in OUT/robot.yaml; a robot read with options
    # (a URDF chain, locked joints) is written in the robot-file form
    source = model if robot_options_given() or is_urdf_file(robot) else robot
    result = identify_robot(source, data, out_dir=None, physical=physical, weighted=weighted,
                            cutoff=cutoff, rotor=rotor, friction=friction, offset=offset,
                            parameters=parameters, physical_method=physical_method,
                            min_speed=min_speed)
    estimate, base = result.estimate, result.base
    if result.measurements.derived:
        click.echo(result.measurements.derived)
    click.echo(f"{result.robot.name}: {base.count} base parameters from {estimate.samples} "
               f"samples ({'weighted' if weighted else 'ordinary'} least squares), condition "
               f"number {estimate.condition_number:.4g}")
    width = max(len(name) for name in base.names)
    relative = estimate.relative_standard_deviations
    for name, value, sigma, percent in zip(base.names, estimate.values,
                                           estimate.standard_deviations, relative):
        share = f"{percent:8.3g} %" if np.isfinite(percent) else "       - "
        click.echo(f"  {name:<{width}s} {value: .6e}  +- {sigma:.2e} {share}")
    click.echo("residual RMS per joint: " + " ".join(f"{x:.4g}" for x in estimate.residual_rms)
               + "  (" + " ".join(f"{100 * r / s:.3g}%" if s > 0 else "-" for r, s in
                                  zip(estimate.residual_rms, estimate.torque_spread))
               + " of each torque's spread)")
    if estimate.condition_number > 1e5:
        click.echo(f"note: the condition number {estimate.condition_number:.3g} is large: the "
                   "trajectory excites some base parameters weakly (see their relative "
                   "standard deviations); 'symdyn excite' gives a better one", err=True)
    click.echo(result.how)
    for problem in result.problems:
        click.echo(f"  {problem}")
    for path in result.write(out_dir):
        click.echo(f"wrote {path}")
    if result.problems:
        click.echo(f"note: {Path(out_dir) / 'robot.yaml'} is not physically consistent (it "
                   "says so: it loads with one warning, and --strict refuses it); --physical "
                   "writes a consistent set", err=True)
