"""The functions emitted for a kinematic tree (model kind ``tree``), and what its manifest
adds.

Inputs in Pinocchio's conventions: ``q`` (nq), ``v``, ``a``, ``tau`` (nv); see
:mod:`symdyn.symbolic.tree`.  Every function is a straight-line program over the tree
(:mod:`symdyn.programs.tree_dynamics`, :mod:`symdyn.programs.tree_kinematics`):

======================  =========  ========================================================
function                inputs     output
======================  =========  ========================================================
``M``                   q          (nv, nv) joint-space inertia (CRBA; branch zeros exact)
``h``                   q, v       (nv,) C(q, v) v + g(q) + friction
``g``                   q          (nv,) gravity
``tau``                 q, v, a    (nv,) RNEA (floating: first six the base wrench)
``fd``                  q, v, tau  (nv,) M^-1 (tau - h), sparse L^T D L of M or ABA (cheaper)
``fk``                  q          4x4 world placement per frame (one part per frame)
``jacobian_local``      q          6 x nv per Jacobian frame, in the frame (Pinocchio LOCAL)
``jacobian_world``      q          6 x nv per Jacobian frame, LOCAL_WORLD_ALIGNED
``drift_local``         q, v       6 per Jacobian frame: classical acceleration at a = 0
``drift_world``         q, v       the same in world-aligned axes
``com``                 q          (3,) centre of mass, world
``com_jacobian``        q          (3, nv)
``centroidal_map``      q          (6, nv) A_G: momentum about the CoM, world axes (floating)
``centroidal_drift``    q, v       (6,) A'_G v, the momentum rate at a = 0, no gravity
``centroidal_inertia``  q          (6, 6) I_G, world axes about the CoM (floating)
``contact_dynamics_*``  q, v, tau  parts ``acceleration`` (nv), ``forces`` (m) per set
                        (anchor)   (``anchor``: 3 k world coordinates, with Baumgarte Kp > 0)
``impulse_dynamics_*``  q, v       parts ``velocity`` (nv) after the impact, ``impulses``
                                   (m) per set (restitution 0; v: the velocity before)
``task_space_*``        q          ``task_space_inertia_<frame>``: parts ``inertia`` Lambda
                                   (m, m), ``inverse`` J_bar (nv, m) per task frame (m = 6,
                                   or 3 for ``NAME:3d``)
``rotor_forces``        q, u       (nv,) sum_i J_i^T w_i of the rotors (only with rotors)
``fd_rotors``           q, v,      (nv,) M^-1 (tau + rotor_forces - h) (only with rotors;
                        tau, u     inputs q, v, tau, u)
``dtau``                q, v, a    parts ``dtau_dq``, ``dtau_dv`` (nv, nv) (when asked)
``dfd``                 q, v, tau  parts ``ddq`` (nv,), ``ddq_dq``, ``ddq_dv``, ``ddq_dtau``
                                   (nv, nv) (when asked)
``contact_dynamics_     q, v, tau  parts ``acceleration``, ``forces``, ``ddq_dq``, ``ddq_dv``,
derivatives_*``                    ``ddq_dtau`` (nv, nv), ``dlambda_dq``, ``dlambda_dv``,
                                   ``dlambda_dtau`` (m, nv) per set (with ``dtau``)
======================  =========  ========================================================

``dtau`` and ``dfd`` (``derive_tree(robot, derivatives=True)``, ``symdyn emit
--derivatives``; :mod:`symdyn.programs.tree_derivatives`) are Pinocchio's
``computeRNEADerivatives`` and ``computeABADerivatives`` with a manipulator's part names:
the derivative with respect to q in the tangent space of ``integrate`` (nv columns; a free
flyer's are its twist in the base frame), dtau/da = M and ddq_dtau = M^-1; friction as in
``tau`` and ``h`` (viscous on dtau_dv's diagonal, Coulomb's sign with derivative zero).
They go into the ``derivatives`` translation unit, compiled after the core; they are not
emitted by default because on Solo12 they take several times the emission of every other
function together (dtau about 7 times tau's operations, dfd about 6 times fd's; the C
units about 130 s of compiler CPU, numba's first call about 200 s).

One ``contact_dynamics_<frames>`` per contact set of ``equations.contact_sets``
(``derive_tree(robot, contacts=...)``; :mod:`symdyn.programs.tree_contacts`): the exact
KKT solve of Pinocchio's ``constraintDynamics`` (LOCAL contacts, mu = 0), with the
Baumgarte gains ``equations.baumgarte`` (Kp, Kd) of every contact (manifest ``baumgarte``;
Kp > 0 adds the input ``anchor``, 3 world coordinates per point contact; a 6-D contact
with Kp > 0 is refused).  The manifest's ``contact_sets`` maps each set's text to its
function.  Each set also has its
``impulse_dynamics_<frames>`` (Pinocchio's ``impulseDynamics``, LOCAL, r_coeff = 0,
mu = 0; manifest ``impulse_sets``).  One ``task_space_inertia_<frame>`` (``_3d`` after a
point's) per frame of ``equations.task_frames`` (none by default; manifest
``task_frames``): Lambda = (J M^-1 J^T)^-1 and J_bar = M^-1 J^T Lambda of the frame's
LOCAL Jacobian J (all six rows, or the three linear ones), M^-1 J^T by solves of the
tree-sparse L^T D L (no explicit inverse).

With the derivatives, each contact set also gets its
``contact_dynamics_derivatives_<frames>`` (manifest ``contact_derivative_sets``;
:mod:`symdyn.programs.tree_contact_derivatives`): Pinocchio's
``computeConstraintDynamicsDerivatives`` (LOCAL contacts, mu = 0, the free flyer in the
tangent space), in translation units of its own (``NAME_<function>.c`` and its blocked
twin), compiled after the core beside the ``derivatives`` unit.

``u`` are the rotor speeds omega_i (rad/s), one per rotor (:mod:`symdyn.model.rotor`,
:mod:`symdyn.programs.tree_rotors`); a tree without rotors emits neither function.

The Jacobian frames are ``equations.jacobian_frames`` (chosen when the tree is derived),
by default the frames on leaf bodies (:func:`symdyn.programs.tree_kinematics.leaf_frames`).
``fd`` is one straight-line program: M and h, then the tree-sparse L^T D L factorisation
and solve (:mod:`symdyn.programs.tree_factorisation`), so its cost grows with the sum of
the squared depths, not nv^3; or the articulated-body algorithm
(:mod:`symdyn.programs.tree_articulated`), linear in the bodies, whichever has fewer
operations (:mod:`symdyn.codegen.tree_forward_dynamics`; manifest ``fd_method``); neither
checks that M is positive definite.
"""
from __future__ import annotations

