"""``identify``: base parameters, their estimate from measured torques, and a standard
parameter set (consistent, or physically consistent) written back into the robot."""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import RobotFileError, SymdynError
from ..io.load import load_document, load_robot
from ..programs.base_parameters import (RANK_TOLERANCE, BaseParameters, base_parameters,
                                        numeric_rank)
from .data import Measurements, differentiate, from_arrays, read_measurements
from .estimation import Estimate, estimate, stacked_regressor
from .physical import (PhysicalFit, consistent_parameters, physical_parameters,
                       physical_problems, typical_scales)

log = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class Identification:
    """The result of :func:`identify`.

    Attributes
    ----------
    robot : Robot
        The robot as given (its geometry; its inertial values were the prior).
    base : BaseParameters
    measurements : Measurements
        As used (with derived dq, ddq and the filtered torques where they were computed).
    estimate : Estimate
        The base parameters' values, standard deviations, condition number, residuals.
    rank : int
        Numeric rank of the data's stacked base regressor (= base.count).
    rank_tolerance : float
    standard_values : ndarray, (P,)
        The standard parameter set written into ``identified_robot``.
    problems : list of str
        Why ``standard_values`` is not physically consistent (empty when it is).
    physical : PhysicalFit or None
        With ``physical=True``.
    identified_robot : Robot
    how : str
        One line on how ``standard_values`` was chosen.
    seconds : float
    """

    robot: object
    base: BaseParameters
    measurements: Measurements
    estimate: Estimate
    rank: int
    rank_tolerance: float
    standard_values: np.ndarray
    problems: list
    physical: PhysicalFit | None
    identified_robot: object
    how: str
    seconds: float
    template: dict | None = None

    @property
    def values(self) -> dict:
        """``{base parameter name: value}``."""
        return dict(zip(self.base.names, self.estimate.values.tolist()))

    def write(self, folder) -> list:
        """Write ``robot.yaml``, ``base_parameters.json``, ``report.png`` into ``folder``."""
        from .outputs import write_outputs
        return write_outputs(self, folder, self.template)

    def predict(self, q, dq, ddq) -> np.ndarray:
        """Torques of the identified model at states (N, n): Y_b beta_b plus the known
        parts."""
        regressor = self.base.evaluate(q, dq, ddq)
        known = self.base.standard.known_torque(q, dq, ddq)
        return regressor @ self.estimate.values + known


def _robot_and_template(robot):
    if isinstance(robot, (str, Path)):
        model = load_robot(robot)
        try:
            _, template = load_document(robot)
        except RobotFileError:
            template = None
        return model, template
    return robot, None


def _measurements(data, dof) -> Measurements:
    if isinstance(data, Measurements):
        return data
    if isinstance(data, (str, Path)):
        return read_measurements(data, dof)
    if isinstance(data, dict):
        missing = [key for key in ("t", "q", "tau") if key not in data]
        if missing:
            raise SymdynError(f"data: missing {', '.join(missing)} (expected t, q, tau and "
                              "optionally dq, ddq)")
        return from_arrays(data["t"], data["q"], data["tau"], data.get("dq"), data.get("ddq"))
    raise SymdynError("data: expected a CSV file, a dict of arrays or Measurements")


