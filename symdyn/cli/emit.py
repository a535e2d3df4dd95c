"""``symdyn emit``: C and numba modules (``--target all``), or a CasADi or JAX module, into
OUTPUT/<name>/, with operation counts."""
from __future__ import annotations

import json

import click

from ..errors import SymdynError
from .common import (LateOption, fd_method_option, load_model, main, method_option,
                     output_folder, robot_options, with_emit_options)


def without_coulomb(model):
    """``model`` without Coulomb friction (``--no-coulomb``); one SymdynError for a model
    with no joints (a quadrotor)."""
    if not hasattr(model, "without_coulomb"):
        raise SymdynError(f"--no-coulomb: {model.name} is a {model.kind}, which has no "
                          f"joint friction")
    if not model.has_coulomb_friction:
        click.echo(f"symdyn: warning: --no-coulomb: {model.name} has no Coulomb friction",
                   err=True)
        return model
    return model.without_coulomb()


def _targets() -> dict:
    from ..codegen.backends import BACKENDS
    return {"type": click.Choice([*BACKENDS, "all"])}


@main.command()
@click.argument("robot")
@robot_options
@click.option("--target", cls=LateOption, late=_targets, default="all", show_default=True,
              help="all: C and numba; casadi and jax are emitted when named.")
@click.option("-o", "--output", "out_dir", default="generated", show_default=True,
              type=click.Path(), callback=output_folder,
              help="Folder; files go to OUTPUT/<name>/.")
@method_option
@click.option("--stats", is_flag=True, help="Print operation counts per function.")
@click.option("--contacts", multiple=True, metavar="FRAME,FRAME,...",
              help="A tree's contact set (point contacts; NAME:6d for a 6-D one) whose "
                   "constrained dynamics contact_dynamics_<frames> is emitted; repeat the "
                   "option for several sets.  Each set's impulse_dynamics_<frames> is "
                   "emitted with it.")
@click.option("--task-frames", "task_frames", multiple=True, metavar="FRAME,FRAME,...",
              help="A tree's frames whose task-space inertia task_space_inertia_<frame> "
                   "(Lambda 6x6 of the LOCAL Jacobian and J_bar nv x 6; NAME:3d for the "
                   "linear rows, 3x3) is emitted; none by default.")
@click.option("--derivatives", is_flag=True,
              help="A tree's dtau and dfd (Pinocchio's derivatives, the free flyer in its "
                   "tangent space) and, for each --contacts set, "
                   "contact_dynamics_derivatives_<frames>; a manipulator always has them.")
@click.option("--baumgarte", metavar="KP,KD", default=None,
              help="With --contacts: Baumgarte gains of every contact (Kp 1/s^2, Kd 1/s; "
                   "Pinocchio's m_baumgarte_parameters, LOCAL), added to the drift; Kp > 0 "
                   "makes the contact functions take an anchor (3 world coordinates per "
                   "point contact) and is refused on a 6-D contact.")
@fd_method_option
@click.option("--no-coulomb", "no_coulomb", is_flag=True,
              help="Leave out the joints' Coulomb friction Fc sign(dq) (a URDF's <dynamics "
                   "friction>), keeping the viscous Fv dq: sign(dq) has no derivative at "
                   "dq = 0, which gradient-based solvers (IPOPT through CasADi, jax.grad) "
                   "cannot cross.")
def emit(robot, target, out_dir, method, stats, contacts, task_frames, derivatives,
         baumgarte, fd_method, no_coulomb):
    """Emit C and numba (or CasADi, JAX) code for ROBOT into OUTPUT/<name>/."""
    from ..codegen.emission import emit as emit_code
    from ..symbolic.derivation import derive as derive_equations
    model = load_model(robot)
    if no_coulomb:
        model = without_coulomb(model)
    eom = derive_equations(model, method, show_progress=True)
    eom = with_emit_options(eom, model, contacts=contacts, task_frames=task_frames,
                            derivatives=derivatives, baumgarte=baumgarte,
                            fd_method=fd_method)
    paths = emit_code(eom, target, out_dir)
    for path in paths:
        click.echo(f"wrote {path}")
    if stats:
        manifest = json.loads((paths[0].parent / "manifest.json").read_text())
        click.echo(f"{'function':<10s}{'mul':>8s}{'add':>8s}{'div':>6s}{'calls':>7s}"
                   f"{'total':>8s}")
        for name, counts in manifest["operation_counts"].items():
            click.echo(f"{name:<10s}{counts['multiplications']:>8d}{counts['additions']:>8d}"
                       f"{counts['divisions']:>6d}{counts['functions']:>7d}"
                       f"{counts['total']:>8d}")