from dataclasses import replace

import sympy

from ..errors import SymdynError
from ..programs.program import Program, value_numbered
from ..programs.tree_dynamics import crba_program, rnea_program
from ..programs.tree_factorisation import ltdl_solve_program
from ..programs.tree_bodies import tree_bodies
from ..programs.tree_rotors import rotor_forces_program
from ..programs.tree_contacts import (check_baumgarte, contact_dynamics_program,
                                      impulse_dynamics_program, task_space_inertia_program)
from ..programs.tree_derivatives import (tree_forward_dynamics_derivatives_program,
                                         tree_torque_derivatives_program)
from ..programs.tree_contact_derivatives import contact_dynamics_derivatives_program
from ..runtime.tree_dynamics import (contact_derivatives_function_name,
                                     contact_function_name, contact_set, frame_identifier,
                                     impulse_function_name, task_frame,
                                     task_space_function_name)
from ..programs.tree_centroidal import (centroidal_drift_program, centroidal_inertia_program,
                                        centroidal_map_program)
from ..programs.tree_kinematics import (WorldPlacements, com_jacobian_program, com_program,
                                        drift_program, jacobians_program, leaf_frames,
                                        placements_program)
from .functions import OWN_UNIT, FunctionSpec, layout_text
from .tree_forward_dynamics import forward_dynamics_spec



