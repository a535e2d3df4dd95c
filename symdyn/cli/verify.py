"""``symdyn verify``: every check of a model (exit 1 if one fails)."""
from __future__ import annotations

import click

from ..errors import CheckFailed
from .common import POSITIVE, Count, load_model, main, robot_options


@main.command()
@click.argument("robot")
@robot_options
@click.option("--states", "--count", "states", type=Count(1, 10_000), default=5,
              show_default=True, help="Random states to test (1 to 10000).")
@click.option("--seed", type=Count(0, 2**32 - 1), default=0, show_default=True)
@click.option("--tolerance", type=POSITIVE, default=1e-9, show_default=True)
@click.option("--backends/--no-backends", default=True, show_default=True,
              help="Also emit, compile and check the C and numba modules.")
def verify(robot, states, seed, tolerance, backends):
    """Cross-check the three derivations, the numeric RNEA, the identities of dynamics and
    the generated C and numba code (a tree: its programs and modules against the numeric
    reference, Pinocchio when installed, and the identities)."""
    from ..checks.suite import verify as verify_model
    model = load_model(robot)
    checks = verify_model(model, count=states, seed=seed, tolerance=tolerance,
                          backends=backends, show_progress=True)
    for check in checks:
        click.echo(check.line())
    failed = [c for c in checks if not c.passed]
    click.echo(f"{len(checks) - len(failed)} passed, {len(failed)} failed")
    if failed:
        raise CheckFailed(f"{len(failed)} of {len(checks)} checks failed for {model.name}")
