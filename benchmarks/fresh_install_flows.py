"""symdyn as a new user meets it: fresh virtual environments from the checkout's own files,
URDFs users bring, careless input.  Run by hand (minutes; not a test)::

    /work/main/.venv/bin/python benchmarks/fresh_install_flows.py --work /tmp/FOLDER \
        [--robots kinova xarm7 so100 z1] [--reuse-venvs]

The running Python is the *reference* side only: it needs Pinocchio and example-robot-data
(the test extras), never imports symdyn, and reads the chains with ``tests/urdf_chains.py``.
Everything symdyn does runs in children, from a neutral folder (``WORK/run``, so that the
checkout is not on ``sys.path``), in three virtual environments made with ``python3 -m
venv`` and a *non-editable* ``pip install`` of ``git archive`` of the checkout (its working
tree's tracked files, uncommitted changes included, through ``git stash create``):

* ``core``: ``pip install DIR`` -- the core imports without casadi/jax, ``symdyn --help``,
  emitting ``--target casadi`` works, loading it names the missing extra;
* ``casadi``: ``pip install 'DIR[casadi]'`` -- for each robot, ``symdyn emit URDF --tip TIP
  --target casadi`` and ``--target all`` (the CLI route), then a user's snippet: ``load``,
  M, tau and fd at random states (compared here with Pinocchio's crba, rnea and aba on the
  same URDF, its joints off the chain locked at their neutral value, friction from the
  URDF's ``<dynamics>`` added), the C backend the same way, and the CasADi ``fd`` in a
  small Opti NLP (multiple shooting, IPOPT; RK4, or implicit Euler where the arm's fastest
  mode makes RK4 unstable on the grid: the xArm7's URDF damping on its light wrist gives
  about -1.5e4 1/s), its constraints evaluated at the optimum with the C module's fd (the
  check: the CasADi fd inside the NLP is the C fd; a URDF with Coulomb friction gets a
  module emitted with ``--no-coulomb`` for it, since sign(dq) stops IPOPT) and its inputs integrated by RK4 at a
  stable step (reported: an open-loop arm held against gravity is unstable, so this
  measures the NLP's discretisation, growing as exp(growth t));
* ``jax``: ``pip install 'DIR[jax]'`` -- ``--target jax``, then ``jax.jit(jax.vmap(fd))``
  over a batch (against single calls) and ``jax.grad`` of a scalar loss (against the
  chain rule through the emitted analytic ``dfd``).

Careless input (``symdyn emit`` with a missing URDF, a missing tip link, ``--target
nonsense``, a URDF named ``.URDF`` or ``.xml``; ``runtime.load`` of a folder that is not
an emitted module): exit code 2, one line on stderr naming the file, link or key, no
traceback.  Timings: wall seconds of each child (CLI emit; the snippet from interpreter
start to its first call of M), with the compile cache ``WORK/cache`` cold for the first
robot (the runtime's extension built there) and each module's units compiled on first load.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import io
import tarfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
CHECKOUT = HERE.parent
sys.path.insert(0, str(CHECKOUT / "tests"))
import urdf_chains  # noqa: E402  (tests/urdf_chains.py: the chains and Pinocchio's models)

#: example-robot-data chains that the test suite does not emit: file, tip link
ROBOTS = {
    "kinova": ("kinova.urdf", "j2s6s200_end_effector"),
    "xarm7": ("xarm7.urdf", "link_eef"),
    "so100": ("so100.urdf", "gripper"),
    "z1": ("z1.urdf", "link06"),
    "tiago_arm": ("tiago_no_hand.urdf", "arm_tool_link"),
}
#: the Opti NLP's shooting intervals and duration (s) per robot: the Kinova's wrist
#: (smallest eigenvalue of M 8.8e-5 kg m^2) makes its problem stiff on a coarse grid
NLP = {"kinova": ("20", "1.0")}
NLP_DEFAULT = ("8", "1.0")
TOLERANCE = 1e-9
STATES = 5
EXTRAS = {"core": "", "casadi": "[casadi]", "jax": "[jax]"}

EVALUATE = r'''
import json, sys, time
start = time.perf_counter()
import numpy as np
import symdyn.runtime
folder, backend, states = sys.argv[1], sys.argv[2], sys.argv[3]
dyn = symdyn.runtime.load(folder, backend=backend)
data = np.load(states)
first = dyn.M(data["q"][0])
first_call = time.perf_counter() - start
out = {name: [] for name in ("M", "tau", "fd")}
for q, dq, ddq, tau in zip(data["q"], data["dq"], data["ddq"], data["tau"]):
    out["M"].append(np.asarray(dyn.M(q)).tolist())
    out["tau"].append(np.asarray(dyn.tau(q, dq, ddq)).tolist())
    out["fd"].append(np.asarray(dyn.fd(q, dq, tau)).tolist())
print(json.dumps({"first_call_s": first_call, "values": out,
                  "joints": [j["name"] for j in json.load(open(folder + "/manifest.json"))["joints"]]}))
'''

OPTI = r'''
import json, sys, time
import numpy as np, casadi, symdyn.runtime
folder = sys.argv[1]
dyn = symdyn.runtime.load(folder, backend="casadi")
c_dyn = symdyn.runtime.load(folder, backend="c")
fd = dyn.casadi_function("fd")
n, intervals, duration = dyn.n, int(sys.argv[2]), float(sys.argv[3])
step = duration / intervals
q_start, q_goal = np.full(n, 0.2), np.full(n, 0.6)
# the fastest mode of the arm held at the goal: explicit RK4 is stable for |lambda| h < 2.7
A, _ = c_dyn.linearize(q_goal, np.zeros(n), c_dyn.g(q_goal))
modes = np.linalg.eigvals(A)
scheme = "rk4" if np.abs(modes).max() * step < 2.5 else "implicit Euler"
opti = casadi.Opti()
X, U = opti.variable(2 * n, intervals + 1), opti.variable(n, intervals)
f = lambda x, u: casadi.vertcat(x[n:], fd(x[:n], x[n:], u))
def rk4(f, x, u, h):
    k1 = f(x, u); k2 = f(x + h / 2 * k1, u); k3 = f(x + h / 2 * k2, u)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + f(x + h * k3, u))
for k in range(intervals):
    if scheme == "rk4":
        opti.subject_to(X[:, k + 1] == rk4(f, X[:, k], U[:, k], step))
    else:
        opti.subject_to(X[:, k + 1] == X[:, k] + step * f(X[:, k + 1], U[:, k]))
opti.subject_to(X[:, 0] == np.concatenate([q_start, np.zeros(n)]))
opti.subject_to(X[:, intervals] == np.concatenate([q_goal, np.zeros(n)]))
opti.minimize(casadi.sumsqr(U))
for k in range(intervals + 1):
    opti.set_initial(X[:n, k], q_start + (q_goal - q_start) * k / intervals)
    if k < intervals:                                  # gravity compensation along the way
        opti.set_initial(U[:, k], dyn.g(q_start + (q_goal - q_start) * k / intervals))
opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes"})
start = time.perf_counter()
try:
    solution = opti.solve()
except RuntimeError:
    stats = opti.stats()
    print(json.dumps({"status": stats["return_status"], "iterations": stats["iter_count"],
                      "solve_s": time.perf_counter() - start, "scheme": scheme}))
    sys.exit(0)
solve_s = time.perf_counter() - start
inputs = np.atleast_2d(solution.value(U)).reshape(n, intervals)
states = np.atleast_2d(solution.value(X)).reshape(2 * n, intervals + 1)
g = lambda x, u: np.concatenate([x[n:], c_dyn.fd(x[:n], x[n:], u)])
# the NLP's own constraints evaluated with the C module's fd at the optimum
residual = max(float(np.abs(states[:, k + 1] - (rk4(g, states[:, k], inputs[:, k], step)
                                                if scheme == "rk4" else states[:, k]
                                                + step * g(states[:, k + 1], inputs[:, k]))
                            ).max()) for k in range(intervals))
# the CasADi fd and the C fd along the optimal trajectory
fd_gap = max(float(np.abs(np.asarray(dyn.fd(x[:n], x[n:], u)) - c_dyn.fd(x[:n], x[n:], u)).max()
                   / max(1.0, np.abs(c_dyn.fd(x[:n], x[n:], u)).max()))
             for x, u in zip(states[:, :-1].T, inputs.T))
# the inputs integrated by RK4 at a stable step (the continuous-time motion they give)
substeps = max(8, int(np.ceil(np.abs(modes).max() * step / 2.0)))
x, h = np.concatenate([q_start, np.zeros(n)]), step / substeps
for k in range(intervals):
    for _ in range(substeps):
        x = rk4(g, x, inputs[:, k], h)
stats = solution.stats()
print(json.dumps({"status": stats["return_status"], "iterations": stats["iter_count"],
                  "solve_s": solve_s, "cost": float(solution.value(opti.f)), "scheme": scheme,
                  "residual": residual, "fd_gap": fd_gap, "substeps": substeps,
                  "fine_error": float(np.abs(x[:n] - q_goal).max()),
                  "growth": float(modes.real.max()), "fastest": float(np.abs(modes).max())}))
'''

JAX = r'''
import json, sys, time
start = time.perf_counter()
import numpy as np, jax, jax.numpy as jnp, symdyn.runtime
folder = sys.argv[1]
dyn = symdyn.runtime.load(folder, backend="jax")
fd = dyn.jax_function("fd")
n = dyn.n
rng = np.random.default_rng(1)
Q, DQ, TAU = (rng.uniform(-1, 1, (1000, n)) for _ in range(3))
batch = jax.jit(jax.vmap(fd))
first = np.asarray(batch(Q, DQ, TAU))
first_batch_s = time.perf_counter() - start
singles = np.array([dyn.fd(q, dq, tau) for q, dq, tau in zip(Q[:20], DQ[:20], TAU[:20])])
vmap_gap = float(np.abs(first[:20] - singles).max() / np.abs(singles).max())
loss = lambda q, dq, tau: jnp.sum(fd(q, dq, tau) ** 2)
grad = jax.jit(jax.grad(loss, argnums=(0, 1, 2)))
worst = 0.0
for q, dq, tau in zip(Q[:5], DQ[:5], TAU[:5]):
    got = grad(q, dq, tau)
    ddq_dq, ddq_dv, ddq_dtau = dyn.dfd(q, dq, tau)
    ddq = dyn.fd(q, dq, tau)
    for ours, jacobian in zip(got, (ddq_dq, ddq_dv, ddq_dtau)):
        expected = 2 * np.asarray(jacobian).T @ np.asarray(ddq)
        worst = max(worst, float(np.abs(np.asarray(ours) - expected).max()
                                 / max(1.0, np.abs(expected).max())))
start = time.perf_counter()
for _ in range(5):
    batch(Q, DQ, TAU).block_until_ready()
per_state_ns = (time.perf_counter() - start) / 5 / len(Q) * 1e9
print(json.dumps({"first_batch_s": first_batch_s, "vmap_vs_single": vmap_gap,
                  "grad_vs_dfd": worst, "vmapped_fd_ns_per_state": per_state_ns}))
'''

NOT_A_MODULE = r'''
import sys, symdyn.runtime
from symdyn.errors import SymdynError
try:
    symdyn.runtime.load(sys.argv[1], backend=sys.argv[2])
except SymdynError as error:
    print(f"SymdynError: {error}")
'''

CORE_IMPORT = r'''
import sys, symdyn, symdyn.runtime
print(sorted({m.split(".")[0] for m in sys.modules} & {"casadi", "jax", "jaxlib"}))
'''


def run(command, cwd, env, timeout=1800) -> tuple:
    """``(returncode, stdout, stderr, wall seconds)`` of one child."""
    start = time.perf_counter()
    done = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout)
    return done.returncode, done.stdout, done.stderr, time.perf_counter() - start


def archive(checkout: Path, target: Path) -> str:
    """The checkout's tracked files (uncommitted changes included) unpacked in ``target``;
    returns the commit archived."""
    commit = subprocess.run(["git", "-C", str(checkout), "stash", "create"],
                            capture_output=True, text=True, check=True).stdout.strip()
    commit = commit or "HEAD"
    data = subprocess.run(["git", "-C", str(checkout), "archive", commit],
                          capture_output=True, check=True).stdout
    target.mkdir(parents=True, exist_ok=True)
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        tar.extractall(target, filter="data")
    return commit


def make_venvs(work: Path, source: Path, reuse: bool) -> dict:
    """``{name: bin folder}`` of the three environments, with the install times."""
    bins = {}
    for name, extra in EXTRAS.items():
        venv = work / f"venv_{name}"
        fresh = not (reuse and (venv / "bin" / "python").exists())
        if fresh:
            subprocess.run(["python3", "-m", "venv", str(venv)], check=True)
            command = [str(venv / "bin" / "pip"), "install", "-q", f"{source}{extra}"]
        else:
            command = [str(venv / "bin" / "pip"), "install", "-q", "--no-deps",
                       "--force-reinstall", str(source)]
        code, _, err, wall = run(command, work, dict(os.environ))
        print(f"install {name:7s} ({'fresh' if fresh else 'symdyn only'}): rc {code}, "
              f"{wall:.1f} s")
        if code:
            print(err[-2000:])
            raise SystemExit(1)
        bins[name] = venv / "bin"
    return bins


def check_error(label, result, expected_code, words) -> bool:
    code, out, err, _ = result
    lines = [line for line in err.splitlines() if line.strip()]
    good = (code == expected_code and len(lines) == 1 and "Traceback" not in err
            and all(word in err for word in words))
    print(f"  {'ok  ' if good else 'FAIL'} {label}: rc {code}, stderr {err.strip()[:220]!r}")
    return good


def friction(path: Path, joints) -> tuple:
    """Viscous and Coulomb coefficients of ``joints`` from the URDF's ``<dynamics>``."""
    document = urdf_chains._document(path)
    by_name = {joint.get("name"): joint for joint in document.findall("joint")}
    viscous, coulomb = [], []
    for name in joints:
        element = by_name[name].find("dynamics")
        viscous.append(float(element.get("damping", 0)) if element is not None else 0.0)
        coulomb.append(float(element.get("friction", 0)) if element is not None else 0.0)
    return np.array(viscous), np.array(coulomb)