def jacobian_frames(equations) -> tuple:
    """The frames whose Jacobians and drifts are emitted: ``equations.jacobian_frames``,
    or the frames on leaf bodies."""
    return tuple(equations.jacobian_frames) or leaf_frames(equations.robot)


def _part_names(robot, names) -> tuple:
    """The part names of frames (:func:`~symdyn.runtime.tree_dynamics.frame_identifier`);
    one SymdynError where two frames would share one."""
    parts = tuple(frame_identifier(name) for name in names)
    for index, part in enumerate(parts):
        first = parts.index(part)
        if first != index:
            raise SymdynError(f"{robot.name}: frames {names[first]!r} and {names[index]!r} "
                              f"would both be named {part!r} in the generated code; rename "
                              "one")
    return parts


def _flat(parts) -> tuple:
    return tuple(sympy.sympify(entry) for part in parts for entry in part)


def _parts_spec(robot, name, inputs, parts, shape, description, program, frames):
    """A flat output of one part per frame, named by :func:`_part_names` (labelled by the
    frames' own names where those differ)."""
    names = _part_names(robot, frames)
    parts_layout = tuple((part, shape) for part in names)
    size = len(names) * _size(shape)
    return FunctionSpec(name, inputs, (size,), _flat(parts),
                        f"{description}; out: " + layout_text(parts_layout),
                        assignments=tuple(program.assignments), outputs=parts_layout,
                        labels=tuple(frames) if names != tuple(frames) else ())


def _size(shape) -> int:
    total = 1
    for extent in shape:
        total *= extent
    return total


def tree_functions(equations) -> list[FunctionSpec]:
    """The functions emitted for a tree (the module docstring's table), each with the
    input sizes nq / nv."""
    robot = equations.robot
    _checked_baumgarte(equations)
    q, v, a = equations.q, equations.v, equations.a
    nv = robot.nv
    zeros = [sympy.Integer(0)] * nv
    reserved = [*q, *v, *a, *equations.tau, *equations.params]
    mass_program, mass_matrix = crba_program(robot, q, Program("wm", reserved))
    bias_program, bias = rnea_program(robot, q, v, zeros, program=Program("wh", reserved))
    gravity_steps, gravity = rnea_program(robot, q, zeros, zeros, with_friction=False,
                                          program=Program("wg", reserved))
    torque_program, torque = rnea_program(robot, q, v, a, program=Program("wt", reserved))
    specs = [
        FunctionSpec("M", ("q",), (nv, nv), tuple(mass_matrix),
                     "joint-space inertia matrix M(q) (CRBA; entries of different branches "
                     "are exact zeros), (nv, nv)",
                     assignments=tuple(mass_program.assignments), zero_filled=True),
        FunctionSpec("h", ("q", "v"), (nv,), tuple(bias),
                     "bias forces h = C(q, v) v + g(q) + friction, (nv,)",
                     assignments=tuple(bias_program.assignments)),
        FunctionSpec("g", ("q",), (nv,), tuple(gravity), "gravity forces g(q), (nv,)",
                     assignments=tuple(gravity_steps.assignments)),
        FunctionSpec("tau", ("q", "v", "a"), (nv,), tuple(torque),
                     "inverse dynamics tau = M a + h (RNEA; a floating base's first six "
                     "entries are its wrench in the base frame), (nv,), N / N m",
                     assignments=tuple(torque_program.assignments)),
        forward_dynamics_spec(equations, reserved, (mass_program, mass_matrix),
                              (bias_program, bias)),
    ]
    specs += _kinematic_functions(equations, reserved)
    specs += _centroidal_functions(equations, reserved, mass_program, mass_matrix)
    specs += _contact_functions(equations, reserved)
    specs += _impulse_functions(equations, reserved)
    specs += _task_space_functions(equations, reserved)
    if equations.derivatives:
        specs += _derivative_functions(equations, reserved, (mass_program, mass_matrix),
                                       (bias_program, bias))
        specs += _contact_derivative_functions(equations, reserved)
    if robot.rotors:
        specs += _rotor_functions(equations, reserved, (mass_program, mass_matrix),
                                  (bias_program, bias))
    sizes = {"q": robot.nq, "v": nv, "a": nv, "tau": nv, "u": len(robot.rotors)}
    return [_sized(spec, sizes) for spec in specs]


