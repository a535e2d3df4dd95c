"""Optimal excitation trajectories: a finite Fourier series (Swevers et al. 1997) chosen so
that the stacked base regressor is well conditioned, within joint limits, at rest at both
ends.

The free coefficients x = (q0_i, a_i2..a_iL, b_i2..b_iL) of every joint (a_i1, b_i1 follow
from the rest conditions, :mod:`.trajectory`) minimise, over M samples of one period,

    cond:    log cond(W)                     (Gautier & Khalil 1992; the default)
    logdet:  -log det(W^T W) / r             (D-optimality, Swevers et al. 1997)

where W = [Y_b(q(t_1), dq(t_1), ddq(t_1)); ...; Y_b(q(t_M), ...)] is (M n, r), subject to
lower_i <= q_i(t) <= upper_i, |dq_i(t)| <= v_i and |ddq_i(t)| <= a_i at G >= M times
(linear inequalities in x), by SLSQP with forward-difference gradients evaluated as one
batch; the best of several random starts is kept.  The result is checked on a grid ten
times finer and scaled about q0 if it overshoots there.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import SymdynError
from ..io.load import load_robot
from ..model.standard_parameters import require_manipulator
from ..programs.base_parameters import BaseParameters, base_parameters, evaluate_regressor
from .limits import JointLimits, joint_limits
from .trajectory import FourierTrajectory, from_free_coefficients, trajectory_matrices

log = logging.getLogger(__name__)

CRITERIA = ("cond", "logdet")


@dataclass(frozen=True)
class Excitation:
    """An optimised excitation trajectory.

    Attributes
    ----------
    trajectory : FourierTrajectory
    limits : JointLimits
    criterion : str
    condition_number : float
        cond(W) of the stacked base regressor over one period (``samples`` states).
    log_determinant : float
        log det(W^T W).
    samples : int
        M, the states per period the criterion was evaluated at.
    base : BaseParameters
    seconds : float
        Wall time of the optimisation.
    """

    trajectory: FourierTrajectory
    limits: JointLimits
    criterion: str
    condition_number: float
    log_determinant: float
    samples: int
    base: BaseParameters
    seconds: float

    def to_csv(self, path, rate: float = 100.0, periods: int = 1) -> None:
        self.trajectory.to_csv(path, rate, periods)


def _stacked(base, trajectory, times):
    q, dq, ddq = trajectory.sample(times)
    return evaluate_regressor(base, q, dq, ddq).reshape(-1, base.count)


def _criterion_values(matrices, criterion, rank):
    """The criterion of each matrix of a stack (K, rows, r).

    Singular values come from the eigenvalues of the Gram matrices W^T W (one batched
    call); where that loses digits (cond(W) above 1e5) from an SVD of W itself."""
    matrices = np.asarray(matrices)
    gram = np.matmul(np.swapaxes(matrices, 1, 2), matrices)
    eigenvalues = np.linalg.eigvalsh(gram)[:, ::-1]                     # (K, r), descending
    singular = np.sqrt(np.clip(eigenvalues, 0.0, None))
    doubtful = ~(singular[:, -1] > 1e-5 * singular[:, 0])
    if np.any(doubtful):
        singular[doubtful] = np.linalg.svd(matrices[doubtful], compute_uv=False)
    with np.errstate(divide="ignore", invalid="ignore"):
        if criterion == "cond":
            values = np.log(singular[:, 0] / singular[:, -1])
        else:
            values = -2 * np.sum(np.log(singular), axis=1) / rank
    values[~np.isfinite(values) | (singular[:, -1] <= 0)] = np.inf
    return values


class _Problem:
    """The optimisation problem in the flattened free coefficients x."""

    def __init__(self, base, limits, period, harmonics, samples, criterion):
        self.base, self.limits = base, limits
        self.period, self.harmonics = period, harmonics
        self.n = base.standard.dof
        self.width = 2 * harmonics - 1
        self.criterion = criterion
        self.times = np.arange(samples) * period / samples
        grid = max(4 * samples, 40 * harmonics)
        self.check_times = np.arange(grid) * period / grid
        self.matrices = trajectory_matrices(period, harmonics, self.times)
        position, velocity, acceleration = trajectory_matrices(period, harmonics,
                                                               self.check_times)
        blocks, bounds = [], []
        for i in range(self.n):
            for matrix, low, high in ((position, limits.lower[i], limits.upper[i]),
                                      (velocity, -limits.velocity[i], limits.velocity[i]),
                                      (acceleration, -limits.acceleration[i],
                                       limits.acceleration[i])):
                wide = np.zeros((len(self.check_times), self.n * self.width))
                wide[:, i * self.width:(i + 1) * self.width] = matrix
                blocks += [wide, -wide]
                bounds += [np.full(len(self.check_times), high),
                           np.full(len(self.check_times), -low)]
        self.inequality = np.vstack(blocks)          # inequality @ x <= bound
        self.bound = np.concatenate(bounds)
        self.evaluations = 0

    def states(self, points):
        """q, dq, ddq of many coefficient vectors at the objective times: (K M, n) each."""
        free = points.reshape(len(points), self.n, self.width)
        position, velocity, acceleration = self.matrices
        q = np.einsum("tw,knw->ktn", position, free).reshape(-1, self.n)
        dq = np.einsum("tw,knw->ktn", velocity, free).reshape(-1, self.n)
        ddq = np.einsum("tw,knw->ktn", acceleration, free).reshape(-1, self.n)
        return q, dq, ddq

    def values(self, points):
        """The criterion at each row of ``points`` (K, n (2L - 1))."""
        self.evaluations += len(points)
        q, dq, ddq = self.states(points)
        stacked = evaluate_regressor(self.base, q, dq, ddq)
        per_point = stacked.reshape(len(points), len(self.times) * self.n, self.base.count)
        return _criterion_values(per_point, self.criterion, self.base.count)

    def value_and_gradient(self, x):
        step = 1e-6 * np.maximum(1.0, np.abs(x))
        points = np.vstack([x, x + np.diag(step)])
        values = self.values(points)
        if not np.isfinite(values[0]):
            return 1e6, np.zeros_like(x)
        gradient = (values[1:] - values[0]) / step
        gradient[~np.isfinite(gradient)] = 0.0
        return float(values[0]), gradient

    def start(self, generator):
        """A random feasible point: random harmonics scaled to half the tightest limit,
        q0 mid-range."""
        free = np.zeros((self.n, self.width))
        free[:, 1:] = generator.normal(size=(self.n, self.width - 1))
        free[:, 0] = 0.0
        centre = (self.limits.lower + self.limits.upper) / 2
        x = free.ravel()
        usage = self.usage(x, centre)
        scale = 0.5 / max(usage, 1e-12)
        free[:, 1:] *= scale
        free[:, 0] = centre
        return free.ravel()

    def usage(self, x, centre=None, times=None):
        """Largest fraction of a limit the motion (about q0, or ``centre``) uses."""
        free = x.reshape(self.n, self.width).copy()
        if centre is not None:
            free[:, 0] = centre
        times = self.check_times if times is None else times
        position, velocity, acceleration = trajectory_matrices(self.period, self.harmonics,
                                                               times)
        q = position @ free.T
        dq = velocity @ free.T
        ddq = acceleration @ free.T
        limits = self.limits
        half = (limits.upper - limits.lower) / 2
        middle = (limits.upper + limits.lower) / 2
        ratios = [np.abs(q - middle).max(axis=0) / half,
                  np.abs(dq).max(axis=0) / limits.velocity,
                  np.abs(ddq).max(axis=0) / limits.acceleration]
        return float(np.max(ratios))


def _fit_fine_grid(problem, x):
    """Scale the harmonics about q0 until the trajectory keeps its limits on a grid ten
    times finer than the constraints' (overshoot between constraint times)."""
    fine = np.linspace(0, problem.period, 10 * len(problem.check_times) + 1)
    free = x.reshape(problem.n, problem.width).copy()
    limits = problem.limits
    for _ in range(60):
        position, velocity, acceleration = trajectory_matrices(problem.period,
                                                               problem.harmonics, fine)
        q, dq, ddq = position @ free.T, velocity @ free.T, acceleration @ free.T
        over = max(float(np.max(q - limits.upper)), float(np.max(limits.lower - q)),
                   float(np.max(np.abs(dq) - limits.velocity)),
                   float(np.max(np.abs(ddq) - limits.acceleration)))
        if over <= 0:
            return free.ravel()
        free[:, 1:] *= 0.999
    raise SymdynError("could not bring the excitation trajectory inside its limits; widen "
                      "the limits or use fewer harmonics")


