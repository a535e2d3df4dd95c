"""The independent routes a kinematic tree's functions are checked against (``symdyn
verify`` of a tree): the numeric reference (:mod:`symdyn.numeric.tree`) and, when
installed, Pinocchio on the same numbers; and the straight-line programs themselves,
evaluated numerically before any optimisation or emission.

Every route answers ``route(function, *inputs)`` for one state, with the contract's names
(``M``, ``h``, ``g``, ``tau``, ``fd``, ``fk``, ``jacobian_local``, ``jacobian_world``,
``drift_local``, ``drift_world``, ``com``, ``com_jacobian``); the per-frame functions give
``{frame: array}``.  The rigid-body algorithms know neither reflected motor inertia nor
joint friction: they are added here as the programs have them (``diag(armature)`` to M,
``armature a`` and ``Fv v + Fc sign(v)`` to tau and h).
"""
from __future__ import annotations

import numpy as np

from ..numeric import tree
from ..numeric.evaluation import ProgramEvaluator
from ..numeric.joint_frames import numeric_value, origin_matrix
from ..numeric.tree import FREE_FLYER, LOCAL, LOCAL_WORLD_ALIGNED, REVOLUTE, WORLD
from ..programs.program import live_assignments

#: the functions whose output has one part per frame
FRAME_FUNCTIONS = ("fk", "jacobian_local", "jacobian_world", "drift_local", "drift_world")


def joint_coefficients(robot) -> tuple:
    """``(armature, viscous, coulomb)``, each (nv,) (zeros for a floating base's six), of a
    numeric :class:`~symdyn.model.tree.TreeRobot`."""
    base = [0.0] * (6 if robot.floating else 0)

    def values(attribute):
        return np.array(base + [numeric_value(getattr(link, attribute), attribute)
                                for link in robot.links])
    return values("reflected_motor_inertia"), values("viscous"), values("coulomb")


def friction(robot, v) -> np.ndarray:
    """Fv v + Fc sign(v) (nv,)."""
    _, viscous, coulomb = joint_coefficients(robot)
    return viscous * v + coulomb * np.sign(v)


def _pose(rotation, translation) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = rotation, translation
    return pose


class ReferenceRoute:
    """The numeric reference (:mod:`symdyn.numeric.tree`) of a numeric tree robot, with
    armature and friction added; ``frames`` are the Jacobian frames to give."""

    name = "numeric reference"

    def __init__(self, robot, frames):
        self.robot = robot
        self.model = tree.tree_model_of(robot, motor_inertia="leave out")
        self.armature = joint_coefficients(robot)[0]
        self.frames = tuple(frames)
        self.index = {frame.name: k for k, frame in enumerate(self.model.frames)}
        #: frames on a fixed base's base body (the world), left out of the numeric model:
        #: their constant placements
        self.world_frames = {frame.name: origin_matrix(frame.origin) for frame in robot.frames
                             if frame.link == 0 and not robot.floating}

    def __call__(self, function, *inputs):
        return getattr(self, "_" + function)(*inputs)

    def _M(self, q):
        return tree.crba(self.model, q) + np.diag(self.armature)

    def _h(self, q, v):
        return tree.nonlinear_effects(self.model, q, v) + friction(self.robot, v)

    def _g(self, q):
        return tree.gravity(self.model, q)

    def _tau(self, q, v, a):
        return tree.rnea(self.model, q, v, a) + self.armature * a + friction(self.robot, v)

    def _fd(self, q, v, tau):
        return np.linalg.solve(self._M(q), tau - self._h(q, v))

    def _fk(self, q):
        poses = {frame.name: _pose(*placement) for frame, placement in
                 zip(self.model.frames, tree.frame_placements(self.model, q))}
        return {**self.world_frames, **poses}

    def _jacobian(self, q, reference):
        return {name: tree.frame_jacobian(self.model, q, self.index[name], reference)
                for name in self.frames}

    def _jacobian_local(self, q):
        return self._jacobian(q, LOCAL)

    def _jacobian_world(self, q):
        return self._jacobian(q, LOCAL_WORLD_ALIGNED)

    def _drift(self, q, v, reference):
        return {name: tree.frame_drift(self.model, q, v, self.index[name], reference)
                for name in self.frames}

    def _drift_local(self, q, v):
        return self._drift(q, v, LOCAL)

    def _drift_world(self, q, v):
        return self._drift(q, v, LOCAL_WORLD_ALIGNED)

    def _com(self, q):
        return tree.center_of_mass(self.model, q)

    def _com_jacobian(self, q):
        return tree.center_of_mass_jacobian(self.model, q)

    def kinetic_energy(self, q, v) -> float:
        """T = 1/2 sum_i v_i^T I_i v_i + 1/2 sum_k armature_k v_k^2 (J)."""
        return tree.kinetic_energy(self.model, q, v) + 0.5 * float(self.armature @ v ** 2)

    @property
    def total_mass(self) -> float:
        return float(sum(body.mass for body in self.model.bodies))

    @property
    def gravity(self) -> np.ndarray:
        return np.array(self.model.gravity)