def _sized(spec, sizes):
    """The spec with one size per input (its own where it has them: a contact set's
    ``anchor``), compact."""
    return replace(spec, sizes=spec.sizes or tuple(sizes[name] for name in spec.inputs),
                   compact=True)


def _kinematic_functions(equations, reserved) -> list[FunctionSpec]:
    """fk, the Jacobians, the drifts and the centre of mass: one program (each function
    keeps only the assignments it needs), with the world placements built once."""
    robot = equations.robot
    q, v = equations.q, equations.v
    nv = robot.nv
    program = Program("wk", reserved)
    world = WorldPlacements(program, robot, tree_bodies(robot, q))
    specs = []
    if robot.frames:
        names = tuple(robot.frame_names)
        _, poses = placements_program(robot, q, program=program, world=world)
        specs.append(_parts_spec(robot, "fk", ("q",), poses, (4, 4),
                                 "world placement of each named frame, 4x4 row-major, m",
                                 program, names))
    chosen = jacobian_frames(equations)
    if chosen:
        names = tuple(chosen)
        for local, suffix, axes in ((True, "local", "in the frame's axes (LOCAL)"),
                                    (False, "world", "in world axes at the frame's origin "
                                                     "(LOCAL_WORLD_ALIGNED)")):
            _, jacobians = jacobians_program(robot, q, names, local, program, world)
            specs.append(_parts_spec(
                robot, f"jacobian_{suffix}", ("q",), jacobians, (6, nv),
                f"frame Jacobians (v, w) = J v {axes}, (6, nv) row-major", program, names))
        for local, suffix, axes in ((True, "local", "in the frame's axes"),
                                    (False, "world", "in world-aligned axes")):
            _, drifts = drift_program(robot, q, v, names, local, program, world)
            specs.append(_parts_spec(
                robot, f"drift_{suffix}", ("q", "v"), drifts, (6,),
                f"frame drift: classical acceleration (linear, angular) at a = 0, {axes}, "
                "(6,)", program, names))
    _, center = com_program(robot, q, program, world)
    specs.append(FunctionSpec("com", ("q",), (3,), _flat([center]),
                              "centre of mass in the world, (3,), m",
                              assignments=tuple(program.assignments)))
    _, jacobian = com_jacobian_program(robot, q, program, world)
    specs.append(FunctionSpec("com_jacobian", ("q",), (3, nv), _flat([jacobian]),
                              "Jacobian of the centre of mass, world axes, (3, nv)",
                              assignments=tuple(program.assignments)))
    return specs


def _rotor_functions(equations, reserved, mass, bias) -> list[FunctionSpec]:
    """``rotor_forces(q, u)`` and ``fd_rotors(q, v, tau, u)`` of a tree with rotors: the
    rotors' generalised force, and fd with it added to tau (M and h as ``fd``'s)."""
    robot, nv = equations.robot, equations.robot.nv
    (mass_program, mass_matrix), (bias_program, bias_forces) = mass, bias
    reserved = [*reserved, *equations.u]
    rotor_program, rotor_forces = rotor_forces_program(robot, equations.q, equations.u,
                                                       Program("wr", reserved))
    solve_program = Program("wu", reserved)
    acceleration = ltdl_solve_program(
        robot, mass_matrix,
        [t + r - b for t, r, b in zip(equations.tau, rotor_forces, bias_forces)],
        solve_program)
    return [
        FunctionSpec("rotor_forces", ("q", "u"), (nv,), tuple(rotor_forces),
                     "generalised force of the rotors sum_i J_i^T w_i at rotor speeds u "
                     "(rad/s; thrust k_f u^2, drag moment -spin k_m u^2 about each axis), "
                     "(nv,), N / N m", assignments=tuple(rotor_program.assignments)),
        FunctionSpec("fd_rotors", ("q", "v", "tau", "u"), (nv,), tuple(acceleration),
                     "forward dynamics a = M^-1 (tau + rotor_forces(q, u) - h), u the rotor "
                     "speeds (rad/s), (nv,)",
                     assignments=tuple(mass_program.assignments + bias_program.assignments
                                       + rotor_program.assignments
                                       + solve_program.assignments)),
    ]


