"""``symdyn emit``: C and numba modules (``--target all``), or a CasADi or JAX module, into
OUTPUT/<name>/, with operation counts."""
from __future__ import annotations

import json
from dataclasses import replace

import click

from ..codegen.backends import BACKENDS
from ..codegen.emission import emit as emit_code
from ..errors import SymdynError
from ..symbolic.derivation import derive as derive_equations
from ..symbolic.tree import baumgarte_gains
from .common import load_model, main, method_option, output_folder, robot_options


@main.command()
@click.argument("robot")
@robot_options
@click.option("--target", type=click.Choice([*BACKENDS, "all"]), default="all",
              show_default=True,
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
def emit(robot, target, out_dir, method, stats, contacts, task_frames, derivatives,
         baumgarte):
    """Emit C and numba (or CasADi, JAX) code for ROBOT into OUTPUT/<name>/."""
    model = load_model(robot)
    eom = derive_equations(model, method, show_progress=True)
    if contacts:
        if model.kind != "tree":
            raise SymdynError(f"{model.name}: --contacts is for kinematic trees (this is a "
                              f"{model.kind})")
        eom = replace(eom, contact_sets=tuple(contacts))
    if baumgarte is not None:
        if not contacts:
            raise SymdynError("--baumgarte applies to the contact sets of --contacts; give "
                              "--contacts FRAME,FRAME,...")
        eom = replace(eom, baumgarte=baumgarte_gains(baumgarte))
    if task_frames:
        if model.kind != "tree":
            raise SymdynError(f"{model.name}: --task-frames is for kinematic trees (this is "
                              f"a {model.kind})")
        eom = replace(eom, task_frames=tuple(name.strip() for text in task_frames
                                             for name in text.split(",") if name.strip()))
    if derivatives and model.kind == "tree":
        eom = replace(eom, derivatives=True)
    elif derivatives and model.kind != "manipulator":
        raise SymdynError(f"{model.name}: --derivatives is for kinematic trees and "
                          f"manipulators (this is a {model.kind})")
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
