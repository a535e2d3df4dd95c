"""The EMITTED code of whole URDF trees against Pinocchio (issue 22, items 7 and 8):
example-robot-data's quadrupeds, humanoids, a hand, a mobile manipulator and an aerial
manipulator, each read and emitted as a user would, loaded in C and numba and compared.

For each robot (:data:`tree_urdf_cases.CASES`): ``symdyn.load_robot(path,
floating=..., planar=...)``, ``symdyn.derive``, then the steps of ``symdyn.emit`` one by
one, each timed (the programs of :func:`symdyn.codegen.tree_functions.tree_functions`,
their optimisation, printing C and numba, the manifest with its operation counts counted
from the emitted code, writing the folder); ``symdyn.runtime.load`` of the C module into a
fresh cache (the core unit, its first call, the background units) and of the numba module
(its first call of every function, where numba compiles).  Each backend is then compared
at ``--states`` random states (:func:`symdyn.checks.tree.random_tree_states`: joints in
[-pi, pi], a floating base at a position in [-1, 1]^3 with a uniform random unit
quaternion; v, a, tau standard normal) with ``pinocchio.buildModelFromXML`` of the file
(its :func:`tree_urdf_cases.snapped` copy: the numbers symdyn's exactness rule reads; a
free flyer for a floating base, PX-PY-RZ for a planar one, the fixed-base model for a
fixed tree): ``M`` (``crba``, symmetrised), ``h`` (``nonLinearEffects``), ``g``
(``computeGeneralizedGravity``), ``tau`` (``rnea``), ``fd`` (``aba``), ``fk`` (``oMf`` of
every frame), ``jacobian_local`` / ``jacobian_world`` (``getFrameJacobian``, LOCAL /
LOCAL_WORLD_ALIGNED, of the emitted Jacobian frames), ``drift_local`` / ``drift_world``
(``getFrameClassicalAcceleration`` after ``forwardKinematics(q, v, 0)``), ``com``
(``centerOfMass``) and ``com_jacobian`` (``jacobianCenterOfMass``).  The emitted ``tau``
and ``h`` include the URDF's joint friction (damping, Coulomb) and Pinocchio's algorithms
do not: it is taken out of them (and out of the torque given to ``aba``).

The error of a function at one state is ``max |ours - Pinocchio| / max |Pinocchio|`` over
all its entries (every frame's part stacked); the table gives the worst state.  Besides:
M symmetric and positive definite (Cholesky), the backward error of ``fd``
(``|M fd - (tau - h)| / (|M| |fd| + |tau - h|)``, max norms), M's condition number, and
the identities of :func:`symdyn.checks.tree.identity_checks` (kinetic energy, tau = M a + h,
g = dV/dq and the Jacobians by differences, v^T Mdot v = 2 v^T (h - g - friction)).

fd is compared with Pinocchio's ``aba`` at :data:`FORWARD_DYNAMICS_TOLERANCE`, not 1e-12:
both solve M x = tau - h in double precision, and M's conditioning amplifies the rounding
of M and h (1e-16 relative) into the solution.  :func:`forward_dynamics_conditioning`
shows it: each solution against the exact solution (in ``numpy.longdouble``) of the same
double data, and the bound cond(M) eps.

Not a test (the heavy robots take minutes): ``python tests/tree_emitted_cases.py
[--states 100] [--robots solo12,talos_reduced] [--backends c,numba]``;
tests/test_tree_emitted_cases.py runs :func:`check_robot` on one small robot.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import resource
import sys
import tempfile
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from tree_urdf_cases import CASES, TreeCase, pinocchio_configuration, pinocchio_model  # noqa: E402

TOLERANCE = 1e-12
#: fd against aba: both are double-precision solves of M x = tau - h (see the docstring)
FORWARD_DYNAMICS_TOLERANCE = 1e-9
#: the robots of issue 22 item 7
DEFAULT_ROBOTS = ("solo12", "go2", "anymal", "talos_reduced", "g1", "allegro", "tiago",
                  "tiago_planar", "hextilt_flying_arm_5")
FUNCTIONS = ("M", "h", "g", "tau", "fd", "fk", "jacobian_local", "jacobian_world",
             "drift_local", "drift_world", "com", "com_jacobian")
REFERENCES = {"local": "LOCAL", "world": "LOCAL_WORLD_ALIGNED"}
#: the stages from the file to the first calls, in order
STAGES = ("read", "derive", "programs", "optimise", "print C", "print numba", "manifest",
          "write", "extension", "compile + load C", "first call C", "other C units",
          "load numba", "numba compile")


def _cpu() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


@dataclass
class Emitted:
    """A robot read, emitted and loaded: its modules by backend and what each stage
    took (wall seconds), the lines of emitted C and the operation counts per function."""

    case: TreeCase
    robot: object
    folder: Path
    modules: dict
    seconds: dict = field(default_factory=dict)
    cpu: dict = field(default_factory=dict)
    lines_of_c: int = 0
    operations: dict = field(default_factory=dict)

    @property
    def bodies(self) -> int:
        """Moving bodies (one per joint, the floating base's body counted)."""
        return len(self.robot.links) + int(self.robot.floating)


def _state_input(function: str, q, v, a, tau):
    return {"M": (q,), "g": (q,), "fk": (q,), "jacobian_local": (q,),
            "jacobian_world": (q,), "com": (q,), "com_jacobian": (q,), "h": (q, v),
            "drift_local": (q, v), "drift_world": (q, v), "tau": (q, v, a),
            "fd": (q, v, tau)}[function]


def emit_robot(case: TreeCase, folder: Path, out_dir: Path, backends=("c", "numba"),
               cache_dir: Path | None = None, reuse: bool = False,
               options: dict | None = None) -> Emitted:
    """Read ``case``'s URDF, emit it into ``out_dir`` and load it in ``backends``, each
    stage timed (:data:`STAGES`); ``reuse``: load a module already emitted there (its
    emission stages are not timed); ``options``: fields of the derived equations to
    replace (``contact_sets``, ``task_frames``, ``baumgarte``: what ``symdyn emit
    --contacts ...`` sets)."""
    import symdyn
    from symdyn import runtime
    from symdyn.codegen.emission import OptimisedModule, manifest, render
    from symdyn.codegen.tree_functions import tree_functions
    from symdyn.files import replace_folder
    from symdyn.runtime.extension import native_module
    seconds, cpu = {}, {}

    def stage(name, job):
        start, used = time.perf_counter(), _cpu()
        value = job()
        seconds[name], cpu[name] = time.perf_counter() - start, _cpu() - used
        print(f"  {case.name}: {name} {seconds[name]:.2f} s (CPU {cpu[name]:.2f} s)",
              file=sys.stderr, flush=True)
        return value

    path = folder / case.path
    robot = stage("read", lambda: symdyn.load_robot(path, floating=case.base == "floating",
                                                    planar=case.base == "planar"))
    target = Path(out_dir) / case.name / robot.name      # tiago and tiago_planar: one name
    if not (reuse and (target / "manifest.json").is_file()):
        equations = stage("derive", lambda: replace(symdyn.derive(robot), **(options or {})))
        functions = stage("programs", lambda: tree_functions(equations))
        optimised = stage("optimise", lambda: OptimisedModule(equations, functions))
        files = stage("print C", lambda: render(equations, "c", optimised))
        files.update(stage("print numba", lambda: render(equations, "numba", optimised)))
        text = stage("manifest", lambda: manifest(equations, optimised, files))
        stage("write", lambda: replace_folder(target, {**files, "manifest.json": text},
                                              marker="manifest.json"))
    files = {path.name: path.read_text() for path in target.iterdir() if path.is_file()}
    cache = Path(cache_dir or Path(out_dir) / "cache")
    modules = {}
    q, v, a, _ = _states(robot, 1, seed=0)[0]
    if "c" in backends:
        stage("extension", lambda: native_module(None, cache))
        modules["c"] = stage("compile + load C",
                             lambda: runtime.load(target, backend="c", cache_dir=cache))
        stage("first call C", lambda: modules["c"].tau(q, v, a))
        if not reuse:         # the background units (batches): not what the checks call
            stage("other C units", modules["c"].wait_compiled)
    if "numba" in backends:
        modules["numba"] = stage("load numba", lambda: runtime.load(target, backend="numba",
                                                                    cache_dir=cache))
        stage("numba compile", lambda: [getattr(modules["numba"], function)(
            *_state_input(function, q, v, a, a)) for function in FUNCTIONS])
    counts = json.loads(files["manifest.json"])["operation_counts"]
    lines = sum(body.count("\n") for name, body in files.items() if name.endswith(".c"))
    return Emitted(case, robot, target, modules, seconds, cpu, lines,
                   {name: count["total"] for name, count in counts.items()})


def _states(robot, count: int, seed: int):
    from symdyn.checks.tree import random_tree_states
    return random_tree_states(robot, count, seed)


def relative(actual, expected) -> float:
    """max |actual - expected| / max |expected| (the absolute error where expected is 0)."""
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    if actual.shape != expected.shape:
        return math.inf
    scale = float(np.max(np.abs(expected), initial=0.0))
    error = float(np.max(np.abs(actual - expected), initial=0.0))
    return error / scale if scale > 0 else error


class PinocchioOfFile:
    """Pinocchio's algorithms on its own model of the URDF (not built from symdyn's)."""

    def __init__(self, case: TreeCase, folder: Path, robot):
        import pinocchio
        from symdyn.checks.tree_references import joint_coefficients
        self.pin = pinocchio
        self.robot = robot
        self.model = pinocchio_model(pinocchio, folder / case.path, case.base)
        armature = joint_coefficients(robot)[0]
        if case.base == "planar":           # symdyn's three virtual joints: no armature
            assert not armature[:3].any()
        self.model.armature = armature
        self.data = self.model.createData()
        self.numeric_nq = robot.nq

    def frame(self, name: str) -> int:
        return self.model.getFrameId(name, self.pin.BODY)

    def values(self, q, v, a, tau_input, frames: dict) -> dict:
        """Every function at one state; ``frames``: {function: frame names} of the
        per-frame functions; ``tau_input``: the torque given to ``aba`` (friction out)."""
        pin, model, data = self.pin, self.model, self.data

        q = pinocchio_configuration(model, SimpleNamespace(nq=self.numeric_nq), q)
        upper = np.array(pin.crba(model, data, q))
        result = {"M": np.triu(upper) + np.triu(upper, 1).T,
                  "h": pin.nonLinearEffects(model, data, q, v).copy(),
                  "g": pin.computeGeneralizedGravity(model, data, q).copy(),
                  "tau": pin.rnea(model, data, q, v, a).copy(),
                  "fd": pin.aba(model, data, q, v, tau_input).copy(),
                  "com": pin.centerOfMass(model, data, q).copy(),
                  "com_jacobian": pin.jacobianCenterOfMass(model, data, q).copy()}
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        result["fk"] = {name: data.oMf[self.frame(name)].homogeneous.copy()
                        for name in frames["fk"]}
        for ours, theirs in REFERENCES.items():
            result[f"jacobian_{ours}"] = {
                name: pin.getFrameJacobian(model, data, self.frame(name),
                                           getattr(pin, theirs)).copy()
                for name in frames[f"jacobian_{ours}"]}
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        pin.updateFramePlacements(model, data)
        for ours, theirs in REFERENCES.items():
            result[f"drift_{ours}"] = {
                name: pin.getFrameClassicalAcceleration(model, data, self.frame(name),
                                                        getattr(pin, theirs)).vector.copy()
                for name in frames[f"drift_{ours}"]}
        return result


def _stacked(value) -> np.ndarray:
    if isinstance(value, dict):
        return np.array([np.asarray(part, dtype=float) for part in value.values()])
    return np.asarray(value, dtype=float)


def _error(ours, theirs) -> float:
    if isinstance(theirs, dict):
        if list(ours) != list(theirs):
            return math.inf
    return relative(_stacked(ours), _stacked(theirs))


def module_values(dynamics, q, v, a, tau) -> dict:
    """Every function of a loaded module at one state (per-frame parts as dicts)."""
    return {function: (dict(value) if isinstance(value := getattr(dynamics, function)(
        *_state_input(function, q, v, a, tau)), dict) else np.array(value))
        for function in FUNCTIONS}


def compare_module(dynamics, reference: PinocchioOfFile, states) -> dict:
    """The worst error of each function (and of the properties) over ``states``."""
    from symdyn.checks.tree_references import friction
    worst = dict.fromkeys((*FUNCTIONS, "M symmetric", "M not positive definite",
                           "fd backward error", "cond(M)"), 0.0)
    for q, v, a, tau in states:
        ours = module_values(dynamics, q, v, a, tau)
        rubbing = friction(reference.robot, v)
        ours["tau"], ours["h"] = ours["tau"] - rubbing, ours["h"] - rubbing
        frames = {function: list(ours[function]) for function in FUNCTIONS
                  if isinstance(ours[function], dict)}
        theirs = reference.values(q, v, a, tau - rubbing, frames)
        for function in FUNCTIONS:
            worst[function] = max(worst[function], _error(ours[function], theirs[function]))
        mass_matrix = ours["M"]
        worst["M symmetric"] = max(worst["M symmetric"], relative(mass_matrix, mass_matrix.T))
        try:
            np.linalg.cholesky(mass_matrix)
        except np.linalg.LinAlgError:
            worst["M not positive definite"] += 1
        right = tau - ours["h"] - rubbing          # tau - h with h's friction back in
        residual = mass_matrix @ ours["fd"] - right
        scale = (np.abs(mass_matrix).max() * np.abs(ours["fd"]).max() + np.abs(right).max())
        worst["fd backward error"] = max(worst["fd backward error"],
                                         float(np.abs(residual).max() / scale))
        worst["cond(M)"] = max(worst["cond(M)"], float(np.linalg.cond(mass_matrix)))
    return worst


def identities(dynamics, robot, states) -> dict:
    """:func:`symdyn.checks.tree.identity_checks` of a module: {check: (value, tolerance)}."""
    from symdyn.checks.tree import identity_checks
    from symdyn.checks.tree_references import ModuleRoute, ReferenceRoute
    frames = list(dynamics.jacobian_world(states[0][0]))
    checks = identity_checks(ModuleRoute(dynamics, {}), ReferenceRoute(robot, frames),
                             states, TOLERANCE)
    return {check.name.split(": ", 1)[1]: (check.error, check.tolerance) for check in checks}


def forward_dynamics_conditioning(dynamics, reference: PinocchioOfFile, states) -> dict:
    """Where fd's difference from ``aba`` comes from.  At each state: x = the emitted fd,
    y = Pinocchio's aba, each the solution of M x = b = tau - h from its own M and h
    (which agree to 1e-15); x* and y* the exact solutions (numpy.longdouble) of the emitted
    and of Pinocchio's double M and b.  The difference the data alone make, to first
    order, is p = M^-1 (db - dM y), dM and db the differences of the emitted M and b from
    Pinocchio's; what is left of x - y beyond p is what the two solvers add.  Returns the worst over the states (each relative to max |y|) of |x - y|,
    |x - x*|, |y - y*|, |(x - y) - p|, of max|dM| / max|M| and max|db| / max|b|, and of
    cond(M) eps (max norm, eps = 2^-53), and the largest ratio |x - y| / (cond(M) eps)."""
    from symdyn.checks.tree_references import friction
    eps = np.finfo(float).eps / 2
    worst = dict.fromkeys(("fd vs aba", "fd vs exact", "aba vs exact", "fd-aba minus p",
                           "dM", "db", "cond(M) eps", "ratio to bound"), 0.0)
    for q, v, a, tau in states:
        rubbing = friction(reference.robot, v)
        mass_matrix = np.array(dynamics.M(q))
        right = tau - np.array(dynamics.h(q, v))
        x = np.array(dynamics.fd(q, v, tau))
        frames = {function: [] for function in FUNCTIONS[5:]}
        theirs = reference.values(q, v, a, tau - rubbing, frames)
        their_right = tau - rubbing - theirs["h"]
        y = theirs["fd"]
        scale = np.abs(y).max()
        predicted = np.linalg.solve(mass_matrix, (right - their_right)
                                    - (mass_matrix - theirs["M"]) @ y)
        values = {"fd vs aba": np.abs(x - y).max() / scale,
                  "fd vs exact": np.abs(x - _long_solve(mass_matrix, right)).max() / scale,
                  "aba vs exact": np.abs(y - _long_solve(theirs["M"], their_right)).max() / scale,
                  "fd-aba minus p": np.abs(x - y - predicted).max() / scale,
                  "dM": relative(mass_matrix, theirs["M"]),
                  "db": relative(right, their_right),
                  "cond(M) eps": np.linalg.cond(mass_matrix, np.inf) * eps}
        values["ratio to bound"] = values["fd vs aba"] / values["cond(M) eps"]
        for key, value in values.items():
            worst[key] = max(worst[key], float(value))
    return worst


def _long_solve(matrix, right) -> np.ndarray:
    """The solution of matrix x = right by Gaussian elimination with partial pivoting in
    numpy.longdouble (80-bit extended: 11 more bits than double), one step of iterative
    refinement with the residual in long double."""
    matrix = np.asarray(matrix, dtype=np.longdouble)
    right = np.asarray(right, dtype=np.longdouble)

    def solve(b):
        a, b = matrix.copy(), b.copy()
        n = len(b)
        for k in range(n):
            pivot = k + int(np.argmax(np.abs(a[k:, k])))
            a[[k, pivot]], b[[k, pivot]] = a[[pivot, k]], b[[pivot, k]]
            factors = a[k + 1:, k] / a[k, k]
            a[k + 1:, k:] -= np.outer(factors, a[k, k:])
            b[k + 1:] -= factors * b[k]
        x = np.zeros(n, dtype=np.longdouble)
        for k in range(n - 1, -1, -1):
            x[k] = (b[k] - a[k, k + 1:] @ x[k + 1:]) / a[k, k]
        return x
    x = solve(right)
    return (x + solve(right - matrix @ x)).astype(float)


def check_robot(case: TreeCase, folder: Path, out_dir: Path, states: int = 100,
                backends=("c", "numba"), seed: int = 22, identity_states: int = 10,
                reuse: bool = False) -> dict:
    """Emit, load and compare one robot: ``{"emitted": Emitted, "errors": {backend:
    {function: worst}}, "identities": {backend: {check: (value, tolerance)}},
    "conditioning": {...} (C)}``."""
    emitted = emit_robot(case, folder, out_dir, backends, reuse=reuse)
    reference = PinocchioOfFile(case, folder, emitted.robot)
    drawn = _states(emitted.robot, states, seed)
    result = {"emitted": emitted, "errors": {}, "identities": {}}
    for backend, dynamics in emitted.modules.items():
        result["errors"][backend] = compare_module(dynamics, reference, drawn)
        result["identities"][backend] = identities(dynamics, emitted.robot,
                                                   drawn[:identity_states])
    first = next(iter(emitted.modules.values()))
    result["conditioning"] = forward_dynamics_conditioning(first, reference, drawn)
    return result


def failures(result: dict) -> list:
    """The entries of a :func:`check_robot` result above their tolerances."""
    failed = []
    for backend, worst in result["errors"].items():
        for function in FUNCTIONS:
            tolerance = FORWARD_DYNAMICS_TOLERANCE if function == "fd" else TOLERANCE
            if not worst[function] <= tolerance:
                failed.append(f"{backend} {function} {worst[function]:.2e} > {tolerance:g}")
        if worst["M symmetric"] > TOLERANCE or worst["M not positive definite"]:
            failed.append(f"{backend} M not symmetric positive definite")
        if not worst["fd backward error"] <= 1e-14:
            failed.append(f"{backend} fd backward error {worst['fd backward error']:.2e}")
        for name, (value, tolerance) in result["identities"][backend].items():
            if not value <= tolerance:
                failed.append(f"{backend} {name} {value:.2e} > {tolerance:g}")
    return failed


# ---------------------------------------------------------------- the report

SHORT = {"jacobian_local": "J loc", "jacobian_world": "J lwa", "drift_local": "dr loc",
         "drift_world": "dr lwa", "com_jacobian": "J com"}


def error_table(rows: list) -> str:
    header = f"{'robot':22s}{'be':6s}" + "".join(f"{SHORT.get(f, f):>9s}" for f in FUNCTIONS)
    header += f"{'fd bwd':>9s}{'cond M':>9s}{'SPD':>5s}"
    lines = [header]
    for row in rows:
        for backend, worst in row["errors"].items():
            spd = "no" if worst["M not positive definite"] or \
                worst["M symmetric"] > TOLERANCE else "yes"
            lines.append(f"{row['name']:22s}{backend:6s}"
                         + "".join(f"{worst[f]:9.1e}" for f in FUNCTIONS)
                         + f"{worst['fd backward error']:9.1e}{worst['cond(M)']:9.1e}{spd:>5s}")
    return "\n".join(lines)


def identity_table(rows: list) -> str:
    lines = ["identities (symdyn.checks.tree.identity_checks; value / tolerance):"]
    for row in rows:
        for backend, checks in row["identities"].items():
            worst = max(checks, key=lambda name: checks[name][0] / checks[name][1])
            lines.append(f"  {row['name']:22s}{backend:6s} worst ratio "
                         f"{checks[worst][0] / checks[worst][1]:.1e} ({worst}: "
                         f"{checks[worst][0]:.1e})")
    return "\n".join(lines)


def conditioning_table(rows: list) -> str:
    keys = list(rows[0]["conditioning"])
    lines = ["fd (x) against aba (y); each against the exact solution of its own M, b = tau - h; "
             "x - y minus p = M^-1 (db - dM y); all relative to max |y|:",
             f"{'robot':22s}" + "".join(f"{k[:14]:>15s}" for k in keys)]
    for row in rows:
        lines.append(f"{row['name']:22s}" + "".join(f"{row['conditioning'][k]:15.1e}"
                                                  for k in keys))
    return "\n".join(lines)


def stage_table(rows: list, clock: str = "seconds") -> str:
    stages = [s for s in STAGES if any(s in row[clock] for row in rows)]
    lines = [f"{'robot':22s}{'bodies':>7s}{'nv':>4s}" + "".join(f"{s[:10]:>11s}" for s in stages)
             + f"{'lines C':>9s}{'ops':>8s}"]
    for row in rows:
        lines.append(f"{row['name']:22s}{row['bodies']:7d}{row['nv']:4d}"
                     + "".join(f"{row[clock].get(s, math.nan):11.2f}" for s in stages)
                     + f"{row['lines_of_c']:9d}{sum(row['operations'].values()):8d}")
    lines.append("operation counts per function (mul + add + div + calls, counted from the "
                 "emitted code):")
    functions = list(rows[0]["operations"])
    lines.append(f"{'robot':22s}" + "".join(f"{SHORT.get(f, f)[:9]:>10s}" for f in functions))
    for row in rows:
        lines.append(f"{row['name']:22s}" + "".join(f"{row['operations'].get(f, 0):10d}"
                                                  for f in functions))
    return "\n".join(lines)


def report(rows: list, states: int) -> str:
    """Every table of the rows (:func:`summary` of each robot)."""
    parts = [f"emitted code against Pinocchio's model of the URDF, {states} random states: "
             "worst over the states of max|ours - Pinocchio| / max|Pinocchio|",
             error_table(rows), identity_table(rows), conditioning_table(rows),
             "stages (wall seconds), lines of C, operations\n" + stage_table(rows),
             "stages (CPU seconds of this process and its compilers)\n"
             + stage_table(rows, "cpu").split("\noperation counts")[0]]
    if len({row["bodies"] for row in rows}) > 1:
        parts += [growth_table(rows, "cpu"), growth_table(rows, "seconds")]
    return "\n\n".join(parts)


def summary(result: dict) -> dict:
    """What the report keeps of a :func:`check_robot` result (JSON-ready)."""
    e = result["emitted"]
    return {"name": e.case.name, "bodies": e.bodies, "nq": e.robot.nq, "nv": e.robot.nv,
            "seconds": e.seconds, "cpu": e.cpu, "lines_of_c": e.lines_of_c,
            "operations": e.operations, "errors": result["errors"],
            "identities": result["identities"], "conditioning": result["conditioning"]}


def growth_table(rows: list, clock: str = "cpu") -> str:
    """The exponent p of seconds ~ bodies^p of each stage (and of the lines of C and the
    operations) fitted over ``rows`` (:func:`summary` of each robot) by
    :func:`symdyn.bench.latency.growth_exponent`; ``clock``: "cpu" (this process and its
    compilers: what a shared machine's load changes least) or "seconds" (wall)."""
    from symdyn.bench.latency import growth_exponent
    rows = sorted(rows, key=lambda row: row["bodies"])
    sizes = [row["bodies"] for row in rows]
    stages = [s for s in STAGES if all(s in row[clock] for row in rows)]
    waited = [s for s in STAGES[:11] if s not in ("print numba", "extension")]
    lines = [f"growth with the number of bodies ({'CPU' if clock == 'cpu' else 'wall'} "
             f"seconds ~ bodies^p, least squares on the logarithms over {len(rows)} trees):",
             f"{'stage':18s}" + "".join(f"{row['name'][:9]:>10s}" for row in rows)
             + f"{'p':>7s}",
             f"{'bodies':18s}" + "".join(f"{n:10d}" for n in sizes)]
    table = [(stage, [row[clock][stage] for row in rows]) for stage in stages]
    table.append(("to first call C", [sum(row[clock].get(s, 0.0) for s in waited)
                                      for row in rows]))
    for stage, values in table:
        lines.append(f"{stage[:18]:18s}" + "".join(f"{x:10.2f}" for x in values)
                     + f"{growth_exponent(sizes, values):7.2f}")
    for label, values in (("lines of C", [row["lines_of_c"] for row in rows]),
                          ("operations", [sum(row["operations"].values()) for row in rows])):
        lines.append(f"{label:18s}" + "".join(f"{x:10d}" for x in values)
                     + f"{growth_exponent(sizes, values):7.2f}")
    return "\n".join(lines)


def _stages_from_log(row: dict, log: Path) -> None:
    """The stages of ``row`` from the lines ``  robot: stage W s (CPU C s)`` that
    :func:`emit_robot` wrote to stderr in the run that emitted (and first compiled) the
    module: they replace those of a ``--reuse`` run (a warm cache's)."""
    pattern = re.compile(r"^  (\S+): (.+?) ([0-9.]+) s \(CPU ([0-9.]+) s\)$")
    for line in log.read_text().splitlines():
        match = pattern.match(line)
        if match and match[1] == row["name"]:
            row["seconds"][match[2]], row["cpu"][match[2]] = float(match[3]), float(match[4])


def main(argv=None) -> int:
    from urdf_chains import robots_folder
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--states", type=int, default=100)
    parser.add_argument("--robots", default=",".join(DEFAULT_ROBOTS),
                        help="comma-separated names of tree_urdf_cases.CASES")
    parser.add_argument("--backends", default="c,numba")
    parser.add_argument("--identity-states", type=int, default=10,
                        help="states of the identities (differences: 6 nv calls each)")
    parser.add_argument("--reuse", action="store_true", help="load the modules already "
                        "emitted in --output (no emission stages timed)")
    parser.add_argument("--stages-from", default=None, metavar="LOG",
                        help="with --reuse: the emission stages' times from the log (stderr) "
                             "of the run that emitted the modules")
    parser.add_argument("--compile-timeout", type=float, default=None, metavar="SECONDS",
                        help="the C compiler's wall-clock limit (symdyn's 600 s; TIAGo's core "
                             "unit passes it on a loaded shared machine)")
    parser.add_argument("--json", default=None, help="also write the results to this file")
    parser.add_argument("--report-from", default=None, metavar="FILE,FILE",
                        help="only print the tables of earlier --json files")
    parser.add_argument("--output", default=None, help="folder for the emitted modules "
                        "(default: a temporary one)")
    options = parser.parse_args(argv)
    if options.compile_timeout:
        from symdyn.runtime import compiler
        compiler.run_compiler.__defaults__ = (options.compile_timeout,)
    if options.report_from:
        rows = [row for file in options.report_from.split(",")
                for row in json.loads(Path(file).read_text())]
        print(report(rows, options.states))
        return 0
    folder = robots_folder()
    if folder is None:
        print("example-robot-data is not installed")
        return 1
    cases = {case.name: case for case in CASES}
    names = [name.strip() for name in options.robots.split(",") if name.strip()]
    unknown = [name for name in names if name not in cases]
    if unknown:
        parser.error(f"unknown robot {', '.join(unknown)}; expected some of {', '.join(cases)}")
    backends = tuple(b.strip() for b in options.backends.split(",") if b.strip())
    rows, failed = [], []
    with tempfile.TemporaryDirectory(prefix="symdyn-tree-emitted-") as scratch:
        out_dir = Path(options.output or scratch)
        for name in names:
            result = check_robot(cases[name], folder, out_dir, options.states, backends,
                                 identity_states=options.identity_states,
                                 reuse=options.reuse)
            rows.append(summary(result))
            if options.stages_from:
                _stages_from_log(rows[-1], Path(options.stages_from))
            failed += [f"{name}: {line}" for line in failures(result)]
            print(error_table(rows[-1:]), flush=True)
            if options.json:                 # after each robot: a long run may be cut
                Path(options.json).write_text(json.dumps(rows, indent=1))
    print()
    print(report(rows, options.states))
    print()
    print("\n".join(failed) if failed else "all within tolerance")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