def _centroidal_functions(equations, reserved, mass_program, mass_matrix) -> list:
    """centroidal_map, centroidal_drift, centroidal_inertia of a floating base (none for a
    fixed one), from the base rows of M (:mod:`symdyn.programs.tree_centroidal`)."""
    robot = equations.robot
    if not robot.floating:
        return []
    q, v = equations.q, equations.v
    mass_steps = tuple(mass_program.assignments)
    map_program = Program("wcm", reserved)
    momentum_map = centroidal_map_program(robot, q, mass_matrix, map_program)
    drift_program_ = Program("wcd", reserved)
    drift = centroidal_drift_program(robot, q, v, mass_matrix, drift_program_)
    inertia_program = Program("wci", reserved)
    inertia = centroidal_inertia_program(robot, q, mass_matrix, inertia_program)
    return [
        FunctionSpec("centroidal_map", ("q",), (6, robot.nv), tuple(momentum_map),
                     "centroidal momentum matrix A_G(q): h_G = A_G v, rows (linear, angular "
                     "momentum about the centre of mass) in world axes, (6, nv)",
                     assignments=mass_steps + tuple(map_program.assignments)),
        FunctionSpec("centroidal_drift", ("q", "v"), (6,), tuple(drift),
                     "centroidal momentum drift A'_G(q, v) v: the rate of h_G at a = 0 "
                     "without gravity, (6,)",
                     assignments=mass_steps + tuple(drift_program_.assignments)),
        FunctionSpec("centroidal_inertia", ("q",), (6, 6), tuple(inertia),
                     "centroidal inertia I_G(q) = [[m 1, 0], [0, I about the centre of "
                     "mass]], world axes, (6, 6)",
                     assignments=mass_steps + tuple(inertia_program.assignments)),
    ]


def _contact_functions(equations, reserved) -> list:
    """One ``contact_dynamics_<set>`` per contact set of ``equations.contact_sets``
    (:mod:`symdyn.programs.tree_contacts`): parts ``acceleration`` (nv) and ``forces``."""
    robot = equations.robot
    gains = equations.baumgarte
    specs = []
    for text in equations.contact_sets:
        contacts = _checked_contacts(robot, text, contact_set(text), "contact set")
        program = Program("wq", [*reserved, *equations.anchor])
        anchor = equations.anchor[:3 * len(contacts)] if gains[0] else ()
        acceleration, forces = contact_dynamics_program(robot, equations.q, equations.v,
                                                        equations.tau, contacts, program,
                                                        gains, anchor)
        spec = _named_parts_spec(
            contact_function_name(text), ("q", "v", "tau", "anchor")[:4 if anchor else 3],
            (("acceleration", (robot.nv,)), ("forces", (len(forces),))),
            (acceleration, forces),
            f"contact-constrained forward dynamics, contacts {text} held (LOCAL rows, "
            "exact KKT solve: Pinocchio's constraintDynamics, mu = 0"
            + (f"; Baumgarte Kp = {gains[0]!r}, Kd = {gains[1]!r}" if any(gains) else "")
            + (", anchor: 3 world coordinates per contact" if anchor else "") + ")",
            program)
        specs.append(replace(spec, sizes=(robot.nq, robot.nv, robot.nv, len(anchor)))
                     if anchor else spec)
    return specs