def pinocchio_tree_model(pinocchio, model):
    """``(pinocchio.Model, frame ids)`` of a numeric :class:`~symdyn.numeric.tree.TreeModel`,
    built joint by joint (``addJoint``, ``appendBodyToJoint``, ``addFrame``) from the same
    numbers: unaligned revolute and prismatic joints, a free flyer at the root."""
    result = pinocchio.Model()
    result.gravity = pinocchio.Motion(np.concatenate([model.gravity, np.zeros(3)]))
    joints, frame_ids = [], []
    for body in model.bodies:
        parent = 0 if body.parent == WORLD else joints[body.parent]
        if body.joint == FREE_FLYER:
            joint = pinocchio.JointModelFreeFlyer()
        elif body.joint == REVOLUTE:
            joint = pinocchio.JointModelRevoluteUnaligned(body.axis.copy())
        else:
            joint = pinocchio.JointModelPrismaticUnaligned(body.axis.copy())
        joint_id = result.addJoint(parent, joint, pinocchio.SE3(body.rotation.copy(),
                                                                body.translation.copy()),
                                   body.name)
        result.appendBodyToJoint(joint_id, pinocchio.Inertia(body.mass, body.com.copy(),
                                                             body.inertia.copy()),
                                 pinocchio.SE3.Identity())
        joints.append(joint_id)
    for frame in model.frames:
        frame_ids.append(result.addFrame(pinocchio.Frame(
            frame.name, joints[frame.body],
            pinocchio.SE3(frame.rotation.copy(), frame.translation.copy()),
            pinocchio.FrameType.OP_FRAME)))
    return result, frame_ids