def _check_settings(criterion, harmonics, period, starts, iterations) -> None:
    if criterion not in CRITERIA:
        raise SymdynError(f"unknown criterion {criterion!r}; expected {' or '.join(CRITERIA)}")
    if int(harmonics) != harmonics or harmonics < 2:
        raise SymdynError(f"--harmonics must be an integer of at least 2 (one harmonic goes "
                          f"to starting and ending at rest), got {harmonics}")
    if not (period > 0 and np.isfinite(period)):
        raise SymdynError(f"--period must be a positive number of seconds, got {period}")
    if starts < 1 or iterations < 1:
        raise SymdynError("starts and iterations must be at least 1")


def _best_start(problem, minimize, seed: int, starts: int, iterations: int,
                criterion: str) -> np.ndarray:
    """The free coefficients of the best of ``starts`` SLSQP runs from random starts (a run
    that ends outside the limits counts as its start)."""
    generator = np.random.default_rng(seed)
    constraint = {"type": "ineq", "fun": lambda x: problem.bound - problem.inequality @ x,
                  "jac": lambda x: -problem.inequality}
    best = None
    for start in range(starts):
        x0 = problem.start(generator)
        result = minimize(problem.value_and_gradient, x0, jac=True, method="SLSQP",
                          constraints=[constraint],
                          options={"maxiter": iterations, "ftol": 1e-6})
        x = result.x if np.all(problem.bound - problem.inequality @ result.x >= -1e-9) else x0
        value = problem.values(x[None])[0]
        log.info("excitation start %d: %s %.4g after %d iterations (%s)", start + 1,
                 criterion, value, result.nit, result.message)
        if best is None or value < best[0]:
            best = (value, x)
    return best[1]


