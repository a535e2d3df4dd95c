"""``symdyn simulate``: a manipulator under zero/constant torque or computed torque; a
quadrotor flying an altitude and yaw step under LQR (each kind's scenario)."""
from __future__ import annotations

import shutil
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import click

from .. import registry
from ..errors import SymdynError, bounded_repr
from .common import (FINITE, POSITIVE, LateOption, emit_and_load, fd_method_option,
                     load_model, main, output_file, parse_numbers, parse_parameters,
                     parse_vector, refuse_tree_options, robot_options, robot_options_given)

if TYPE_CHECKING:
    import numpy as np
from .plots import plot_contact_trajectory, plot_flight, plot_trajectory, require_matplotlib

#: Most steps of one ``symdyn simulate`` run (t / dt): a step of the Python loop with the
#: generated functions costs about 0.15 ms, so this is some 15 s; the Python API's bound
#: is :data:`symdyn.sim.simulation.MAX_STEPS` (10x more), the batched C simulation faster.
CLI_MAX_STEPS = 100_000


def _checked_steps(t_end: float, dt: float) -> int:
    """t / dt, checked before anything is compiled or loaded."""
    from ..sim.simulation import step_count
    steps = step_count(t_end, dt)
    if steps > CLI_MAX_STEPS:
        raise SymdynError(f"--t / --dt = {t_end:g} / {dt:g} is {steps:.3g} steps; the simulate "
                          f"command takes at most {CLI_MAX_STEPS:,} (some 15 s): use a larger "
                          "--dt or a shorter --t, or symdyn.sim.simulate from Python")
    return steps


def write_motion(model, t, coordinates, path, parameters=None) -> None:
    """``--animate``: the motion as a page with a timeline or an MP4/GIF (symdyn.view)."""
    from ..view import Motion, model_of, scene_of, write_animation
    scene = scene_of(model_of(model, parameters or None))
    click.echo(f"wrote {write_animation(scene, Motion(t, coordinates), path)}")


def simulate_manipulator(robot, name, options) -> None:
    import numpy as np
    from ..runtime import load
    from ..sim import computed_torque, quintic_reference, simulate as run_simulation
    n = robot.dof
    q0 = parse_vector(options["q0_text"], n, "--q0")
    dq0 = parse_vector(options["dq0_text"], n, "--dq0")
    tau_text = options["tau_text"]
    values = parse_numbers(tau_text, "--tau", (1, n)) if tau_text else [0.0]
    parameters = parse_parameters(options["params_text"], robot)
    backend, t_end, dt, method = (options["backend"], options["t_end"], options["dt"],
                                  options["method"])
    _checked_steps(t_end, dt)
    dynamics = load(name, backend=backend)
    vector = [parameters[p] for p in dynamics.param_names] or None
    if options["controller"] == "ctc":
        if options["target_text"] is None:
            raise SymdynError("--controller ctc needs --target")
        target = parse_vector(options["target_text"], n, "--target")
        reference = quintic_reference(q0, target, t_end / 2)
        torque = computed_torque(dynamics, reference, params=vector)
    else:
        torque = np.array(values * (n if len(values) == 1 else 1), dtype=float)
        reference = None
    trajectory = run_simulation(dynamics, q0, dq0, torque, t_end, dt, method, params=vector,
                                show_progress=True)
    residual = float(np.abs(trajectory.energy_residual).max())
    click.echo(f"{robot.name}: {len(trajectory.t) - 1} {method} steps of {dt:g} s "
               f"({backend} backend)")
    click.echo("final q  = " + " ".join(f"{x: .6f}" for x in trajectory.q[-1]))
    click.echo("final dq = " + " ".join(f"{x: .6f}" for x in trajectory.dq[-1]))
    click.echo(f"energy balance |E - E0 - W| <= {residual:.3e} J")
    if reference is not None:
        errors = [np.abs(reference(t)[0] - q).max() for t, q in zip(trajectory.t, trajectory.q)]
        click.echo(f"tracking error at the end {errors[-1]:.3e}, max {max(errors):.3e}")
    _write_outputs(trajectory, options, plot_trajectory,
                   f"{robot.name}: {method}, dt = {dt:g} s",
                   motion=(robot, trajectory.t, trajectory.q, parameters))


