"""What the viewer shows of a model: a chain of joint frames, the shapes fixed to each body,
frames, centres of mass and the tool, as plain numbers.

The scene is a kinematic chain in the numeric joint form of :mod:`symdyn.numeric.joint_frames`:
body 0 is the world, body k is carried by joint k, and its pose is

    ^0T_k(q) = ^0T_{k-1}(q) K_k X_k(q_{c(k)}),

K_k constant, X_k a rotation by the coordinate about the unit axis a_k (revolute) or a
translation along it (prismatic), c(k) the slider (coordinate) that drives joint k.  The
browser (``assets/viewer.js``) and the offscreen pictures (:mod:`symdyn.view.picture`)
evaluate this same product; :meth:`Scene.world_pose` does it here, and the tests check it
against ``fk``.  Every shape, frame and centre of mass is a constant pose in one body.

A manipulator's joints are its own (K_k, a_k from ``joint_frames``); a quadrotor's six
coordinates (x, y, z, phi, theta, psi) drive six virtual joints, T_x T_y T_z R_z(psi)
R_y(theta) R_x(phi), so its base moves by the same product.  Each kind's scene builder is
registered in :mod:`symdyn.registry` (slot ``scene``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import SymdynError
from ..model.spatial import numeric_rotation_about, numeric_translation
from ..numeric.joint_frames import joint_frames, origin_matrix
from ..model.mimic import refuse_mimic
from ..io.load import is_urdf_file
from .visuals import read_visuals

#: colours of the bodies' simple solids, in turn (RGB in [0, 1])
PALETTE = ((0.87, 0.55, 0.20), (0.30, 0.50, 0.78), (0.45, 0.70, 0.35), (0.80, 0.35, 0.35),
           (0.60, 0.45, 0.75), (0.35, 0.70, 0.72), (0.85, 0.75, 0.30))
BASE_COLOUR = (0.45, 0.45, 0.48)


@dataclass(frozen=True)
class Coordinate:
    """One slider: a joint coordinate (rad or m) and its range."""

    name: str
    lower: float
    upper: float
    prismatic: bool
    value: float = 0.0


@dataclass(frozen=True)
class Joint:
    """One joint of the scene's chain: ^{k-1}T_k = constant X(q[coordinate])."""

    name: str
    constant: np.ndarray
    axis: np.ndarray
    prismatic: bool
    coordinate: int
    #: drawn as a joint (axis arrow, hover label); False for a floating base's virtual joints
    visible: bool = True


@dataclass(frozen=True)
class Shape:
    """A solid fixed to a body.

    ``kind`` box (size: edge lengths x, y, z), cylinder (radius, length; along z), sphere
    (radius,) or mesh (size: scale; ``mesh``: key into :attr:`Scene.meshes`).  ``pose`` is
    its pose in the body's frame, (4, 4); ``colour`` RGB or RGBA in [0, 1] or None (the
    mesh's own)."""

    body: int
    kind: str
    pose: np.ndarray
    size: tuple
    label: str
    colour: tuple | None = None
    mesh: str | None = None


@dataclass(frozen=True)
class Marker:
    """A frame (``group`` named, dh, tool) or a centre of mass (group com; only the
    position of ``pose`` is used) fixed to a body."""

    name: str
    body: int
    pose: np.ndarray
    group: str
    label: str