def pinocchio_values(case, states) -> dict:
    """Pinocchio's M, tau (+ the URDF's friction) and fd: ``aba`` of tau less friction on
    the reduced model, or where Pinocchio cannot reduce the file ("Several frames match"),
    the chain's block of the full model's ``crba`` and ``rnea`` (``urdf_chains._SubModel``)
    solved for the accelerations."""
    import pinocchio
    reference = urdf_chains._reference(pinocchio, case)
    viscous, coulomb = friction(case.path, case.joints)
    values = {"M": [], "tau": [], "fd": []}
    for q, dq, ddq, tau in zip(states["q"], states["dq"], states["ddq"], states["tau"]):
        losses = viscous * dq + coulomb * np.sign(dq)
        mass, torque = reference.mass_and_torque(q, dq, ddq)
        values["M"].append(mass)
        values["tau"].append(torque + losses)
        if isinstance(reference, urdf_chains._Reduced):
            configuration = urdf_chains._configuration(reference.model, q)
            values["fd"].append(pinocchio.aba(reference.model, reference.data, configuration,
                                              dq, tau - losses))
        else:
            _, bias = reference.mass_and_torque(q, dq, np.zeros_like(q))
            values["fd"].append(np.linalg.solve(mass, tau - losses - bias))
    return values