def simulate_quadrotor(quadrotor, name, options) -> None:
    from ..runtime import load
    from ..sim import step_scenario
    parameters = parse_parameters(options["params_text"], quadrotor)
    backend, t_end, dt = options["backend"], options["t_end"], options["dt"]
    climb, yaw = options["climb"], options["yaw"]
    _checked_steps(t_end, dt)
    dynamics = load(name, backend=backend)
    vector = [parameters[p] for p in dynamics.param_names] or None
    flight = step_scenario(dynamics, t_end, dt, climb, yaw, params=vector)
    final = flight.x[-1]
    click.echo(f"{quadrotor.name}: {len(flight.t) - 1} RK4 steps of {dt:g} s under LQR "
               f"({backend} backend); hover speed {dynamics.hover(params=vector)[0]:.1f} rad/s")
    click.echo(f"final position {final[0]: .4f} {final[1]: .4f} {final[2]: .4f} m, "
               f"yaw {final[5]: .4f} rad (targets z = {climb:g}, yaw = {yaw:g})")
    click.echo(f"rotor speeds {flight.u.min():.0f} .. {flight.u.max():.0f} rad/s")
    # the base moves: position and ZYX angles
    _write_outputs(flight, options, plot_flight,
                   f"{quadrotor.name}: altitude and yaw steps, LQR",
                   motion=(quadrotor, flight.t, flight.x[:, :6], parameters))


def _tree_torque(text, nq_joints: int, nv: int) -> np.ndarray:
    """``--tau`` of a tree: one value for every joint, the joints' values, or nv values
    (a floating base's wrench in the base frame first); a free base gets no wrench."""
    import numpy as np
    base = nv - nq_joints
    counts = sorted({1, nq_joints, nv})
    values = parse_numbers(text, "--tau", counts) if text else [0.0]
    torque = np.zeros(nv)
    if len(values) == nv:
        torque[:] = values
    else:
        torque[base:] = values
    return torque


def simulate_tree_model(robot, name, options) -> None:
    """A tree read from a robot file (``--floating`` and the other options), emitted into a
    temporary folder (with ``--contacts``' set) and simulated by :func:`_simulate_tree`."""
    _checked_tree_options(options)
    contacts = (options.get("contacts"),) if options.get("contacts") else ()
    with tempfile.TemporaryDirectory(prefix="symdyn-simulate-") as work:
        # emitted from the tree as read (--floating and the other options), not by name
        dynamics, _ = emit_and_load(robot, work, options["backend"], contacts,
                                    options.get("baumgarte"),
                                    fd_method=options.get("fd_method"))
        _simulate_tree(dynamics, robot.name, options)


def simulate_folder(folder: Path, options) -> None:
    """A tree module emitted before (``symdyn emit``: the folder holding its
    ``manifest.json``), loaded as it is and simulated by :func:`_simulate_tree`."""
    from ..runtime import load
    from ..runtime.manifest import read_manifest
    from ..runtime.tree_dynamics import contact_function_name
    if robot_options_given():
        raise SymdynError(f"{folder}: --floating, --tip and the other robot-file options "
                          "apply to robot files, not to a generated folder")
    manifest = read_manifest(folder)
    kind = manifest.get("kind", "manipulator")
    if kind != "tree":
        raise SymdynError(f"{folder}: a generated folder is simulated for trees only (this "
                          f"is a {kind}'s); give the robot's name or file instead")
    contacts, emitted = options.get("contacts"), manifest.get("contact_sets", {})
    if contacts and contact_function_name(contacts) not in emitted.values():
        raise SymdynError(f"{folder}: emitted without the contact set {contacts!r}; its sets: "
                          + ("; ".join(emitted) or "none")
                          + f" (symdyn emit ROBOT --contacts {contacts} adds it)")
    _checked_tree_options(options)
    fd_method, emitted_method = options.get("fd_method"), manifest.get("fd_method")
    if fd_method not in (None, "auto", emitted_method):
        raise SymdynError(f"{folder}: --fd-method {fd_method}: its fd was emitted by "
                          f"{emitted_method} (symdyn emit ROBOT --fd-method {fd_method} "
                          "emits it so)")
    gains = options.get("baumgarte")
    emitted_gains = manifest.get("baumgarte", {"Kp": 0.0, "Kd": 0.0})
    if gains is not None and gains != (emitted_gains["Kp"], emitted_gains["Kd"]):
        raise SymdynError(f"{folder}: --baumgarte {gains[0]:g},{gains[1]:g}: its contact "
                          f"dynamics were emitted with Kp = {emitted_gains['Kp']:g}, Kd = "
                          f"{emitted_gains['Kd']:g} (symdyn emit ROBOT --contacts SET "
                          "--baumgarte KP,KD sets them)")
    _simulate_tree(load(folder, backend=options["backend"]), folder.name, options)


def _checked_tree_options(options) -> None:
    """What a tree's simulation refuses, said before anything is emitted or compiled."""
    from ..sim.tree import TREE_METHODS
    if options["animate"]:
        raise SymdynError("--animate is not supported for trees yet")
    if options["method"] not in TREE_METHODS:
        raise SymdynError(f"--method {options['method']}: a tree is simulated with "
                          + " or ".join(TREE_METHODS))
    if options["controller"] != "none":
        raise SymdynError("--controller ctc is not supported for trees yet")
    if options.get("baumgarte") is not None and not options.get("contacts"):
        raise SymdynError("--baumgarte applies to --contacts' set; give --contacts "
                          "FRAME,FRAME,...")
    _checked_steps(options["t_end"], options["dt"])


