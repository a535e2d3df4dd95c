"""``symdyn convert``: write a robot (a URDF file, a robot file or a bundled name) as a
robot file in YAML, for instance to make parameters symbolic by editing it."""
from __future__ import annotations

from dataclasses import replace

import click

from .. import registry
from .._version import __version__
from ..errors import SymdynError
from .common import (load_model, main, output_file, robot_options, robot_options_given,
                     write_or_print)


def convert_manipulator(robot, general: bool) -> str:
    from ..io.robot_writer import robot_to_yaml
    from ..model.general_form import general_form
    """The robot-file text of a manipulator (in general joint frames if ``general``)."""
    if general:
        robot = general_form(robot)
    comment = (f"{robot.name}: converted by symdyn {__version__} from {robot.source}.\n"
               "Joint frames: origin {xyz, rpy} from the previous link frame, then the motion "
               "about\n'axis'; mass, com and inertia (about the com) in the link's own frame.")
    return robot_to_yaml(robot, comment)


def convert_tree(robot, general: bool) -> str:
    from ..io.robot_writer import tree_to_yaml
    """The tree-file text of a kinematic tree (always general joint frames)."""
    comment = (f"{robot.name}: converted by symdyn {__version__} from {robot.source}.\n"
               "A kinematic tree: each link's origin {xyz, rpy} is in its parent's frame "
               "(parent: base\nis the base body), then the motion about 'axis'; mass, com "
               "and inertia (about the com)\nin the link's own frame.")
    return tree_to_yaml(robot, comment)


registry.register("manipulator", convert=convert_manipulator)
registry.register("tree", convert=convert_tree)


@main.command()
@click.argument("robot")
@robot_options
@click.option("-o", "--output", type=click.Path(), callback=output_file,
              help="The robot file to write (default: print it).")
@click.option("--general", is_flag=True,
              help="Write DH rows as general joint frames (origin, axis) too.")
@click.option("--name", help="The robot's name in the file ([a-z][a-z0-9_]*).")
@click.option("--view", "view_path", type=click.Path(dir_okay=False),
              help="Also write the robot's 3-D view (an .html page, as symdyn show).")
def convert(robot, output, general, name, view_path):
    """Write ROBOT (e.g. arm.urdf --tip tool0) as a YAML robot file."""
    from ..io.reader import NAME_PATTERN
    from ..view import scene_of, write_view
    model = load_model(robot)
    if name is not None:
        if not NAME_PATTERN.match(name):
            raise SymdynError(f"--name: expected [a-z][a-z0-9_]*, got {name!r}")
        model = replace(model, name=name)
    text = registry.slot(model, "convert", "'convert'")(model, general)
    scene = scene_of(model) if view_path else None          # its errors before any writing
    write_or_print(text, output)
    if view_path:
        click.echo(f"wrote {write_view(scene, view_path)} (the robot as read; open it in a "
                   "browser)", err=True)
    elif output and registry.has_slot(model, "scene"):
        same = " (with the same --base, --tip, --lock)" if robot_options_given() else ""
        click.echo(f"see it in 3-D: symdyn show {robot} --open{same}", err=True)
