"""``symdyn robots``: the bundled robots, one line each (``--names``: names only)."""
from __future__ import annotations

import click

from .. import registry
from .common import load_model, main


def describe_manipulator(robot) -> str:
    joints = "".join("R" if link.is_revolute else "P" for link in robot.links)
    parameters = f", {len(robot.parameters)} free parameters" if robot.parameters else ""
    if any(link.is_general for link in robot.links):
        frames = "joint frames (origin, axis)" if robot.convention == "general" else \
            f"{robot.convention} DH and joint frames"
    else:
        frames = f"{robot.convention} DH"
    mimics = len(robot.links) - robot.dof
    mimic = f", {mimics} mimic joint{'s' if mimics > 1 else ''}" if mimics else ""
    return f"{robot.dof} DOF {joints:<8s} {frames}{parameters}{mimic}"


def describe_quadrotor(quadrotor) -> str:
    return "quadrotor"


def describe_tree(tree) -> str:
    """One line: joints, base, nq / nv, branches, parents and frames of a tree."""
    joints = "".join("R" if link.is_revolute else "P" for link in tree.links)
    parents = ",".join(str(parent) for parent in tree.parents)
    frames = ", ".join(tree.frame_names) or "none"
    return (f"tree of {tree.dof} joints {joints} on a {tree.base} base "
            f"({tree.dof + 1} bodies, {len(tree.topology.leaves)} leaves), "
            f"nq = {tree.nq}, nv = {tree.nv}; parents {parents}; frames {frames}")


registry.register("manipulator", describe=describe_manipulator)
registry.register("tree", describe=describe_tree)
registry.register("quadrotor", describe=describe_quadrotor)


@main.command()
@click.option("--names", is_flag=True, help="Only the names, one per line.")
def robots(names):
    """List the bundled robots."""
    from ..io.bundled import bundled_robot_names
    for name in bundled_robot_names():
        if names:
            click.echo(name)
            continue
        model = load_model(name)
        click.echo(f"{name:<12s} {registry.slot(model, 'describe')(model)}")