def _simulate_tree(dynamics, name: str, options) -> None:
    """A loaded tree module from ``--q0`` (nq: a floating base's position and quaternion x
    y z w first; default the neutral configuration) and ``--dq0`` (nv) under constant
    ``--tau``, integrated on the quaternion, with ``--contacts`` held where given; prints
    the energy balance, the quaternion's norm, for a free-floating tree the drift of the
    momentum about the centre of mass, and with contacts their forces and drift."""
    import numpy as np
    from ..runtime.configuration import neutral
    from ..sim.contacts import simulate_contacts
    from ..sim.tree import momentum, simulate_tree
    nq, nv = dynamics.nq, dynamics.nv
    floating = nq == nv + 1
    dof = nv - 6 if floating else nv
    q0 = (neutral(dof, floating) if options["q0_text"] is None
          else parse_vector(options["q0_text"], nq, "--q0"))
    dq0 = parse_vector(options["dq0_text"], nv, "--dq0")
    torque = _tree_torque(options["tau_text"], dof, nv)
    backend, t_end, dt, method = (options["backend"], options["t_end"], options["dt"],
                                  options["method"])
    contacts = options.get("contacts")
    if contacts:
        trajectory = simulate_contacts(dynamics, contacts, q0, dq0, torque, t_end, dt, method,
                                       show_progress=True)
    else:
        trajectory = simulate_tree(dynamics, q0, dq0, torque, t_end, dt, method,
                                   show_progress=True)
    free = floating and not contacts and not np.any(torque)
    if free:
        momenta = [momentum(dynamics, trajectory.q[k], trajectory.dq[k])[1] for k in (0, -1)]
    residual = float(np.abs(trajectory.energy_residual).max())
    click.echo(f"{name}: {len(trajectory.t) - 1} {method} steps of {dt:g} s "
               f"({backend} backend, nq = {nq}, nv = {nv}"
               f"{', floating base' if floating else ''}"
               f"{', contacts ' + contacts if contacts else ''})")
    click.echo("final q = " + " ".join(f"{x: .6f}" for x in trajectory.q[-1]))
    click.echo("final v = " + " ".join(f"{x: .6f}" for x in trajectory.dq[-1]))
    click.echo(f"energy balance |E - E0 - W| <= {residual:.3e} J")
    if floating:
        norms = np.linalg.norm(trajectory.q[:, 3:7], axis=1)
        click.echo(f"quaternion norm: max |1 - |quat|| = {np.abs(norms - 1).max():.1e}")
    if free:
        first, last = momenta
        click.echo(f"angular momentum about the centre of mass: {np.linalg.norm(first):.6g}"
                   f" N m s, drift {np.linalg.norm(last - first):.3e}")
    if contacts:
        _echo_contacts(trajectory, dynamics)
    plot = plot_contact_trajectory if contacts else plot_trajectory
    _write_outputs(trajectory, options, plot, f"{name}: {method}, dt = {dt:g} s", motion=())


def _echo_contacts(trajectory, dynamics) -> None:
    """Each contact's force in world axes (its range over the run) and the drift of the
    contact frames, which the acceleration-level constraint does not correct without the
    module's Baumgarte gains."""
    import numpy as np
    normal = trajectory.normal_forces
    world = trajectory.world_forces
    start = 0
    for index, (frame, kind) in enumerate(trajectory.contacts):
        force = world[:, start:start + 3]
        start += 6 if kind == "6d" else 3
        tangential = np.linalg.norm(force[:, :2], axis=1)
        click.echo(f"contact {frame} ({kind}): world z force {normal[:, index].min():.4g} .. "
                   f"{normal[:, index].max():.4g} N, tangential up to {tangential.max():.4g} N")
    drift = trajectory.position_drift
    worst = int(np.argmax(drift[-1]))
    gains = dynamics.baumgarte
    held = (f"Baumgarte Kp = {gains[0]:g}, Kd = {gains[1]:g}" if any(gains)
            else "held by acceleration only, uncorrected")
    click.echo(f"contact drift ({held}): max |p - p0| = "
               f"{drift.max():.3e} m (at the end {drift[-1].max():.3e} m, "
               f"{trajectory.contacts[worst][0]})")
    six = [index for index, (_, kind) in enumerate(trajectory.contacts) if kind == "6d"]
    if six:
        click.echo(f"6-D contacts' orientation drift: max "
                   f"{trajectory.orientation_drift[:, six].max():.3e} rad")