def relative_gap(ours, theirs) -> float:
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    return float(np.abs(ours - theirs).max() / max(1.0, np.abs(theirs).max()))


def careless_input(bins, run_folder, env, urdf: Path, tip: str) -> int:
    """The careless-input checks; returns the number that failed."""
    symdyn = str(bins["casadi"] / "symdyn")
    out = str(run_folder / "careless")
    for suffix in (".URDF", ".xml"):
        (run_folder / f"arm{suffix}").write_text(urdf.read_text())
    cases = [
        ("missing URDF", [symdyn, "emit", "/no/such/arm.urdf", "--tip", tip, "-o", out],
         2, ["/no/such/arm.urdf"]),
        ("missing tip link", [symdyn, "emit", str(urdf), "--tip", "no_such_link", "-o", out],
         2, ["no_such_link", str(urdf)]),
        ("missing base link", [symdyn, "emit", str(urdf), "--base", "no_base", "--tip", tip,
                               "-o", out], 2, ["no_base"]),
        ("--target nonsense", [symdyn, "emit", str(urdf), "--tip", tip, "--target",
                               "nonsense", "-o", out], 2, ["nonsense", "--target"]),
        ("a folder as the robot", [symdyn, "emit", str(urdf.parent), "--tip", tip, "-o", out],
         2, [str(urdf.parent), "folder"]),
        ("a URDF named .URDF", [symdyn, "emit", "arm.URDF", "--tip", "no_such_link", "-o",
                                out], 2, ["no_such_link", "arm.URDF"]),
        ("a URDF named .xml", [symdyn, "emit", "arm.xml", "--tip", "no_such_link", "-o", out],
         2, ["no_such_link", "arm.xml"]),
    ]
    failed = 0
    for label, command, code, words in cases:
        failed += not check_error(label, run(command, run_folder, env), code, words)
    (run_folder / "not_a_module").mkdir(exist_ok=True)
    (run_folder / "not_a_module" / "notes.txt").write_text("hello")
    for backend in ("jax", "casadi", "c"):
        for folder in ("not_a_module", "no_such_folder"):
            result = run([str(bins["jax" if backend == "jax" else "casadi"] / "python"), "-c",
                          NOT_A_MODULE, folder, backend], run_folder, env)
            good = result[0] == 0 and result[1].startswith("SymdynError") and folder in result[1]
            failed += not good
            print(f"  {'ok  ' if good else 'FAIL'} runtime.load({folder!r}, backend="
                  f"{backend!r}): {(result[1] or result[2]).strip()[-220:]!r}")
    return failed


