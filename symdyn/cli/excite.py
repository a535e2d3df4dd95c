"""``symdyn excite``: an optimal excitation trajectory (finite Fourier series, at rest at
both ends, within joint limits) written as CSV."""
from __future__ import annotations

import click

from ..errors import SymdynError
from .common import (POSITIVE, Count, LateOption, load_model, main, parse_numbers,
                     parse_parameters)
from .common import output_file, robot_options
from .regressor import column_options

#: Most samples the CSV may hold (rate x period x periods).
MAX_SAMPLES = 10_000_000


def _numbers(text, option, n):
    """One number or ``n`` (comma-separated, finite), or None."""
    if text is None:
        return None
    return parse_numbers(text, option, (1, n))


#: a trajectory whose stacked regressor is worse conditioned than this identifies nothing
POOR_CONDITION = 1e8
#: bounds of the optimisation: each start is an SLSQP run over 2 L n coefficients against
#: limits on a time grid, its cost growing about as L^3 (scara with 20 harmonics and 2
#: starts had not finished after 3 minutes of CPU; 50 and 100 would take hours)
MAX_HARMONICS = 10
MAX_STARTS = 10


def _criteria() -> dict:
    from ..identification import CRITERIA
    return {"type": click.Choice(CRITERIA)}


@main.command()
@click.argument("robot")
@robot_options
@click.option("-o", "--output", required=True, type=click.Path(), callback=output_file,
              help="The CSV file to write: t, q1..qn, dq1..dqn, ddq1..ddqn.")
@click.option("--harmonics", type=Count(2, MAX_HARMONICS), default=5, show_default=True,
              help=f"Harmonics L (2 to {MAX_HARMONICS}).")
@click.option("--period", type=POSITIVE, default=10.0, show_default=True, help="Period T in s.")
@click.option("--seed", type=Count(0, 2**32 - 1), default=0, show_default=True,
              help="Seed of the random starts.")
@click.option("--starts", type=Count(1, MAX_STARTS), default=3, show_default=True,
              help=f"Random starts (1 to {MAX_STARTS}); the best is kept.")
@click.option("--criterion", cls=LateOption, late=_criteria,
              default="cond", show_default=True,
              help="cond(W) or -log det(W^T W) of the stacked base regressor.")
@click.option("--rate", type=POSITIVE, default=100.0, show_default=True,
              help="CSV sample rate in Hz.")
@click.option("--periods", type=Count(1, 1000), default=1, show_default=True,
              help="Periods written to the CSV.")
@click.option("--position-limit", help="|q| limit per joint: one number or n (rad or m).")
@click.option("--lower", help="Lower position limits (n numbers), with --upper.")
@click.option("--upper", help="Upper position limits (n numbers), with --lower.")
@click.option("--velocity-limit", help="|dq| limit: one number or n.")
@click.option("--acceleration-limit", help="|ddq| limit: one number or n.")
@click.option("--coefficients", type=click.Path(), callback=output_file,
              help="Also write the Fourier coefficients as JSON.")
@click.option("--params", "params_text", help="Free parameters: name=value,...")
@column_options
def excite(robot, output, harmonics, period, seed, starts, criterion, rate, periods,
           position_limit, lower, upper, velocity_limit, acceleration_limit, coefficients,
           params_text, rotor, friction, offset):
    """Write an excitation trajectory for identifying ROBOT."""
    import numpy as np
    from ..identification import excite as excite_trajectory, joint_limits
    model = load_model(robot)
    if getattr(model, "parameters", ()):
        model = model.substitute(parse_parameters(params_text, model))
    if (lower is None) != (upper is None):
        raise SymdynError("--lower and --upper go together")
    if position_limit is not None and lower is not None:
        raise SymdynError("give --position-limit or --lower/--upper, not both")
    if rate * period < 2 * harmonics + 1:
        raise SymdynError(f"--rate {rate:g} Hz gives {rate * period:.3g} samples per period of "
                          f"{period:g} s: at least {2 * harmonics + 1} are needed to resolve "
                          f"{harmonics} harmonics (rate > 2 x harmonics / period)")
    if rate * period * periods > MAX_SAMPLES:
        raise SymdynError(f"--rate x --period x --periods gives {rate * period * periods:.3g} "
                          f"samples; at most {MAX_SAMPLES} are written")
    n = model.dof
    limits = joint_limits(model, position=_numbers(position_limit, "--position-limit", n),
                          lower=_numbers(lower, "--lower", n), upper=_numbers(upper, "--upper", n),
                          velocity=_numbers(velocity_limit, "--velocity-limit", n),
                          acceleration=_numbers(acceleration_limit, "--acceleration-limit", n))
    click.echo(limits.describe())
    result = excite_trajectory(model, harmonics=harmonics, period=period, seed=seed,
                               limits=limits, criterion=criterion, starts=starts,
                               rotor=rotor, friction=friction, offset=offset)
    result.to_csv(output, rate=rate, periods=periods)
    trajectory = result.trajectory
    click.echo(f"{model.name}: {result.base.count} base parameters; condition number "
               f"{result.condition_number:.4g} over {result.samples} samples per period "
               f"({result.seconds:.1f} s)")
    click.echo("start and end at rest at q = "
               + " ".join(f"{x:.6f}" for x in trajectory.start()))
    click.echo(f"wrote {output} ({periods} x {period:g} s at {rate:g} Hz)")
    if coefficients:
        trajectory.to_json(coefficients)
        click.echo(f"wrote {coefficients}")
    sample = trajectory.sample(np.linspace(0, period, 2001))
    click.echo("peak |dq| = " + " ".join(f"{x:.4g}" for x in np.abs(sample[1]).max(axis=0)))
    if result.condition_number > POOR_CONDITION:
        click.echo(f"note: the condition number {result.condition_number:.3g} is very large: "
                   "the limits leave the trajectory too little motion to identify the base "
                   "parameters from it (widen --position-limit, --velocity-limit or "
                   "--acceleration-limit)", err=True)