def _write_outputs(result, options, plot, title: str, motion: tuple) -> None:
    """The CSV (``--output``), the plot (``--plot``) and the animation (``--animate``) of a
    simulation, where asked for; ``motion`` is ``(model, times, positions, parameters)``."""
    if options["output"]:
        result.to_csv(options["output"])
        click.echo(f"wrote {options['output']}")
    if options["plot_path"]:
        plot(result, options["plot_path"], title)
        click.echo(f"wrote {options['plot_path']}")
    if options["animate"]:
        model, times, positions, parameters = motion
        write_motion(model, times, positions, options["animate"], parameters)


registry.register("manipulator", simulate=simulate_manipulator)
registry.register("quadrotor", simulate=simulate_quadrotor)
registry.register("tree", simulate=simulate_tree_model)


def _methods() -> dict:
    from ..sim import METHODS
    return {"type": click.Choice(METHODS)}


def _backends() -> dict:
    from ..runtime import BACKENDS
    return {"type": click.Choice(BACKENDS)}


def _gains(context, parameter, value):
    """``--baumgarte KP,KD`` as (Kp, Kd) (:func:`symdyn.symbolic.tree.baumgarte_gains`)."""
    from ..symbolic.tree import baumgarte_gains
    return None if value is None else baumgarte_gains(value)


@main.command()
@click.argument("robot")
@robot_options
@click.option("--q0", "q0_text", help="Initial joint positions (default 0).")
@click.option("--dq0", "dq0_text", help="Initial joint velocities (default 0).")
@click.option("--tau", "tau_text", default="0", show_default=True,
              help="Constant joint torques: one value for all joints or n values.")
@click.option("--t", "t_end", type=POSITIVE, default=5.0, show_default=True,
              help="Duration (s); at most 100,000 steps of --dt.")
@click.option("--dt", type=POSITIVE, default=1e-3, show_default=True, help="Step (s).")
@click.option("--method", cls=LateOption, late=_methods, default="rk4", show_default=True)
@click.option("--backend", cls=LateOption, late=_backends, default="c", show_default=True)
@click.option("--controller", type=click.Choice(["none", "ctc"]), default="none",
              show_default=True, help="ctc: computed torque along a quintic to --target.")
@click.option("--target", "target_text", help="ctc goal positions (reached at t/2).")
@click.option("--params", "params_text", help="Free parameters: name=value,...")
@click.option("-o", "--output", type=click.Path(), callback=output_file,
              help="Trajectory CSV.")
@click.option("--plot", "plot_path", type=click.Path(), callback=output_file,
              help="PNG of q, dq, tau against time (needs matplotlib).")
@click.option("--animate", type=click.Path(dir_okay=False),
              help="The motion in 3-D: .html (the viewer with a timeline), .mp4 (needs "
                   "ffmpeg) or .gif (matplotlib).")
@click.option("--climb", type=FINITE, default=1.0, show_default=True,
              help="Quadrotors: altitude step (m) at t = 0.5 s.")
@click.option("--yaw", type=FINITE, default=0.5, show_default=True,
              help="Quadrotors: heading step (rad) at t/2.")
@click.option("--contacts", metavar="FRAME,FRAME,...",
              help="Trees: hold this contact set (point contacts; NAME:6d for a 6-D one), "
                   "integrating its contact_dynamics; a generated folder must have it.")
@click.option("--baumgarte", metavar="KP,KD", callback=_gains,
              help="Trees, with --contacts: Baumgarte gains (Kp 1/s^2, Kd 1/s) that correct "
                   "the contacts' drift, the anchors their positions at t = 0 (a generated "
                   "folder: its emitted gains).")
@fd_method_option
def simulate(robot, plot_path, **options):
    """Simulate ROBOT (a robot name or file, or a tree's generated folder) with its
    generated code: zero/constant torque or computed torque; a quadrotor flies an altitude
    and yaw step under LQR; a tree may be held at a contact set."""
    animate = options["animate"]
    if animate and Path(animate).suffix.lower() not in (".html", ".htm", ".mp4", ".gif"):
        raise SymdynError(f"--animate: expected a .html, .mp4 or .gif file, got "
                          f"{bounded_repr(animate)}")
    if animate and Path(animate).suffix.lower() == ".mp4" and shutil.which("ffmpeg") is None:
        raise SymdynError("--animate .mp4 needs ffmpeg (Debian: apt-get install ffmpeg); "
                          ".gif and .html need nothing more")
    if plot_path:
        require_matplotlib()
    folder = Path(robot)
    if folder.is_dir() and (folder / "manifest.json").is_file():
        simulate_folder(folder, dict(options, plot_path=plot_path))
        return
    model = load_model(robot)
    refuse_tree_options(model, contacts=options.get("contacts"),
                        fd_method=options.get("fd_method"))
    registry.slot(model, "simulate", "'simulate'")(model, robot, dict(options,
                                                                     plot_path=plot_path))