def _checked_baumgarte(equations) -> None:
    """The refusal of Kp > 0 on a 6-D contact (:func:`~symdyn.programs.tree_contacts.
    check_baumgarte`) and of gains with the contact derivatives (their program has no
    Baumgarte terms), said before any program is built."""
    for text in equations.contact_sets:
        check_baumgarte(contact_set(text), equations.baumgarte,
                        f"{equations.robot.name}: contact set {text!r}")
    if equations.contact_sets and equations.derivatives and any(equations.baumgarte):
        raise SymdynError(f"{equations.robot.name}: the contact dynamics derivatives "
                          f"(--derivatives with --contacts) are emitted without Baumgarte "
                          f"gains only (Kp = Kd = 0); drop --baumgarte or --derivatives")


def _checked_contacts(robot, text, contacts, what) -> tuple:
    """``contacts`` ((frame, kind), ...) read from ``text``, each frame one of the robot's
    and an identifier, none twice; else one SymdynError naming the set and frame."""
    names = [name for name, _ in contacts]
    for name in names:
        if name not in robot.frame_names:
            raise SymdynError(f"{robot.name}: {what} {text!r}: no frame named "
                              f"{name!r}; its frames: " + ", ".join(robot.frame_names))
    _part_names(robot, names)
    if len(set(names)) != len(names):
        raise SymdynError(f"{robot.name}: {what} {text!r} names a frame twice")
    return contacts


def _impulse_functions(equations, reserved) -> list:
    """One ``impulse_dynamics_<set>(q, v)`` per contact set of ``equations.contact_sets``
    (:func:`symdyn.programs.tree_contacts.impulse_dynamics_program`): parts ``velocity``
    (nv) and ``impulses`` (m)."""
    robot = equations.robot
    specs = []
    for text in equations.contact_sets:
        contacts = _checked_contacts(robot, text, contact_set(text), "contact set")
        program = Program("wi", reserved)
        velocity, impulses = impulse_dynamics_program(robot, equations.q, equations.v,
                                                      contacts, program)
        specs.append(_named_parts_spec(
            impulse_function_name(text), ("q", "v"),
            (("velocity", (robot.nv,)), ("impulses", (len(impulses),))), (velocity, impulses),
            f"impulse dynamics, contacts {text} brought to rest (restitution 0, LOCAL "
            "rows, mu = 0: Pinocchio's impulseDynamics), v the velocity before", program))
    return specs


def _named_parts_spec(name, inputs, layout, parts, description, program) -> FunctionSpec:
    """A function whose flat output is ``parts`` laid out as ``layout`` ((name, shape),
    ...)."""
    return FunctionSpec(name, inputs, (sum(_size(shape) for _, shape in layout),),
                        _flat(parts), f"{description}; out: " + layout_text(layout),
                        assignments=tuple(program.assignments), outputs=layout)


def _task_space_functions(equations, reserved) -> list:
    """One ``task_space_inertia_<frame>(q)`` per task frame of ``equations.task_frames``
    (:func:`symdyn.programs.tree_contacts.task_space_inertia_program`): parts ``inertia``
    (m, m) and ``inverse`` (nv, m), m = 6 (or 3 for ``NAME:3d``)."""
    robot = equations.robot
    specs = []
    for text in equations.task_frames:
        ((frame, kind),) = _checked_contacts(robot, text, (task_frame(text),), "task frame")
        program = Program("wo", reserved)
        inertia, inverse = task_space_inertia_program(robot, equations.q, frame, kind,
                                                      program)
        size = 3 if kind == "3d" else 6
        specs.append(_named_parts_spec(
            task_space_function_name(text), ("q",),
            (("inertia", (size, size)), ("inverse", (robot.nv, size))), (inertia, inverse),
            f"task-space inertia of {frame} (its LOCAL Jacobian J, "
            + ("linear rows" if kind == "3d" else "rows (linear, angular)")
            + "): Lambda = (J M^-1 J^T)^-1 and J_bar = M^-1 J^T Lambda", program))
    return specs