def excite(robot, harmonics: int = 5, period: float = 10.0, seed: int = 0,
           limits: JointLimits | None = None, criterion: str = "cond",
           samples: int | None = None, starts: int = 3, iterations: int = 150,
           base: BaseParameters | None = None, rotor: bool = True, friction: bool = True,
           offset: bool = False) -> Excitation:
    """An excitation trajectory of ``robot``'s base parameters.

    Parameters
    ----------
    robot : symdyn.model.Robot, or a bundled name or robot file
        A robot without free parameters.
    harmonics : int
        L >= 2 (one harmonic is used up by the rest conditions).
    period : float
        T in s.
    seed : int
        Seed of the random starts.
    limits : JointLimits, optional
        Default :func:`~symdyn.identification.limits.joint_limits` of the robot.
    criterion : {"cond", "logdet"}
    samples : int, optional
        States per period the criterion is evaluated at (default 20 L, at least enough
        rows for the base parameters).
    starts : int
        Random starts; the best result is kept.
    iterations : int
        SLSQP iterations per start.
    base : BaseParameters, optional
        Default ``base_parameters(robot, rotor, friction, offset)``.

    Returns
    -------
    Excitation
    """
    try:
        from scipy.optimize import minimize
    except ImportError:
        raise SymdynError("excitation needs scipy: pip install 'symdyn[identify]'") from None
    _check_settings(criterion, harmonics, period, starts, iterations)
    if isinstance(robot, (str, Path)):
        robot = load_robot(robot)
    require_manipulator(robot)
    if robot.parameters:
        raise SymdynError(f"{robot.name} has free parameters "
                          f"({', '.join(robot.parameter_names)}); give them values first")
    harmonics = int(harmonics)
    base = base or base_parameters(robot, rotor=rotor, friction=friction, offset=offset)
    limits = limits or joint_limits(robot)
    n = robot.dof
    samples = samples or max(20 * harmonics, -(-3 * base.count // n))
    if samples * n < base.count:
        raise SymdynError(f"{samples} samples give {samples * n} equations for {base.count} "
                          "base parameters; use more samples")
    began = time.perf_counter()
    problem = _Problem(base, limits, float(period), harmonics, samples, criterion)
    x = _fit_fine_grid(problem, _best_start(problem, minimize, seed, starts, iterations,
                                            criterion))
    trajectory = from_free_coefficients(period, harmonics, x.reshape(n, problem.width))
    stacked = _stacked(base, trajectory, problem.times)
    singular = np.linalg.svd(stacked, compute_uv=False)
    if singular[-1] <= 0:
        raise SymdynError("no exciting trajectory found; widen the limits or add harmonics")
    return Excitation(trajectory, limits, criterion, float(singular[0] / singular[-1]),
                      float(2 * np.sum(np.log(singular))), samples, base,
                      time.perf_counter() - began)
