"""The standard dynamic parameters of a manipulator: the quantities its torques are linear in.

For each link k, in its DH link frame (the frame its ``com`` and ``inertia`` are given in):

- ``XXk, XYk, XZk, YYk, YZk, ZZk``: the inertia tensor about the frame's *origin*,
  J_k = I_k + m_k (c_k^T c_k 1 - c_k c_k^T) (kg m^2; ``XY`` is the (x, y) entry of the
  tensor, i.e. -∫xy dm, as the robot file's ``xy``);
- ``MXk, MYk, MZk``: the first moment m_k c_k (kg m);
- ``Mk``: the mass (kg);
- ``IAk``: the rotor inertia seen at the joint, motor inertia × gear ratio² (kg m^2 or kg);
- ``FVk, FCk``: viscous and Coulomb friction, tau_f = FV dq + FC sign(dq) (N m s/rad, N m);
- ``OFFk``: a constant torque offset (N m), for drives whose torque reading is biased.

tau = Y(q, dq, ddq) beta exactly, for beta in this order (link by link).  The robot with
these parameters as symbols (:meth:`StandardParameters.parametrised_robot`) has the inertia
about the COM written in terms of them, as ``benchmarks/puma560_symbolic_inertia.yaml`` does
by hand, so that the parallel-axis theorem gives back exactly J_k and m_k c_k.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import sympy

from ..errors import SymdynError
from .inertia import inertia_about_origin
from .robot import Robot
from .mimic import refuse_mimic

INERTIAL_KINDS = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M")
ROTOR_KIND = "IA"
FRICTION_KINDS = ("FV", "FC")
OFFSET_KIND = "OFF"
#: Unit of each kind of parameter (revolute joint; a prismatic joint's IA is in kg and its
#: friction and offset in N s/m and N).
UNITS = {"XX": "kg m^2", "XY": "kg m^2", "XZ": "kg m^2", "YY": "kg m^2", "YZ": "kg m^2",
         "ZZ": "kg m^2", "MX": "kg m", "MY": "kg m", "MZ": "kg m", "M": "kg",
         "IA": "kg m^2", "FV": "N m s/rad", "FC": "N m", "OFF": "N m"}


def require_manipulator(model) -> None:
    """A clear error for a model that is not a serial manipulator (a quadrotor)."""
    if not isinstance(model, Robot):
        raise SymdynError(f"{getattr(model, 'name', 'the model')} is not a serial manipulator; "
                          "base parameters, excitation and identification need one")
    refuse_mimic(model, "base parameters, excitation and identification")


def parameter_kind(name: str) -> str:
    """``"ZZ"`` of ``"ZZ3"``: the kind of a standard parameter name."""
    return name.rstrip("0123456789")


def parameter_link(name: str) -> int:
    """``3`` of ``"ZZ3"``: the 1-based link of a standard parameter name."""
    return int(name[len(parameter_kind(name)):])


@dataclass(frozen=True)
class StandardParameters:
    """The standard parameters of ``robot`` that an identification estimates.

    Parameters
    ----------
    robot : symdyn.model.Robot
        The robot as described (its geometry; its inertial values are the prior).
    rotor : bool
        Include ``IAk`` (else the robot's own rotor inertia is a known term).
    friction : bool
        Include ``FVk, FCk`` (else the robot's own friction is a known term).
    offset : bool
        Include ``OFFk``.
    """

    robot: object
    rotor: bool = True
    friction: bool = True
    offset: bool = False

    def __post_init__(self):
        require_manipulator(self.robot)
        taken = {s.name for s in self.robot.parameters}
        clash = taken & set(self.names)
        if clash:
            raise SymdynError(f"{self.robot.name}: free parameters {', '.join(sorted(clash))} "
                              "have the names of standard dynamic parameters; rename them")

    @property
    def dof(self) -> int:
        return self.robot.dof

    @property
    def kinds(self) -> tuple:
        """Kinds of parameter per link, in the order of :attr:`names`."""
        return (INERTIAL_KINDS + ((ROTOR_KIND,) if self.rotor else ())
                + (FRICTION_KINDS if self.friction else ())
                + ((OFFSET_KIND,) if self.offset else ()))

    @property
    def names(self) -> tuple:
        """``("XX1", "XY1", ..., "M1", "IA1", "FV1", "FC1", "XX2", ...)``."""
        return tuple(f"{kind}{k + 1}" for k in range(self.dof) for kind in self.kinds)

    @property
    def symbols(self) -> tuple:
        return tuple(sympy.Symbol(name, real=True) for name in self.names)

    @property
    def count(self) -> int:
        return len(self.names)

    def units(self) -> tuple:
        """The unit of each parameter (SI), accounting for prismatic joints."""
        out = []
        for name in self.names:
            kind, link = parameter_kind(name), parameter_link(name)
            unit = UNITS[kind]
            if not self.robot.links[link - 1].is_revolute:
                unit = {"IA": "kg", "FV": "N s/m", "FC": "N", "OFF": "N"}.get(kind, unit)
            out.append(unit)
        return tuple(out)

    def symbol(self, kind: str, link: int) -> sympy.Symbol:
        """The symbol of ``kind`` for 0-based ``link``."""
        return sympy.Symbol(f"{kind}{link + 1}", real=True)

    def regressor_symbols(self) -> tuple:
        """The parameters the torque program is differentiated by (all but ``OFF``, whose
        columns are constants)."""
        return tuple(s for s in self.symbols if parameter_kind(s.name) != OFFSET_KIND)

    def parametrised_robot(self):
        """The robot with every standard parameter a symbol (tau linear in them)."""
        links = []
        for k, link in enumerate(self.robot.links):
            p = {kind: self.symbol(kind, k) for kind in self.kinds}
            mass = p["M"]
            mx, my, mz = p["MX"], p["MY"], p["MZ"]
            com = (mx / mass, my / mass, mz / mass)
            inertia = (p["XX"] - (my ** 2 + mz ** 2) / mass, p["YY"] - (mx ** 2 + mz ** 2) / mass,
                       p["ZZ"] - (mx ** 2 + my ** 2) / mass, p["XY"] + mx * my / mass,
                       p["XZ"] + mx * mz / mass, p["YZ"] + my * mz / mass)
            changes = {"mass": mass, "com": com, "inertia": inertia}
            if self.rotor:
                changes.update(motor_inertia=p["IA"], gear_ratio=sympy.Integer(1))
            if self.friction:
                changes.update(viscous=p["FV"], coulomb=p["FC"])
            links.append(replace(link, **changes))
        return replace(self.robot, name=f"{self.robot.name}_standard", links=tuple(links))

    def values(self, robot=None) -> np.ndarray:
        """The parameter vector of a robot with numeric inertial data (default: the
        described robot), shape (count,); offsets are 0."""
        robot = self.robot if robot is None else robot
        out = []
        for k, link in enumerate(robot.links):
            origin = inertia_about_origin(link)
            first = [link.mass * c for c in link.com]
            entries = {"XX": origin[0, 0], "XY": origin[0, 1], "XZ": origin[0, 2],
                       "YY": origin[1, 1], "YZ": origin[1, 2], "ZZ": origin[2, 2],
                       "MX": first[0], "MY": first[1], "MZ": first[2], "M": link.mass,
                       "IA": link.reflected_motor_inertia, "FV": link.viscous,
                       "FC": link.coulomb, "OFF": 0}
            for kind in self.kinds:
                value = sympy.sympify(entries[kind])
                if value.free_symbols:
                    raise SymdynError(f"{robot.name}: link {k + 1}: {kind} depends on free "
                                      f"parameters {sorted(map(str, value.free_symbols))}; "
                                      "give them values first")
                out.append(float(value))
        return np.array(out)

    def known_torque(self, q, dq, ddq) -> np.ndarray:
        """Torques of the parts of the described robot that are not estimated (its own
        rotor inertia without ``rotor``, its own friction without ``friction``), (N, n)."""
        q, dq, ddq = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, dq, ddq))
        out = np.zeros_like(q)
        for k, link in enumerate(self.robot.links):
            if not self.rotor:
                out[:, k] += float(link.reflected_motor_inertia) * ddq[:, k]
            if not self.friction:
                out[:, k] += float(link.viscous) * dq[:, k] + float(link.coulomb) * np.sign(
                    dq[:, k])
        return out

    def robot_with(self, values, name: str | None = None):
        """The described robot with its inertial (and identified friction and rotor) data
        replaced by ``values`` (shape (count,), this order).

        A link of zero mass keeps its COM at the origin (its first moment must then be
        zero); the inertia about the COM follows from the parallel-axis theorem.  The
        gear ratio stays, the motor inertia becomes IA / gear ratio².  Nothing is checked:
        see :func:`symdyn.model.inertia.inertia_problem`.
        """
        values = np.asarray(values, dtype=float)
        if values.shape != (self.count,):
            raise SymdynError(f"expected {self.count} standard parameter values, got shape "
                              f"{values.shape}")
        by_name = dict(zip(self.names, values.tolist()))
        links = []
        for k, link in enumerate(self.robot.links):
            p = {kind: by_name[f"{kind}{k + 1}"] for kind in self.kinds}
            mass = p["M"]
            first = np.array([p["MX"], p["MY"], p["MZ"]])
            origin = np.array([[p["XX"], p["XY"], p["XZ"]], [p["XY"], p["YY"], p["YZ"]],
                               [p["XZ"], p["YZ"], p["ZZ"]]])
            if mass != 0:
                com = first / mass
                about_com = origin - mass * (com @ com * np.eye(3) - np.outer(com, com))
            else:
                com, about_com = np.zeros(3), origin
            changes = {"mass": sympy.Float(mass),
                       "com": tuple(sympy.Float(c) for c in com),
                       "inertia": tuple(sympy.Float(about_com[i, j]) for i, j in
                                        ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)))}
            if self.rotor:
                ratio = sympy.sympify(link.gear_ratio)
                square = float(ratio) ** 2 if not ratio.free_symbols else 1.0
                if square == 0:
                    ratio, square = sympy.Integer(1), 1.0
                changes.update(motor_inertia=sympy.Float(p["IA"] / square), gear_ratio=ratio)
            if self.friction:
                changes.update(viscous=sympy.Float(p["FV"]), coulomb=sympy.Float(p["FC"]))
            links.append(replace(link, **changes))
        return replace(self.robot, name=name or self.robot.name, links=tuple(links))