def _derivative_functions(equations, reserved, mass, bias) -> list:
    """``dtau(q, v, a)`` and ``dfd(q, v, tau)`` (:mod:`symdyn.programs.tree_derivatives`),
    with the part names of a manipulator's (Pinocchio's): the derivative with respect to q
    in the tangent space of ``integrate``; in the ``derivatives`` translation unit.  Each
    function's programs are value-numbered together
    (:func:`~symdyn.programs.program.value_numbered`: dfd's RNEA at the solution shares h's
    kinematics)."""
    robot, nv = equations.robot, equations.robot.nv
    q, v = equations.q, equations.v
    (mass_program, mass_matrix), (bias_program, bias_forces) = mass, bias
    steps, dtau_dq, dtau_dv = tree_torque_derivatives_program(robot, q, v, equations.a,
                                                              reserved)
    taken = [*reserved, *(s for s, _ in mass_program.assignments + bias_program.assignments
                            + steps.assignments)]
    program, acceleration, ddq_dq, ddq_dv, ddq_dtau = \
        tree_forward_dynamics_derivatives_program(
            robot, equations.a, equations.tau, mass_matrix, bias_forces,
            (steps.assignments, dtau_dq, dtau_dv), taken, base=(q, v))
    dtau_steps, dtau_entries = value_numbered(steps.assignments, _flat([dtau_dq, dtau_dv]))
    dfd_steps, dfd_entries = value_numbered(
        mass_program.assignments + bias_program.assignments + program.assignments,
        _flat([acceleration, ddq_dq, ddq_dv, ddq_dtau]))
    square = (nv, nv)
    dtau_parts = (("dtau_dq", square), ("dtau_dv", square))
    dfd_parts = (("ddq", (nv,)), ("ddq_dq", square), ("ddq_dv", square),
                 ("ddq_dtau", square))
    return [
        FunctionSpec("dtau", ("q", "v", "a"), (2 * nv * nv,), tuple(dtau_entries),
                     "derivatives of the inverse dynamics: dtau_dq = dtau/dq along "
                     "integrate(q, e) (Pinocchio's tangent space) and dtau_dv = dtau/dv "
                     "(dtau/da is M), row-major; out: " + layout_text(dtau_parts),
                     assignments=tuple(dtau_steps), outputs=dtau_parts,
                     unit="derivatives"),
        FunctionSpec("dfd", ("q", "v", "tau"), (nv + 3 * nv * nv,),
                     tuple(dfd_entries),
                     "forward dynamics ddq = fd(q, v, tau) and its derivatives: ddq_dq = "
                     "-M^-1 dtau_dq (tangent space), ddq_dv = -M^-1 dtau_dv, ddq_dtau = "
                     "M^-1, by the tree-sparse L^T D L factor of M; out: "
                     + layout_text(dfd_parts),
                     assignments=tuple(dfd_steps),
                     outputs=dfd_parts, returns=("ddq_dq", "ddq_dv", "ddq_dtau"),
                     unit="derivatives", early_stores=True),
    ]


def _contact_derivative_functions(equations, reserved) -> list:
    """One ``contact_dynamics_derivatives_<set>(q, v, tau)`` per contact set
    (:mod:`symdyn.programs.tree_contact_derivatives`): parts ``acceleration``, ``forces``
    and Pinocchio's six blocks; in translation units of its own (``OWN_UNIT``: Solo12's
    is 52 000 operations, minutes of one compiler run), compiled beside dtau's and dfd's;
    its stores placed early (``early_stores``, :mod:`symdyn.codegen.store_placement`:
    Solo12's one call 17.2 -> 13.7 us, blocked 4.67 -> 4.39 us per state, side by side in
    one run of ``benchmarks/contact_derivative_speed.py``)."""
    robot, nv = equations.robot, equations.robot.nv
    specs = []
    for text in equations.contact_sets:
        contacts = _checked_contacts(robot, text, contact_set(text), "contact set")
        assignments, result = contact_dynamics_derivatives_program(
            robot, equations.q, equations.v, equations.tau, equations.a, contacts, reserved)
        assignments, entries = value_numbered(assignments, _flat(result))
        size = len(result.forces)
        layout = (("acceleration", (nv,)), ("forces", (size,)),
                  *((name, (nv, nv)) for name in CONTACT_DERIVATIVE_PARTS[:3]),
                  *((name, (size, nv)) for name in CONTACT_DERIVATIVE_PARTS[3:]))
        specs.append(FunctionSpec(
            contact_derivatives_function_name(text), ("q", "v", "tau"),
            (sum(_size(shape) for _, shape in layout),), tuple(entries),
            f"derivatives of the contact dynamics, contacts {text} held (LOCAL rows, mu = "
            "0: Pinocchio's computeConstraintDynamicsDerivatives), q in the tangent space "
            "of integrate; out: " + layout_text(layout),
            assignments=tuple(assignments), outputs=layout,
            returns=CONTACT_DERIVATIVE_PARTS, unit=OWN_UNIT, early_stores=True))
    return specs


