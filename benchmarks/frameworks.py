"""symdyn inside CasADi and JAX, side by side with adam-robotics (and casadi-kin-dyn where
it installs), on the UR5 and the Panda from the same URDF.

    python benchmarks/frameworks.py [--robots ur5 panda] [--states 10000] [--repeat 3]
                                    [--trajopt-intervals 20] [--json FILE] [--clock cpu|wall]

Needs ``pip install 'symdyn[bench]'`` (casadi, jax, adam-robotics 0.5.0, liecasadi) and gcc.
Measured, for each robot:

* CasADi, per evaluation of M, tau (inverse dynamics), fd (forward dynamics) and the
  Jacobian of fd with respect to (q, dq, tau): in CasADi's virtual machine (a
  ``Function.map`` over 1000 states, serial, divided by 1000, called with ``casadi.DM``
  inputs: the VM's own time, no Python; the same call with numpy arrays is listed too,
  which adds SWIG's conversion of every input and output entry),
  one call from Python with numpy arrays, and after ``generate()`` + ``gcc -O3`` (the
  library loaded with ``casadi.external`` and timed the same way, and called from a C
  timing loop, :data:`TIMING_LOOP`: the generated code alone, no map or Python dispatch);
  ``n_nodes()`` of each.  Two reference rows: ``product`` (one multiplication: the cost
  of a call) and ``trigonometry`` (sin and cos of every joint angle, which every library's
  M, tau and fd must compute: the floor under them in C, libm's sin and cos), and
  ``trigonometry-c``, the same rebuilt for target "c" (the polynomial).
  symdyn's Jacobian row is CasADi's AD of symdyn's fd; ``dfd`` (symdyn's analytic
  derivatives) is listed as a row of its own.  symdyn's functions are timed built for
  both targets (``casadi_function(name, target=...)``): ``symdyn`` rows ``"vm"`` (the
  default), ``symdyn-c`` rows ``"c"`` (built for generate(): no library calls).
* JAX, symdyn's functions jitted by ``jax.jit`` (XLA's default options) and by the
  generated module's ``jit`` (``jax.jit`` with its ``COMPILER_OPTIONS``: XLA:CPU's classic
  fusion emitters, 512-bit vectors where the CPU has them), side by side: one state (a call
  from Python, dispatch included) and ``jax.vmap`` over ``--states`` states, per state
  (and the first batched call's wall time: tracing, XLA's compile and one run); beside them symdyn's C blocked batch
  (``dyn.fd(Q, DQ, TAU)`` of the C module) per state; adam's JAX functions the same way
  (fixed-base as below, fd by ``jnp.linalg.solve``) where they run; and the opt-in
  C-backed functions (``symdyn.runtime.frameworks.c_jax_function``: ``jax.pure_callback``
  into the C blocked batch, ``jax.custom_jvp`` from dtau/dfd), single, vmapped, and
  ``jax.vmap(jax.jacfwd(...))`` of tau and fd beside the same of the pure functions.
* The IPOPT solve of ``examples/trajopt_arm.py`` (UR5) with symdyn's fd and with adam's.

Times are the process's CPU time (``--clock cpu``, all threads; ``--clock wall`` for
wall time), the least of ``--repeat`` runs; the load average at the start is printed.

adam's functions are floating-base ones (base pose H, base velocity); they are wrapped as
fixed-base functions of the joints by calling them with H = I and zero base velocity
inside an SX Function (CasADi folds the constants), M and h taken at the joint block;
adam's ``aba_fun`` is the floating-base ABA (its base accelerates), so its fixed-base fd
is ``casadi.solve(M, tau - h)`` on those (SX, symbolic QR) and its tau is ``M ddq + h``.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import symdyn
from symdyn.runtime.frameworks import c_jax_function
from symdyn.runtime.manifest import read_manifest, target_files
from symdyn.runtime.numba_module import import_module_file

ROOT = Path(__file__).resolve().parent.parent
URDFS = {"ur5": (ROOT / "tests/data/urdf/ur5_robot.urdf", "tool0"),
         "panda": (ROOT / "tests/data/urdf/panda.urdf", "panda_hand")}
GRAVITY = 9.81

#: A C timing loop over a ``generate()``d CasADi function (found by name in its shared
#: library): the least CPU time per evaluation over 1000 states, no Python, no
#: ``casadi.external``/``map`` dispatch.
TIMING_LOOP = r"""// time a casadi generate()d function over many states: CPU time per evaluation
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
typedef long long int casadi_int;
typedef int (*eval_t)(const double**, double**, casadi_int*, double*, int);
typedef int (*work_t)(casadi_int*, casadi_int*, casadi_int*, casadi_int*);
typedef casadi_int (*count_t)(void);
typedef const casadi_int* (*sp_t)(casadi_int);
static double now(void) { struct timespec t; clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
static casadi_int nnz(const casadi_int* sp) { casadi_int nc = sp[1]; return sp[2] == 1 ? sp[0] * sp[1] : sp[2 + nc]; }
int main(int argc, char** argv) {
  void* h = dlopen(argv[1], RTLD_NOW); char b[256]; const char* name = argv[2];
  int states = 1000, reps = atoi(argv[3]);
  snprintf(b, 256, "%s", name); eval_t f = (eval_t)dlsym(h, b);
  snprintf(b, 256, "%s_work", name); work_t w = (work_t)dlsym(h, b);
  snprintf(b, 256, "%s_n_in", name); casadi_int n_in = ((count_t)dlsym(h, b))();
  snprintf(b, 256, "%s_n_out", name); casadi_int n_out = ((count_t)dlsym(h, b))();
  snprintf(b, 256, "%s_sparsity_in", name); sp_t spi = (sp_t)dlsym(h, b);
  snprintf(b, 256, "%s_sparsity_out", name); sp_t spo = (sp_t)dlsym(h, b);
  casadi_int sa, sr, si, sw; w(&sa, &sr, &si, &sw);
  const double** arg = calloc(sa + 1, sizeof(double*)); double** res = calloc(sr + 1, sizeof(double*));
  casadi_int* iw = calloc(si + 1, sizeof(casadi_int)); double* wk = calloc(sw + 1, sizeof(double));
  double* in[8]; double* out[8]; casadi_int ni[8], no[8];
  srand(1);
  for (int i = 0; i < n_in; i++) { ni[i] = nnz(spi(i)); in[i] = malloc(sizeof(double) * ni[i] * states);
    for (int k = 0; k < ni[i] * states; k++) in[i][k] = 2.0 * rand() / RAND_MAX - 1.0; }
  for (int i = 0; i < n_out; i++) { no[i] = nnz(spo(i)); out[i] = malloc(sizeof(double) * no[i] * states); }
  double best = 1e30, sum = 0;
  for (int r = 0; r < reps; r++) {
    double t0 = now();
    for (int s = 0; s < states; s++) {
      for (int i = 0; i < n_in; i++) arg[i] = in[i] + ni[i] * s;
      for (int i = 0; i < n_out; i++) res[i] = out[i] + no[i] * s;
      f(arg, res, iw, wk, 0);
    }
    double t = now() - t0; if (t < best) best = t;
  }
  for (int i = 0; i < n_out; i++) for (int k = 0; k < no[i] * states; k++) sum += out[i][k];
  printf("%s %.1f ns per evaluation (checksum %g)\\n", name, best / states * 1e9, sum);
  return 0;
}
"""


def code_digest() -> str:
    """The first 12 hex digits of the sha256 of symdyn's code that emits a module (the
    package's Python files and the templates), so that a folder another version emitted
    is not reused."""
    digest = hashlib.sha256()
    for path in sorted([*(ROOT / "symdyn").rglob("*.py"), *(ROOT / "templates").rglob("*.jinja")]):
        digest.update(str(path.relative_to(ROOT)).encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:12]


def symdyn_folder(robot: str, work: Path) -> Path:
    """The robot's URDF emitted for C, casadi and jax by this checkout's code (kept in
    ``work`` between runs, under the code's :func:`code_digest`)."""
    path, tip = URDFS[robot]
    model = symdyn.load_robot(path, tip=tip)
    work = work / f"emitted_by_{code_digest()}"
    folder = work / model.name
    try:                                          # each backend's files, as listed
        manifest = read_manifest(folder)
        for backend in ("c", "casadi", "jax"):
            target_files(folder, manifest, backend)
    except symdyn.SymdynError:                    # not emitted yet, or not for all three
        symdyn.emit(symdyn.derive(model), ("c", "casadi", "jax"), work)
    return folder


def generated_module(folder: Path, backend: str):
    """The generated Python module of ``backend`` (``"casadi"``, ``"jax"``) in ``folder``,
    imported from the file the manifest's ``targets`` name for it."""
    return import_module_file(target_files(folder, read_manifest(folder), backend)[0])


def joint_names(folder: Path) -> list:
    return [joint["name"] for joint in json.loads((folder / "manifest.json").read_text())["joints"]]


#: The options of adam's Functions (:func:`adam_functions`, :func:`with_friction`):
#: CasADi's common subexpression elimination, as symdyn's "vm" Functions have their
#: common subexpressions once (the casadi template's for_target), so that both sides have
#: them merged.
ADAM_OPTIONS = {"cse": True}


def adam_functions(urdf: Path, joints: list, options=None):
    """adam's M(q), tau(q, dq, ddq), fd(q, dq, tau) as fixed-base SX Functions of the
    URDF file ``urdf`` (:func:`adam_robot` gives the one for a robot), built with
    ``options`` (default :data:`ADAM_OPTIONS`)."""
    import casadi
    from adam.casadi import KinDynComputations

    computations = KinDynComputations(str(urdf), joints,
                                      gravity=np.array([0, 0, -GRAVITY, 0, 0, 0]))
    n = len(joints)
    mass, bias = computations.mass_matrix_fun(), computations.bias_force_fun()
    q, dq, a = (casadi.SX.sym(name, n) for name in ("q", "dq", "ddq"))
    identity, still = casadi.SX.eye(4), casadi.SX.zeros(6)
    M = mass(identity, q)[6:, 6:]
    h = bias(identity, q, still, dq)[6:]
    options = ADAM_OPTIONS if options is None else options
    return {"M": casadi.Function("M", [q], [M], options),
            "tau": casadi.Function("tau", [q, dq, a], [casadi.mtimes(M, a) + h], options),
            "fd": casadi.Function("fd", [q, dq, a], [casadi.solve(M, a - h)], options)}


def adam_robot(robot: str, work: Path) -> Path:
    """The URDF file to give adam for ``robot``: the robot's own (``URDFS``), or for
    the Panda a copy of its URDF in ``work`` with the two finger joints fixed (adam 0.5.0's
    crba fails on the Panda's URDF given the seven arm joints: "Lhs is 6x6 and rhs is
    12x1"; symdyn's chain to panda_hand holds the fingers fixed at their zero opening, so
    the two describe the same robot: checked below, M, tau and fd agree to 1e-9).
    ``URDFS`` is left as it is."""
    path, _ = URDFS[robot]
    if robot != "panda":
        return path
    text = re.sub(r'(<joint name="panda_finger_joint\d" type=)"prismatic"', r'\1"fixed"',
                  path.read_text())
    copy = work / "panda_fingers_fixed.urdf"
    copy.write_text(re.sub(r"\s*<mimic[^>]*/>", "", text))
    return copy


def with_friction(functions: dict, friction, options=None) -> dict:
    """adam's tau and fd with symdyn's joint friction F(dq) (the URDF's damping, which adam
    0.5.0 leaves out: the Panda's is 0.003 dq, the UR5's none) added to h: tau + F(dq) and
    fd(q, dq, tau - F(dq)), so that both libraries compute the same functions; built with
    ``options`` (default :data:`ADAM_OPTIONS`)."""
    import casadi
    options = ADAM_OPTIONS if options is None else options
    n = functions["fd"].size1_in(0)
    q, dq, a = (casadi.SX.sym(name, n) for name in ("q", "dq", "a"))
    force = friction(dq)
    return {"M": functions["M"],
            "tau": casadi.Function("tau", [q, dq, a], [functions["tau"](q, dq, a) + force],
                                   options),
            "fd": casadi.Function("fd", [q, dq, a], [functions["fd"](q, dq, a - force)],
                                  options)}


def jacobian_of(fd):
    """CasADi's AD of fd(q, dq, tau) with respect to all three, one (n, 3n) output."""
    import casadi
    n = fd.size1_in(0)
    q, dq, tau = (casadi.SX.sym(name, n) for name in ("q", "dq", "tau"))
    return casadi.Function("J", [q, dq, tau], [casadi.jacobian(fd(q, dq, tau),
                                                               casadi.vertcat(q, dq, tau))])


#: The clock of :func:`best_of`: the process's CPU time (all its threads; ``--clock cpu``,
#: steadier than wall time on a loaded machine) or wall time (``--clock wall``).
CLOCKS = {"cpu": time.process_time, "wall": time.perf_counter}
CLOCK = {"now": time.process_time}


def best_of(repeat: int, run) -> float:
    """Least seconds of ``repeat`` runs of ``run()`` by ``CLOCK``."""
    now = CLOCK["now"]
    times = []
    for _ in range(repeat):
        begin = now()
        run()
        times.append(now() - begin)
    return min(times)


def casadi_timings(function, arguments, repeat: int, work: Path) -> dict:
    """Per evaluation, in microseconds: in the VM (map over 1000 states), from Python,
    and compiled by gcc -O3; the mapped calls with ``casadi.DM`` inputs (``*_us``) and
    with numpy arrays in and out (``*_numpy_us``, which adds SWIG's conversion of every
    entry: for a fast function, most of the time)."""
    import casadi
    count = 1000
    columns = [np.tile(np.asarray(a, dtype=float).reshape(-1, 1), (1, count)) for a in arguments]
    matrices = [casadi.DM(column) for column in columns]
    mapped = function.map(count)
    calls = 200
    python = best_of(repeat, lambda: [function.call(arguments) for _ in range(calls)]) / calls
    source = work / f"{function.name()}_{abs(hash(function.serialize())) % 10**8}.c"
    generated = function.generate(source.name)
    Path(generated).replace(source)
    library = source.with_suffix(".so")
    subprocess.run(["gcc", "-O3", "-march=native", "-fPIC", "-shared", str(source), "-o",
                    str(library), "-lm"], check=True, capture_output=True, timeout=1200)
    compiled = casadi.external(function.name(), str(library)).map(count)
    times = {"python_us": python * 1e6, "n_nodes": function.n_nodes(),
             "c_loop_ns": c_loop_ns(library, function.name(), work)}
    for label, evaluated in (("vm", mapped), ("compiled", compiled)):
        times[f"{label}_us"] = best_of(repeat, lambda: evaluated.call(matrices)) / count * 1e6
        times[f"{label}_numpy_us"] = best_of(repeat, lambda: evaluated.call(columns)) \
            / count * 1e6
    return times


def c_loop_ns(library: Path, name: str, work: Path) -> float:
    """CPU ns per evaluation of ``name`` in ``library`` by :data:`TIMING_LOOP`."""
    driver = work / "casadi_timing_loop"
    if not driver.is_file():
        source = work / "casadi_timing_loop.c"
        source.write_text(TIMING_LOOP)
        subprocess.run(["gcc", "-O2", str(source), "-o", str(driver), "-ldl"], check=True,
                       capture_output=True, timeout=600)
    output = subprocess.run([str(driver), str(library), name, "30"], check=True,
                            capture_output=True, text=True, timeout=600).stdout
    return float(output.split()[1])


def reference_functions(n: int) -> dict:
    """What every library's M, tau and fd must compute at least: sin and cos of each joint
    angle (``trigonometry``), beside a one-multiplication Function (``product``: the
    cost of a call)."""
    import casadi
    q = casadi.SX.sym("q", n)
    return {"product": casadi.Function("product", [q], [q[0] * q[1]]),
            "trigonometry": casadi.Function(
                "trigonometry", [q], [casadi.sum1(casadi.sin(q)) + casadi.sum1(casadi.cos(q))])}


def casadi_table(robot: str, folder: Path, repeat: int, work: Path) -> dict:
    ours = symdyn.runtime.load(folder, backend="casadi")
    n = ours.n
    generator = np.random.default_rng(1)
    q, dq, ddq = generator.uniform(-1, 1, (3, n))
    reference = symdyn.runtime.load(folder, backend="c")
    tau = reference.tau(q, dq, ddq)
    symdyn_functions = {name: ours.casadi_function(name) for name in ("M", "tau", "fd")}
    symdyn_functions["J_fd"] = jacobian_of(symdyn_functions["fd"])
    symdyn_functions["dfd"] = ours.casadi_function("dfd")
    for_c = {name: ours.casadi_function(name, target="c") for name in ("M", "tau", "fd")}
    for_c["J_fd"] = jacobian_of(for_c["fd"])
    for_c["dfd"] = ours.casadi_function("dfd", target="c")
    references = reference_functions(n)
    rebuild = generated_module(folder, "casadi").for_target
    references["trigonometry-c"] = rebuild(references["trigonometry"], "c")  # the polynomial
    libraries = {"reference": references, "symdyn": symdyn_functions, "symdyn-c": for_c}
    try:
        peer = with_friction(adam_functions(adam_robot(robot, work), joint_names(folder)),
                             ours.casadi_function("friction"))
        peer["J_fd"] = jacobian_of(peer["fd"])
        libraries["adam"] = peer
        agreement = {name: float(np.abs(np.array(peer[name].call(args)[0]).reshape(-1)
                                        - reference.call(name, *args).reshape(-1)).max())
                     for name, args in (("M", [q]), ("tau", [q, dq, ddq]), ("fd", [q, dq, tau]))}
    except Exception as error:                     # a peer that does not run: say why
        agreement = {"error": f"{type(error).__name__}: {error}"}
    inputs = {"M": [q], "tau": [q, dq, ddq], "fd": [q, dq, tau], "J_fd": [q, dq, tau],
              "dfd": [q, dq, tau], "product": [q], "trigonometry": [q],
              "trigonometry-c": [q]}
    rows = {}
    for library, functions in libraries.items():
        for name, function in functions.items():
            rows[f"{library} {name}"] = casadi_timings(function, inputs[name], repeat, work)
    return {"rows": rows, "adam_agreement": agreement}


def jax_table(folder: Path, states: int, repeat: int) -> dict:
    """symdyn's JAX functions, jitted by ``jax.jit`` (XLA's default options) and by the
    module's ``jit`` (its ``COMPILER_OPTIONS``), single and vmapped, in the same run, beside
    the C module's blocked batch."""
    import jax
    ours = symdyn.runtime.load(folder, backend="jax")
    module_jit = generated_module(folder, "jax").jit
    c_module = symdyn.runtime.load(folder, backend="c")
    n = ours.n
    generator = np.random.default_rng(2)
    Q, DQ, DDQ = generator.uniform(-1, 1, (3, states, n))
    TAU = c_module.tau(Q, DQ, DDQ)
    rows = {}
    for name, inputs in (("M", (Q,)), ("tau", (Q, DQ, DDQ)), ("fd", (Q, DQ, TAU)),
                         ("dfd", (Q, DQ, TAU))):
        pure = ours.jax_function(name)
        one = [x[0] for x in inputs]
        row = {"c_blocked_ns_per_state": best_of(repeat, lambda: c_module.call(name, *inputs))
               / states * 1e9}
        for label, jit in (("jax", jax.jit), ("module", module_jit)):
            single, batch = jit(pure), jit(jax.vmap(pure))
            jax.block_until_ready(single(*one))
            begin = time.perf_counter()
            jax.block_until_ready(batch(*inputs))           # traces, compiles and runs
            row[f"{label}_vmap_compile_s"] = time.perf_counter() - begin
            calls = 200
            row[f"{label}_single_us"] = best_of(repeat, lambda: [
                jax.block_until_ready(single(*one)) for _ in range(calls)]) / calls * 1e6
            row[f"{label}_vmap_ns_per_state"] = best_of(
                repeat, lambda: jax.block_until_ready(batch(*inputs))) / states * 1e9
        if name != "dfd":                   # the opt-in C-backed path (pure_callback)
            single, batch = (jax.jit(c_jax_function(c_module, name)),
                             jax.jit(jax.vmap(c_jax_function(c_module, name))))
            jax.block_until_ready(batch(*inputs))
            row["c_callback_single_us"] = best_of(repeat, lambda: [
                jax.block_until_ready(single(*one)) for _ in range(calls)]) / calls * 1e6
            row["c_callback_vmap_ns_per_state"] = best_of(
                repeat, lambda: jax.block_until_ready(batch(*inputs))) / states * 1e9
            if name in ("tau", "fd"):       # jax.vmap(jax.jacfwd) through custom_jvp
                jacobian = jax.jit(jax.vmap(jax.jacfwd(c_jax_function(c_module, name),
                                                       argnums=(0, 1, 2))))
                pure_jacobian = module_jit(jax.vmap(jax.jacfwd(pure, argnums=(0, 1, 2))))
                for label, jitted in (("c_callback", jacobian), ("module", pure_jacobian)):
                    jax.block_until_ready(jitted(*inputs))
                    row[f"{label}_vmap_jacfwd_ns_per_state"] = best_of(
                        repeat, lambda: jax.block_until_ready(jitted(*inputs))) / states * 1e9
        rows[name] = row
    return rows


def adam_jax_functions(robot: str, joints: list) -> dict:
    """adam's JAX M(q), tau(q, dq, ddq), fd(q, dq, tau), fixed-base as for CasADi.

    On jax 0.10 adam 0.5.0 fails inside jit wherever it converts a jax array
    (``asarray(..., device=)``: 'SingleDeviceSharding' object has no attribute 'spec'), so
    H = I is a numpy constant and gravity is adam's default (9.80665 m/s^2: tau and fd then
    differ from symdyn's 9.81 by that, M does not)."""
    import jax.numpy as jnp
    from adam.jax import KinDynComputations

    path, _ = URDFS[robot]
    computations = KinDynComputations(str(path), joints)
    identity, still = np.eye(4), np.zeros(6)

    def mass(q):
        return computations.mass_matrix(identity, q)[6:, 6:]

    def bias(q, dq):
        return computations.bias_force(identity, q, still, dq)[6:]

    return {"M": mass,
            "tau": lambda q, dq, a: mass(q) @ a + bias(q, dq),
            "fd": lambda q, dq, tau: jnp.linalg.solve(mass(q), tau - bias(q, dq))}


def adam_jax_table(robot: str, folder: Path, states: int, repeat: int) -> dict:
    """adam's JAX functions jitted, single and vmapped, as :func:`jax_table`; or why they
    do not run."""
    import jax
    jax.config.update("jax_enable_x64", True)          # as symdyn's modules do
    c_module = symdyn.runtime.load(folder, backend="c")
    n = c_module.n
    generator = np.random.default_rng(2)
    Q, DQ, DDQ = generator.uniform(-1, 1, (3, states, n))
    TAU = c_module.tau(Q, DQ, DDQ)
    try:
        functions = adam_jax_functions(robot, joint_names(folder))
        rows = {}
        for name, inputs in (("M", (Q,)), ("tau", (Q, DQ, DDQ)), ("fd", (Q, DQ, TAU))):
            single, batch = jax.jit(functions[name]), jax.jit(jax.vmap(functions[name]))
            one = [x[0] for x in inputs]
            error = np.abs(np.asarray(single(*one)) - c_module.call(name, *one)).max()
            calls = 200
            single_us = best_of(repeat, lambda: [jax.block_until_ready(single(*one))
                                                 for _ in range(calls)]) / calls * 1e6
            try:
                jax.block_until_ready(batch(*inputs))
                batch_ns = best_of(repeat, lambda: jax.block_until_ready(batch(*inputs))) \
                    / states * 1e9
            except Exception as failure:              # adam 0.5.0 on jax 0.10 under vmap
                batch_ns = f"fails: {type(failure).__name__}: {str(failure)[:80]}"
            rows[name] = {"jax_single_us": single_us, "jax_vmap_ns_per_state": batch_ns,
                          "max_difference_from_symdyn": float(error)}
        return rows
    except Exception as error:
        return {"error": f"{type(error).__name__}: {str(error).splitlines()[0][:160]}"}


def trajopt_times(intervals: int, work: Path) -> dict:
    """IPOPT on examples/trajopt_arm.py (UR5, the bundled ur5_urdf: the same URDF) with
    symdyn's fd and with adam's."""
    sys.path.insert(0, str(ROOT / "examples"))
    import trajopt_arm
    results = {"symdyn": trajopt_arm.solve("ur5_urdf", intervals=intervals)}
    try:
        peer = adam_functions(URDFS["ur5"][0], joint_names(symdyn_folder("ur5", work)))["fd"]
        results["adam"] = trajopt_arm.solve("ur5_urdf", intervals=intervals, backend_fd=peer)
    except Exception as error:
        results["adam"] = {"error": f"{type(error).__name__}: {error}"}
    return {library: ({key: result[key] for key in ("seconds", "ipopt_seconds", "iterations",
                                                    "status", "cost", "end_position_error")}
                      if "error" not in result else result)
            for library, result in results.items()}


def casadi_kin_dyn_status() -> str:
    try:
        import casadi_kin_dyn  # noqa: F401
        return "installed (not timed here)"
    except ImportError:
        return "not installed: `pip install casadi-kin-dyn` finds no distribution"


def report(results: dict) -> str:
    lines = []
    for robot, tables in results["robots"].items():
        lines.append(f"## {robot}: CasADi, per evaluation (us); n_nodes; (numpy): the same "
                     "map called with numpy arrays")
        lines.append(f"{'function':<24s}{'VM':>9s}{'Python':>9s}{'gcc -O3':>9s}"
                     f"{'C loop ns':>11s}{'n_nodes':>9s}{'VM (numpy)':>12s}{'gcc (numpy)':>12s}")
        for row, values in tables["casadi"]["rows"].items():
            lines.append(f"{row:<24s}{values['vm_us']:>9.2f}{values['python_us']:>9.2f}"
                         f"{values['compiled_us']:>9.3f}{values['c_loop_ns']:>11.1f}"
                         f"{values['n_nodes']:>9d}"
                         f"{values['vm_numpy_us']:>12.2f}{values['compiled_numpy_us']:>12.3f}")
        lines.append(f"adam vs symdyn's C (max abs difference): {tables['casadi']['adam_agreement']}")
        lines.append(f"## {robot}: JAX vs C blocked batch; jax.jit (XLA's defaults) | the "
                     "module's jit (COMPILER_OPTIONS)")
        lines.append(f"{'function':<16s}{'single us':>11s}{'vmap ns/state':>15s}"
                     f"{'single us':>11s}{'vmap ns/state':>15s}{'C ns/state':>12s}"
                     f"{'ratio':>7s}{'compile s':>11s}")
        for name, values in tables["jax"].items():
            lines.append(f"{'symdyn ' + name:<16s}{values['jax_single_us']:>11.2f}"
                         f"{values['jax_vmap_ns_per_state']:>15.1f}"
                         f"{values['module_single_us']:>11.2f}"
                         f"{values['module_vmap_ns_per_state']:>15.1f}"
                         f"{values['c_blocked_ns_per_state']:>12.1f}"
                         f"{values['module_vmap_ns_per_state'] / values['c_blocked_ns_per_state']:>7.1f}"
                         f"{values['module_vmap_compile_s']:>11.1f}")
        lines.append(f"## {robot}: the opt-in C-backed JAX functions (c_jax_function: "
                     "pure_callback into the C blocked batch, custom_jvp from dtau/dfd)")
        lines.append(f"{'function':<16s}{'single us':>11s}{'vmap ns/state':>15s}"
                     f"{'vmap(jacfwd) ns/state: C-backed':>34s}{'pure (module jit)':>19s}")
        for name, values in tables["jax"].items():
            if "c_callback_single_us" not in values:
                continue
            jacobians = (f"{values['c_callback_vmap_jacfwd_ns_per_state']:>34.1f}"
                         f"{values['module_vmap_jacfwd_ns_per_state']:>19.1f}"
                         if "c_callback_vmap_jacfwd_ns_per_state" in values else "")
            lines.append(f"{'symdyn ' + name:<16s}{values['c_callback_single_us']:>11.2f}"
                         f"{values['c_callback_vmap_ns_per_state']:>15.1f}{jacobians}")
        if "error" in tables["adam_jax"]:
            lines.append(f"adam JAX: {tables['adam_jax']['error']}")
        else:
            for name, values in tables["adam_jax"].items():
                batch = values["jax_vmap_ns_per_state"]
                batch = f"{batch:>15.1f}" if isinstance(batch, float) else f"  vmap {batch}"
                lines.append(f"{'adam ' + name:<16s}{values['jax_single_us']:>11.2f}{batch}"
                             f"  (max |adam - symdyn| "
                             f"{values['max_difference_from_symdyn']:.1e})")
    if "trajopt" in results:
        lines.append("## IPOPT, examples/trajopt_arm.py (ur5_urdf)")
        for library, values in results["trajopt"].items():
            lines.append(f"{library:<8s}{values}")
    lines.append(f"casadi-kin-dyn: {results['casadi_kin_dyn']}")
    lines.append(f"clock: {results['clock']}; load average at the start "
                 f"{', '.join(f'{x:.1f}' for x in results['load_average'])}")
    return "\n".join(lines)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=["ur5", "panda"], choices=list(URDFS))
    parser.add_argument("--states", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--trajopt-intervals", type=int, default=20,
                        help="0: skip the IPOPT comparison")
    parser.add_argument("--work", default=str(Path(tempfile.gettempdir()) / "symdyn-frameworks"))
    parser.add_argument("--json", default=None)
    parser.add_argument("--clock", choices=list(CLOCKS), default="cpu",
                        help="cpu: the process's CPU time (default, steadier under load); "
                             "wall: wall-clock time")
    arguments = parser.parse_args(argv)
    CLOCK["now"] = CLOCKS[arguments.clock]
    work = Path(arguments.work)
    work.mkdir(parents=True, exist_ok=True)
    results = {"robots": {}, "casadi_kin_dyn": casadi_kin_dyn_status(),
               "clock": arguments.clock, "load_average": list(os.getloadavg())}
    for robot in arguments.robots:
        folder = symdyn_folder(robot, work)
        results["robots"][robot] = {
            "casadi": casadi_table(robot, folder, arguments.repeat, work),
            "jax": jax_table(folder, arguments.states, arguments.repeat),
            "adam_jax": adam_jax_table(robot, folder, arguments.states, arguments.repeat)}
    if arguments.trajopt_intervals:
        results["trajopt"] = trajopt_times(arguments.trajopt_intervals, work)
    print(report(results))
    if arguments.json:
        Path(arguments.json).write_text(json.dumps(results, indent=1, default=str))
    return results


if __name__ == "__main__":
    main()