def core_checks(bins, run_folder, env) -> int:
    failed = 0
    code, out, err, wall = run([str(bins["core"] / "python"), "-c", CORE_IMPORT], run_folder,
                               env)
    good = code == 0 and out.strip() == "[]"
    failed += not good
    print(f"  {'ok  ' if good else 'FAIL'} core venv: import symdyn, symdyn.runtime "
          f"imports {out.strip()} of casadi/jax ({wall:.2f} s){err[-300:]}")
    code, out, err, wall = run([str(bins["core"] / "symdyn"), "--help"], run_folder, env)
    failed += code != 0
    print(f"  {'ok  ' if code == 0 else 'FAIL'} symdyn --help: rc {code}, {wall:.2f} s")
    emitted = run_folder / "core_out"
    code, out, err, wall = run([str(bins["core"] / "symdyn"), "emit", "puma560", "--target",
                                "casadi", "-o", str(emitted)], run_folder, env)
    failed += code != 0
    print(f"  {'ok  ' if code == 0 else 'FAIL'} core venv: symdyn emit puma560 --target "
          f"casadi: rc {code}, {wall:.1f} s {err.strip()[-200:]}")
    for backend in ("casadi", "jax"):
        if backend == "jax":
            run([str(bins["core"] / "symdyn"), "emit", "puma560", "--target", "jax", "-o",
                 str(emitted)], run_folder, env)
        code, out, err, _ = run([str(bins["core"] / "python"), "-c", NOT_A_MODULE,
                                 str(emitted / "puma560"), backend], run_folder, env)
        good = f"symdyn[{backend}]" in out
        failed += not good
        print(f"  {'ok  ' if good else 'FAIL'} core venv: load(..., backend={backend!r}): "
              f"{(out or err).strip()[-200:]!r}")
    return failed