class PinocchioRoute:
    """Pinocchio's algorithms (``crba``, ``nonLinearEffects``, ``rnea``, ``aba``, frame
    placements, ``computeFrameJacobian``, ``getFrameClassicalAcceleration``,
    ``centerOfMass``, ``jacobianCenterOfMass``) on the reference's model, armature in
    ``model.armature`` and friction added."""

    name = "Pinocchio"

    def __init__(self, pinocchio, reference: ReferenceRoute):
        self.pin = pinocchio
        self.robot = reference.robot
        self.frames = reference.frames
        self.world_frames = reference.world_frames
        self.model, ids = pinocchio_tree_model(pinocchio, reference.model)
        self.model.armature = reference.armature.copy()
        self.ids = {frame.name: i for frame, i in zip(reference.model.frames, ids)}
        self.data = self.model.createData()

    def __call__(self, function, *inputs):
        return getattr(self, "_" + function)(*inputs)

    def _M(self, q):
        upper = np.array(self.pin.crba(self.model, self.data, q))
        return np.triu(upper) + np.triu(upper, 1).T

    def _h(self, q, v):
        return self.pin.nonLinearEffects(self.model, self.data, q, v) + friction(self.robot, v)

    def _g(self, q):
        return self.pin.computeGeneralizedGravity(self.model, self.data, q).copy()

    def _tau(self, q, v, a):
        return self.pin.rnea(self.model, self.data, q, v, a) + friction(self.robot, v)

    def _fd(self, q, v, tau):
        return self.pin.aba(self.model, self.data, q, v, tau - friction(self.robot, v)).copy()

    def _fk(self, q):
        self.pin.framesForwardKinematics(self.model, self.data, q)
        poses = {name: self.data.oMf[i].homogeneous.copy() for name, i in self.ids.items()}
        return {**self.world_frames, **poses}

    def _jacobian(self, q, reference):
        return {name: self.pin.computeFrameJacobian(self.model, self.data, q, self.ids[name],
                                                    reference).copy()
                for name in self.frames}

    def _jacobian_local(self, q):
        return self._jacobian(q, self.pin.LOCAL)

    def _jacobian_world(self, q):
        return self._jacobian(q, self.pin.LOCAL_WORLD_ALIGNED)

    def _drift(self, q, v, reference):
        self.pin.forwardKinematics(self.model, self.data, q, v, np.zeros(self.model.nv))
        self.pin.updateFramePlacements(self.model, self.data)
        return {name: self.pin.getFrameClassicalAcceleration(
            self.model, self.data, self.ids[name], reference).vector.copy()
            for name in self.frames}

    def _drift_local(self, q, v):
        return self._drift(q, v, self.pin.LOCAL)

    def _drift_world(self, q, v):
        return self._drift(q, v, self.pin.LOCAL_WORLD_ALIGNED)

    def _com(self, q):
        return self.pin.centerOfMass(self.model, self.data, q).copy()

    def _com_jacobian(self, q):
        return self.pin.jacobianCenterOfMass(self.model, self.data, q).copy()


class ProgramRoute:
    """The straight-line programs of :func:`symdyn.codegen.tree_functions.tree_functions`
    evaluated numerically (:class:`~symdyn.numeric.evaluation.ProgramEvaluator`), before
    optimisation and emission; ``parameters``: the value of each free parameter by name.
    Per-frame parts are keyed by the frames' own names (the spec's ``labels`` where a
    name is not an identifier, as the loaded module keys them)."""

    name = "programs"

    def __init__(self, equations, specs, parameters: dict):
        symbols = {"q": equations.q, "v": equations.v, "a": equations.a,
                   "tau": equations.tau}
        self.parameters = [parameters[s.name] for s in equations.params]
        self.specs = {spec.name: spec for spec in specs}
        self.evaluators = {
            spec.name: ProgramEvaluator(
                live_assignments(list(spec.assignments), spec.expressions), spec.expressions,
                [s for name in spec.inputs for s in symbols[name]] + list(equations.params))
            for spec in specs}

    def __call__(self, function, *inputs):
        spec = self.specs[function]
        values = [float(x) for vector in inputs for x in vector] + self.parameters
        flat = np.array(self.evaluators[function](values), dtype=float)
        if not spec.outputs:
            return flat.reshape(spec.shape)
        parts, offset = {}, 0
        labels = spec.labels or [part for part, _ in spec.outputs]
        for label, (_, shape) in zip(labels, spec.outputs):
            size = int(np.prod(shape))
            parts[label] = flat[offset:offset + size].reshape(shape)
            offset += size
        return parts


class ModuleRoute:
    """A loaded generated module (:class:`~symdyn.runtime.tree_dynamics.TreeDynamics`),
    its free parameters given in its ``param_names`` order."""

    def __init__(self, dynamics, parameters: dict):
        self.dynamics = dynamics
        self.name = dynamics.backend
        self.params = [parameters[name] for name in dynamics.param_names] or None

    def __call__(self, function, *inputs):
        value = getattr(self.dynamics, function)(*inputs, params=self.params)
        return dict(value) if function in FRAME_FUNCTIONS else value


__all__ = ["FRAME_FUNCTIONS", "ModuleRoute", "PinocchioRoute", "ProgramRoute",
           "ReferenceRoute", "friction", "joint_coefficients", "pinocchio_tree_model"]