@dataclass(frozen=True)
class Scene:
    """A model as the viewer shows it (see the module docstring).

    Attributes
    ----------
    name, kind : str
    coordinates : tuple of Coordinate
        The sliders, in the model's q order.
    joints : tuple of Joint
        The chain; body k (1-based) is carried by ``joints[k - 1]``.
    bodies : tuple of str
        Body names, body 0 (the world or base) first.
    shapes : tuple of Shape
    markers : tuple of Marker
        Named frames, DH frames, the tool frame (name ``"tool"``) and centres of mass.
    meshes : dict
        Mesh key -> (format, path) of the mesh files the shapes use.
    scale : float
        A characteristic length of the model (m): the size of axes, frames and solids.
    missing : tuple of str
        Mesh files that could not be used (their links are drawn as simple solids).
    """

    name: str
    kind: str
    coordinates: tuple
    joints: tuple
    bodies: tuple
    shapes: tuple
    markers: tuple
    meshes: dict = field(default_factory=dict)
    scale: float = 1.0
    missing: tuple = ()

    @property
    def tool(self) -> Marker:
        return next(m for m in self.markers if m.name == "tool" and m.group == "tool")

    def body_poses(self, q) -> list:
        """World poses of bodies 0..n at coordinates ``q``, each (4, 4)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (len(self.coordinates),):
            raise SymdynError(f"{self.name}: expected {len(self.coordinates)} coordinates, "
                              f"got shape {q.shape}")
        poses = [np.eye(4)]
        for joint in self.joints:
            value = q[joint.coordinate]
            motion = np.eye(4)
            if joint.prismatic:
                motion[:3, 3] = joint.axis * value
            else:
                motion[:3, :3] = numeric_rotation_about(joint.axis, value)
            poses.append(poses[-1] @ joint.constant @ motion)
        return poses

    def world_pose(self, body: int, pose, q) -> np.ndarray:
        """The world pose of ``pose`` (4, 4, in ``body``'s frame) at ``q``."""
        return self.body_poses(q)[body] @ pose

    def tool_pose(self, q) -> np.ndarray:
        """The world pose of the tool frame at ``q`` (a manipulator's ``fk``), (4, 4)."""
        tool = self.tool
        return self.world_pose(tool.body, tool.pose, q)


def _translation(vector) -> np.ndarray:
    return numeric_translation(*(float(x) for x in vector))


def segment(body, start, end, radius, label, colour) -> Shape | None:
    """A cylinder from ``start`` to ``end`` (body frame, m), or None if they coincide."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    direction = end - start
    length = float(np.linalg.norm(direction))
    if length < 1e-9:
        return None
    z = direction / length
    helper = np.array([1.0, 0, 0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    pose[:3, 3] = (start + end) / 2
    return Shape(body, "cylinder", pose, (radius, length), label, colour)


def _along(axis) -> np.ndarray:
    """A pose (rotation only) whose z axis is the unit ``axis``."""
    return segment(0, np.zeros(3), np.asarray(axis, float), 1.0, "", None).pose @ \
        _translation((0, 0, -0.5))


def _scale(lengths) -> float:
    return max(0.1, float(sum(lengths)))


def _limits(link, prismatic, scale) -> tuple:
    lower, upper = link.limits.lower, link.limits.upper
    if lower is None or upper is None or not upper > lower:
        return (-max(0.5, scale), max(0.5, scale)) if prismatic else (-math.pi, math.pi)
    return lower, upper


def _urdf_source(robot) -> Path | None:
    source = Path(str(robot.source))
    return source if is_urdf_file(source) and source.is_file() else None


def manipulator_scene(robot, mesh_paths=(), meshes: bool = True) -> Scene:
    """The :class:`Scene` of a :class:`~symdyn.model.Robot` (numeric parameters): its joint
    frames, the URDF's visual meshes where its file and meshes are found (``mesh_paths``:
    folders for ``package://`` names), else a cylinder along each link and one per joint."""
    refuse_mimic(robot, "the viewer")
    frames = joint_frames(robot)
    n = robot.dof
    tool_offset = frames.after[-1] @ frames.tool
    scale = _scale([np.linalg.norm(c[:3, 3]) for c in frames.constant]
                   + [np.linalg.norm(tool_offset[:3, 3])])
    names = robot.joint_names
    joints = tuple(Joint(names[k], frames.constant[k], frames.axis[k],
                         bool(frames.prismatic[k]), k) for k in range(n))
    coordinates = tuple(Coordinate(names[k], *_limits(robot.links[k], joints[k].prismatic,
                                                      scale), joints[k].prismatic)
                        for k in range(n))
    bodies = ["base"] + [f"link {k + 1}" for k in range(n)]
    for frame in robot.frames:                  # a URDF link whose frame is the body's own
        if frame.link and frame.origin.is_identity and bodies[frame.link].startswith("link "):
            bodies[frame.link] = frame.name
    markers = _markers(robot, frames, bodies, tool_offset)
    urdf = _urdf_source(robot) if meshes else None
    shapes, mesh_files, missing, meshed = _visual_shapes(urdf, markers, bodies, mesh_paths)
    shapes += _simple_solids(robot, frames, joints, bodies, 0.03 * scale, meshed)
    return Scene(robot.name, robot.kind, coordinates, joints, tuple(bodies), tuple(shapes),
                 tuple(markers), mesh_files, scale, tuple(missing))


def _markers(robot, frames, bodies, tool_offset) -> list:
    """The tool, the named frames, the DH frames (of a DH robot) and the centres of mass."""
    n = robot.dof
    markers = [Marker("tool", n, tool_offset, "tool", "tool frame (fk)")]
    for frame in robot.frames:
        if frame.link == 0:
            body, pose = 0, origin_matrix(robot.base) @ origin_matrix(frame.origin)
        else:
            body = frame.link
            pose = frames.after[frame.link - 1] @ origin_matrix(frame.origin)
        markers.append(Marker(frame.name, body, pose, "named", f"frame {frame.name}"))
    if not any(link.is_general for link in robot.links):
        markers.append(Marker("dh0", 0, origin_matrix(robot.base), "dh", "DH frame 0"))
        markers += [Marker(f"dh{k + 1}", k + 1, frames.after[k], "dh", f"DH frame {k + 1}")
                    for k in range(n)]
    for k in range(n):
        if frames.mass[k] > 0:
            markers.append(Marker(f"com{k + 1}", k + 1, _translation(frames.com[k]), "com",
                                  f"centre of mass of {bodies[k + 1]}, "
                                  f"{frames.mass[k]:.4g} kg"))
    return markers


def _visual_shapes(urdf, markers, bodies, mesh_paths) -> tuple:
    """(shapes, mesh files, missing meshes, the bodies drawn) from the URDF's visuals, placed
    on the named frames' markers; nothing without a URDF."""
    shapes, mesh_files, missing, meshed = [], {}, [], set()
    if urdf is None:
        return shapes, mesh_files, missing, meshed
    placements = {m.name: (m.body, m.pose) for m in markers if m.group == "named"}
    visuals, missing = read_visuals(urdf, mesh_paths)
    for visual in visuals:
        if visual.link not in placements or (visual.shape == "mesh" and visual.mesh is None):
            continue
        body, pose = placements[visual.link]
        key = None
        if visual.mesh is not None:
            key = f"mesh{len(mesh_files)}"
            for existing, (_, path) in mesh_files.items():
                if path == visual.mesh:
                    key = existing
            mesh_files[key] = (visual.mesh_format, visual.mesh)
        shapes.append(Shape(body, visual.shape, pose @ visual.origin, tuple(visual.size),
                            f"{visual.link} ({bodies[body]})", visual.colour, key))
        meshed.add(body)
    return shapes, mesh_files, missing, meshed


def _simple_solids(robot, frames, joints, bodies, radius, meshed) -> list:
    """Simple solids where a body has no visual: a segment to the next joint, a joint
    cylinder (a box for a prismatic joint), a base cylinder."""
    n = robot.dof
    tool_offset = frames.after[-1] @ frames.tool
    # where joint k+1 sits in body k (the end of body k's solid): K_{k+1}, the tool for the last
    ends = [frames.constant[k + 1][:3, 3] for k in range(n - 1)] + [tool_offset[:3, 3]]
    shapes = []
    for k in range(n + 1):
        if k in meshed:
            continue
        colour = BASE_COLOUR if k == 0 else PALETTE[(k - 1) % len(PALETTE)]
        if k == 0:
            base_pose = origin_matrix(robot.base)
            shapes.append(Shape(0, "cylinder", base_pose @ _translation((0, 0, -radius)),
                                (2.2 * radius, 2 * radius), "base", colour))
            points = [base_pose[:3, 3], frames.constant[0][:3, 3]]
        else:
            joint = joints[k - 1]
            kind_text = "prismatic" if joint.prismatic else "revolute"
            label = f"{bodies[k]}, moved by {joint.name} ({kind_text})"
            kind, size = ("box", (1.6 * radius, 1.6 * radius, 3.2 * radius)) if joint.prismatic \
                else ("cylinder", (1.3 * radius, 3.2 * radius))
            shapes.append(Shape(k, kind, _along(joint.axis), size, label, colour))
            # a DH row: along x by a first, then along z by d (K Z^-1 is the corner)
            points = [np.zeros(3)]
            if k < n and not robot.links[k].is_general:
                corner = frames.constant[k] @ np.linalg.inv(_dh_z_part(robot.links[k]))
                points.append(corner[:3, 3])
            elif k == n:
                points.append(frames.after[k - 1][:3, 3])
            points.append(ends[k - 1])
        label = shapes[-1].label
        for start, end in zip(points[:-1], points[1:]):
            piece = segment(k, start, end, radius, label, colour)
            if piece is not None:
                shapes.append(piece)
    return shapes


def _dh_z_part(link) -> np.ndarray:
    """Rz(theta) Tz(d) of a DH row (numeric), 4x4."""
    theta, d = float(link.theta), float(link.d)
    matrix = np.eye(4)
    matrix[:3, :3] = numeric_rotation_about((0.0, 0.0, 1.0), theta)
    matrix[2, 3] = d
    return matrix


def quadrotor_scene(quadrotor, mesh_paths=(), meshes: bool = True) -> Scene:
    """The :class:`Scene` of a :class:`~symdyn.model.Quadrotor`: a body, four arms and
    rotors (coloured by spin direction), moved by the six coordinates x, y, z (m) and the
    ZYX angles phi, theta, psi (rad) through virtual joints T_x T_y T_z R_z R_y R_x."""
    arm = float(quadrotor.arm_length)
    eye = np.eye(4)
    unit = np.eye(3)
    joints = tuple(Joint(name, eye, unit[axis], prismatic, coordinate, visible=False)
                   for name, axis, prismatic, coordinate in
                   (("x", 0, True, 0), ("y", 1, True, 1), ("z", 2, True, 2),
                    ("psi", 2, False, 5), ("theta", 1, False, 4), ("phi", 0, False, 3)))
    reach = max(1.0, 20 * arm)
    coordinates = tuple(Coordinate(name, -reach, reach, True) for name in ("x", "y", "z")) + \
        tuple(Coordinate(name, -math.pi, math.pi, False) for name in ("phi", "theta", "psi"))
    body = len(joints)
    radius = 0.08 * arm
    shapes = [Shape(body, "box", eye, (0.7 * arm, 0.7 * arm, 0.25 * arm), "body",
                    BASE_COLOUR)]
    for index, position in enumerate(quadrotor.rotor_positions()):
        centre = np.array([float(v) for v in position])
        spin = int(quadrotor.rotor_directions[index])
        colour = PALETTE[1] if spin > 0 else PALETTE[3]
        label = f"rotor {index + 1} ({'+' if spin > 0 else '-'} reaction moment about z)"
        shapes.append(segment(body, np.zeros(3), centre, radius, f"arm {index + 1}",
                              BASE_COLOUR))
        shapes.append(Shape(body, "cylinder", _translation(centre + [0, 0, 0.15 * arm]),
                            (0.45 * arm, 0.04 * arm), label, colour))
    markers = (Marker("tool", body, eye, "tool", "body frame"),
               Marker("com", body, eye, "com",
                      f"centre of mass, {float(quadrotor.mass):.4g} kg"))
    return Scene(quadrotor.name, quadrotor.kind, coordinates, joints,
                 ("world",) + tuple(f"virtual {j.name}" for j in joints[:-1]) + ("body",),
                 tuple(shapes), markers, {}, _scale([2 * arm]), ())