def robot_flow(name, bins, run_folder, env, folder: Path) -> int:
    file_name, tip = ROBOTS[name]
    case = urdf_chains.chain_to(folder, file_name, tip)
    failed = 0
    rng = np.random.default_rng(0)
    n = len(case.joints)
    states = {key: rng.uniform(-1, 1, (STATES, n)) for key in ("q", "dq", "ddq", "tau")}
    states_path = run_folder / f"{name}_states.npz"
    np.savez(states_path, **states)
    reference = pinocchio_values(case, states)
    print(f"{name}: {case.path.name} --tip {tip}, {n} joints")
    for venv, target, backends in (("casadi", "casadi", ("casadi",)),
                                   ("casadi", "all", ("c",)), ("jax", "jax", ("jax",))):
        out = run_folder / f"out_{venv}"
        code, _, err, emit_s = run([str(bins[venv] / "symdyn"), "emit", str(case.path),
                                    "--tip", tip, "--target", target, "-o", str(out)],
                                   run_folder, env)
        if code:
            print(f"  FAIL emit --target {target}: rc {code}: {err.strip()[-400:]}")
            failed += 1
            continue
        module = next(path.parent for path in out.glob("*/manifest.json")
                      if json.loads(path.read_text())["joints"][0]["name"] == case.joints[0]
                      and len(json.loads(path.read_text())["joints"]) == n)
        for backend in backends:
            code, stdout, err, wall = run([str(bins[venv] / "python"), "-c", EVALUATE,
                                           str(module), backend, str(states_path)],
                                          run_folder, env)
            if code:
                print(f"  FAIL load {backend}: {err.strip()[-600:]}")
                failed += 1
                continue
            result = json.loads(stdout)
            gaps = {key: max(relative_gap(o, t) for o, t in zip(result["values"][key],
                                                                  reference[key]))
                    for key in ("M", "tau", "fd")}
            good = (tuple(result["joints"]) == case.joints
                    and all(gap <= TOLERANCE for gap in gaps.values()))
            failed += not good
            print(f"  {'ok  ' if good else 'FAIL'} {backend:6s}: emit --target {target} "
                  f"{emit_s:5.1f} s + load and first call {result['first_call_s']:5.1f} s "
                  f"= file to first call {emit_s + result['first_call_s']:5.1f} s; vs "
                  f"Pinocchio " + ", ".join(f"{k} {v:.1e}" for k, v in gaps.items()))
        if venv == "casadi" and target == "all":
            grid = NLP.get(name, NLP_DEFAULT)
            nlp_module = module
            if friction(case.path, case.joints)[1].any():     # sign(dq): not for IPOPT
                smooth, smooth_failed = run_folder / "out_no_coulomb", False
                for smooth_target in ("c", "casadi"):
                    code, _, err, _ = run([str(bins["casadi"] / "symdyn"), "emit",
                                           str(case.path), "--tip", tip, "--target",
                                           smooth_target, "--no-coulomb", "-o", str(smooth)],
                                          run_folder, env)
                    if code:
                        print(f"  FAIL emit --target {smooth_target} --no-coulomb: "
                              f"{err.strip()[-600:]}")
                        failed += 1
                        smooth_failed = True
                if smooth_failed:
                    print("  (the Opti NLP is not run: its module was not emitted)")
                    continue
                nlp_module = smooth / module.name
                print("  (the URDF has Coulomb friction: the NLP uses the module emitted "
                      "with --no-coulomb)")
            code, stdout, err, wall = run([str(bins["casadi"] / "python"), "-c", OPTI,
                                           str(nlp_module), *grid], run_folder, env)
            if code:
                print(f"  FAIL Opti NLP: {err.strip()[-600:]}")
                failed += 1
            else:
                result = json.loads(stdout)
                if "cost" not in result:
                    print(f"  FAIL Opti NLP ({grid[0]} {result['scheme']} intervals over "
                          f"{grid[1]} s, IPOPT): "
                          f"{result['status']} after {result['iterations']} iterations, "
                          f"{result['solve_s']:.1f} s")
                    failed += 1
                    continue
                good = (result["status"] == "Solve_Succeeded" and result["residual"] < 1e-7
                        and result["fd_gap"] < 1e-12)
                failed += not good
                print(f"  {'ok  ' if good else 'FAIL'} Opti NLP ({grid[0]} {result['scheme']} "
                      f"intervals over {grid[1]} s, IPOPT): {result['status']}, "
                      f"{result['iterations']} iterations, {result['solve_s']:.2f} s, cost "
                      f"{result['cost']:.4g}; its constraints with the C module's fd at the "
                      f"optimum {result['residual']:.1e}, the CasADi fd against the C fd along "
                      f"it {result['fd_gap']:.1e}; its inputs by RK4 with "
                      f"{result['substeps']} substeps end {result['fine_error']:.1e} rad from "
                      f"the goal (open loop: the hold's modes grow at {result['growth']:.1f} "
                      f"1/s, the fastest is {result['fastest']:.3g} 1/s) ({wall:.1f} s in all)")
        if venv == "jax":
            code, stdout, err, wall = run([str(bins["jax"] / "python"), "-c", JAX,
                                           str(module)], run_folder, env)
            if code:
                print(f"  FAIL jax snippet: {err.strip()[-600:]}")
                failed += 1
            else:
                result = json.loads(stdout)
                good = result["vmap_vs_single"] <= 1e-12 and result["grad_vs_dfd"] <= 1e-10
                failed += not good
                print(f"  {'ok  ' if good else 'FAIL'} jax.jit(jax.vmap(fd)) over 1000 states:"
                      f" first batch {result['first_batch_s']:.1f} s from start, "
                      f"{result['vmapped_fd_ns_per_state']:.0f} ns/state, vs single calls "
                      f"{result['vmap_vs_single']:.1e}; jax.grad(loss) vs 2 dfd^T fd "
                      f"{result['grad_vs_dfd']:.1e}")
    return failed


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=Path, required=True,
                        help="a folder of your own (created): venvs, emitted modules, cache")
    parser.add_argument("--robots", nargs="*", default=["kinova", "xarm7", "so100", "z1"],
                        choices=sorted(ROBOTS))
    parser.add_argument("--reuse-venvs", action="store_true",
                        help="keep the venvs of an earlier run, reinstalling symdyn only")
    arguments = parser.parse_args()
    work = arguments.work.resolve()
    work.mkdir(parents=True, exist_ok=True)
    folder = urdf_chains.robots_folder()
    if folder is None:
        print("the reference side needs example-robot-data (and pin): run with the test "
              "extras' Python")
        return 2
    source = work / "src"
    if source.exists():
        shutil.rmtree(source)
    commit = archive(CHECKOUT, source)
    print(f"archived {commit[:12]} of {CHECKOUT} into {source}; load {os.getloadavg()}")
    bins = make_venvs(work, source, arguments.reuse_venvs)
    run_folder = work / "run"
    run_folder.mkdir(exist_ok=True)
    env = {key: value for key, value in os.environ.items()
           if key not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["SYMDYN_CACHE_DIR"] = str(work / "cache")
    failed = core_checks(bins, run_folder, env)
    print("careless input:")
    urdf = next(folder.rglob(ROBOTS["kinova"][0]))
    failed += careless_input(bins, run_folder, env, urdf, ROBOTS["kinova"][1])
    for name in arguments.robots:
        failed += robot_flow(name, bins, run_folder, env, folder)
    print(f"{failed} check(s) failed; load {os.getloadavg()}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