#: The parts that ``dyn.contact_dynamics_derivatives`` returns (Pinocchio's names).
CONTACT_DERIVATIVE_PARTS = ("ddq_dq", "ddq_dv", "ddq_dtau", "dlambda_dq", "dlambda_dv",
                            "dlambda_dtau")


def tree_manifest(equations) -> dict:
    """What a tree's manifest adds: ``nq``, ``nv``, ``base``, the joints (name, type,
    axis, limits), the frames and the Jacobian frames (how ``fd`` was made comes with the
    ``fd`` function itself, its ``manifest_fields``)."""
    robot = equations.robot
    joints = []
    for name, link in zip(robot.joint_names, robot.links):
        entry = {"name": name, "type": link.joint, "axis": [float(x) for x in link.axis]}
        entry.update(link.limits.as_dict())
        joints.append(entry)
    return {"nq": robot.nq, "nv": robot.nv, "base": robot.base, "joints": joints,
            "frames": list(robot.frame_names),
            "jacobian_frames": list(jacobian_frames(equations)),
            "contact_sets": {text: contact_function_name(text)
                             for text in equations.contact_sets},
            "impulse_sets": {text: impulse_function_name(text)
                             for text in equations.contact_sets},
            "task_frames": {text: task_space_function_name(text)
                            for text in equations.task_frames},
            **({"baumgarte": dict(zip(("Kp", "Kd"), equations.baumgarte))}
               if equations.contact_sets else {}),
            "contact_derivative_sets": {text: contact_derivatives_function_name(text)
                                        for text in equations.contact_sets
                                        if equations.derivatives},
            "mass_matrix_nonzeros": mass_matrix_nonzeros(robot),
            **_rotor_manifest(robot)}


def _rotor_manifest(robot) -> dict:
    """``rotors`` (name, body, spin) where the tree has rotors; nothing otherwise."""
    if not robot.rotors:
        return {}
    return {"rotors": [{"name": rotor.name, "body": robot.body_names[rotor.body],
                        "spin": rotor.spin} for rotor in robot.rotors]}


def mass_matrix_nonzeros(robot) -> list:
    """The structurally non-zero entries [i, j], j <= i, of M's lower triangle, row by row:
    j and i on one path from the root (a floating base's six rows and columns are on
    every path; its own block [[m 1, -[h]x], [[h]x, J]] has the zeros of m 1 and [h]x);
    every other entry is an exact zero in the generated code."""
    base = 6 if robot.floating else 0
    rows = [set() for _ in range(robot.nv)]
    for i in range(base):
        if i < 3:
            rows[i] = {i}
        else:
            rows[i] = {j for j in range(3) if j != i - 3} | set(range(3, i + 1))
    for k in range(robot.dof):
        row = base + k
        rows[row] |= set(range(base)) | {row}
        current = robot.parents[k]
        while current >= 0:
            rows[row].add(base + current)
            current = robot.parents[current]
    return [[i, j] for i in range(robot.nv) for j in sorted(rows[i])]


__all__ = ["jacobian_frames", "mass_matrix_nonzeros", "tree_functions", "tree_manifest"]
