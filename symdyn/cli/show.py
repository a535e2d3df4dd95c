"""``symdyn show``: a self-contained HTML page with the robot in 3-D at q (or a still
picture, drawn without a browser)."""
from __future__ import annotations

from pathlib import Path

import click

from ..errors import SymdynError, bounded_repr
from .common import load_model, main, parse_parameters, parse_vector, robot_options


@main.command()
@click.argument("robot")
@robot_options
@click.option("--q", "q_text", help="Joint positions (default 0); a quadrotor's x, y, z, "
                                    "phi, theta, psi.")
@click.option("-o", "--output", type=click.Path(dir_okay=False),
              help="The .html page (default ROBOT_view.html); .png, .pdf or .svg: a still "
                   "picture instead (matplotlib).")
@click.option("--mesh-path", "mesh_paths", multiple=True,
              type=click.Path(file_okay=False), help="Folder where package:// meshes of a "
              "URDF are found (PKG/... or ... under it); may be repeated.")
@click.option("--no-meshes", is_flag=True, help="Simple solids even where meshes are found.")
@click.option("--params", "params_text", help="Free parameters: name=value,...")
@click.option("--open", "open_page", is_flag=True, help="Open the page in the default browser.")
def show(robot, q_text, output, mesh_paths, no_meshes, params_text, open_page):
    """Show ROBOT in 3-D: links (URDF meshes where found, else solids), joint axes, frames,
    centres of mass, DH frames, joint sliders; offline, one file."""
    import numpy as np
    from ..view import (PICTURE_SUFFIXES, model_of, open_in_browser, scene_of, write_picture,
                        write_view)
    for folder in mesh_paths:
        if not Path(folder).is_dir():
            raise SymdynError(f"--mesh-path: no such folder {bounded_repr(folder)}")
    model = load_model(robot)
    parameters = parse_parameters(params_text, model) if model.parameter_names else None
    model = model_of(model, parameters)
    scene = scene_of(model, mesh_paths, meshes=not no_meshes)
    q = parse_vector(q_text, len(scene.coordinates), "--q")
    output = output or f"{model.name}_view.html"
    suffix = Path(output).suffix.lower()
    if suffix in PICTURE_SUFFIXES:
        if open_page:
            raise SymdynError("--open opens an .html page; -o names a picture")
        click.echo(f"wrote {write_picture(scene, output, np.asarray(q))}")
        return
    if suffix not in (".html", ".htm"):
        raise SymdynError(f"-o: expected an .html page or a {', '.join(PICTURE_SUFFIXES)} "
                          f"picture, got {bounded_repr(output)}")
    path = write_view(scene, output, q)
    meshes = sum(1 for s in scene.shapes if s.kind == "mesh")
    click.echo(f"wrote {path} ({model.name}: {len(scene.bodies)} bodies"
               + (f", {meshes} meshes" if meshes else ", simple solids") + ")")
    if open_page and not open_in_browser(path):
        click.echo(f"symdyn: no browser could be started; open {Path(path).resolve().as_uri()}",
                   err=True)