def identify(robot, data, out_dir=None, physical: bool = False, weighted: bool = False,
             cutoff: float | None = None, rotor: bool = True, friction: bool = True,
             offset: bool = False, parameters: dict | None = None,
             physical_method: str | None = None,
             min_speed: float | None = None) -> Identification:
    """Identify ``robot``'s base parameters from measured joint torques.

    Parameters
    ----------
    robot : Robot, or a bundled name or robot file
        The robot's geometry; its inertial values are the prior for what the data cannot
        determine.
    data : path of a CSV file, dict of arrays, or Measurements
        ``t, q1..qn, tau1..taun`` and optionally ``dq1..dqn, ddq1..ddqn``
        (:mod:`symdyn.identification.data`).
    out_dir : path, optional
        Where to write ``robot.yaml``, ``base_parameters.json`` and ``report.png``.
    physical : bool
        A physically consistent standard set (positive masses, inertias keeping the
        triangle inequality, non-negative friction and rotor inertia) reproducing the
        base parameters as closely as the data allow; otherwise the consistent set nearest
        the robot file's values.
    weighted : bool
        Weighted least squares (per-joint noise) instead of ordinary.
    cutoff : float, optional
        Low-pass cut-off (Hz) for velocities and accelerations computed from positions.
    rotor, friction, offset : bool
        Estimate rotor inertias, viscous and Coulomb friction, torque offsets.
    parameters : dict, optional
        Values of the robot's free parameters (``{"l1": 0.5}``).
    min_speed : float, optional
        Leave out a joint's equation where it moves slower than this fraction of its
        peak speed (default 0.01 with Coulomb friction in the model, else 0), where the
        friction torque's sign is not known.
    physical_method : {"lmi", "log-cholesky"}, optional
        How the physically consistent set is found (default: the LMI where cvxpy is
        installed; :func:`symdyn.identification.physical.physical_parameters`).

    Returns
    -------
    Identification
    """
    began = time.perf_counter()
    model, template = _robot_and_template(robot)
    if parameters:
        model = model.substitute(parameters)
        template = None
    if model.parameters:
        raise SymdynError(f"{model.name} has free parameters "
                          f"({', '.join(model.parameter_names)}); give their values")
    base = base_parameters(model, rotor=rotor, friction=friction, offset=offset)
    measurements = differentiate(_measurements(data, model.dof), cutoff)
    if measurements.dof != model.dof:
        raise SymdynError(f"{measurements.source}: {measurements.dof} joints in the data, "
                          f"{model.dof} in {model.name}")
    standard = base.standard
    known = standard.known_torque(measurements.q, measurements.dq, measurements.ddq)
    if min_speed is None:
        min_speed = 0.01 if friction else 0.0
    if not 0 <= min_speed < 1:
        raise SymdynError(f"min_speed must be a fraction in [0, 1), got {min_speed}")
    result = estimate(base, measurements, weighted=weighted, known=known, min_speed=min_speed)
    rank = numeric_rank(stacked_regressor(base, measurements).reshape(-1, base.count))[0]
    combination = base.combination_matrix()
    values, problems, fit, how = _standard_set(standard, combination, result, physical,
                                               physical_method)
    name = model.name if model.name.endswith("_identified") else f"{model.name}_identified"
    identified = standard.robot_with(values, name=name)
    identification = Identification(model, base, measurements, result, rank, RANK_TOLERANCE,
                                    values, problems, fit, identified, how,
                                    time.perf_counter() - began, template)
    if out_dir is not None:
        identification.write(out_dir)
    return identification


def _standard_set(standard, combination, result, physical: bool, physical_method):
    """``(values, problems, fit, how)``: the standard parameter set that reproduces the
    estimated base parameters, physically consistent (``fit`` from
    :func:`symdyn.identification.physical.physical_parameters`) or the consistent set nearest
    the robot file's values (``fit`` None); ``how`` says which, for the report."""
    prior = standard.values()
    scales = typical_scales(standard, prior)
    if physical:
        fit = physical_parameters(standard, combination, result, prior, scales,
                                  method=physical_method)
        solver = ("pseudo-inertia LMIs (cvxpy)" if fit.method == "lmi"
                  else "log-Cholesky least squares (scipy)")
        how = (f"physically consistent standard set by {solver}; its base parameters add "
               f"{fit.residual_increase:.3g} to the RMS torque residual")
        return fit.values, fit.problems, fit, how
    values = consistent_parameters(combination, result.values, prior, scales)
    problems = physical_problems(standard, values)
    how = ("standard set nearest the robot file's values that gives the estimated base "
           "parameters exactly" + ("" if not problems else
                                   "; it is not physically consistent (use --physical)"))
    return values, problems, None, how
