"""The EMITTED contact functions of whole URDF trees against Pinocchio (issue 23, item 6):
ANYmal on its four feet (point contacts) and TALOS (reduced) on both soles (6-D contacts),
read and emitted as a user would (``symdyn emit ROBOT.urdf --floating --contacts SET
--task-frames FRAMES``), loaded in C (and numba where asked) and compared with Pinocchio's
model of the same file (:class:`tree_emitted_cases.PinocchioOfFile`).

At ``--states`` random states (:func:`symdyn.checks.tree.random_tree_states`: joints in
[-pi, pi], the base at a position in [-1, 1]^3 with a uniform random unit quaternion; v,
tau standard normal), with Pinocchio's calls of :mod:`pinocchio_contacts`
(docs/PINOCCHIO_CONTACTS.md):

* ``contact_dynamics_<set>``: q'' and lambda against ``constraintDynamics`` (LOCAL contacts,
  ``ProximalSettings()``: mu = 0), the torque given to Pinocchio less the URDF's joint
  friction (which the emitted h has and Pinocchio's does not); with ``--baumgarte KP,KD``
  the module is emitted with those gains and Pinocchio's contact models get the same
  ``m_baumgarte_parameters`` and, for Kp > 0, the same random anchors;
* ``impulse_dynamics_<set>``: v+ and the impulses against ``impulseDynamics`` (r = 0);
* ``centroidal_map``, ``centroidal_drift``, ``centroidal_inertia`` against
  ``computeCentroidalMap``, ``computeCentroidalMapTimeVariation`` times v and ``ccrba``'s
  ``data.Ig``;
* ``task_space_inertia_<frame>``: Lambda against the inverse of ``computeDelassusMatrix``
  of one LOCAL contact on the frame, and J_bar against M^-1 J^T Lambda (Pinocchio's
  ``crba`` and ``computeFrameJacobian(LOCAL)``).

The error of a quantity at one state is ``max |ours - Pinocchio| / max |Pinocchio|``; the
table gives the worst over the states (:data:`TOLERANCE`, the issue's 1e-10).

Not a test (TALOS's emission and compile take minutes): ``python tests/tree_contact_cases.py
[--states 100] [--robots anymal,talos_reduced] [--backends c] [--baumgarte KP,KD]
[--output FOLDER [--reuse]]``; tests/test_tree_contact_cases.py runs :func:`compare_module`
on the shared Solo12 module.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from tree_emitted_cases import PinocchioOfFile, emit_robot, relative  # noqa: E402
from tree_urdf_cases import CASES, pinocchio_configuration  # noqa: E402

TOLERANCE = 1e-10
QUANTITIES = ("a", "lambda", "v+", "impulses", "A_G", "A_G' v", "I_G", "Lambda", "J_bar")


@dataclass(frozen=True)
class ContactCase:
    """A robot of :data:`tree_urdf_cases.CASES` with the contact sets and task frames
    emitted for it."""

    name: str
    contact_sets: tuple
    task_frames: tuple


CONTACT_CASES = (
    ContactCase("anymal", ("LF_FOOT,RF_FOOT,LH_FOOT,RH_FOOT",), ("LF_FOOT", "RH_FOOT:3d")),
    ContactCase("talos_reduced", ("left_sole_link:6d,right_sole_link:6d",),
                ("arm_left_7_link", "left_sole_link:3d")),
)


class Reference:
    """Pinocchio's model of a robot and the conversion of symdyn's q to its q."""

    def __init__(self, model, robot):
        self.model, self.robot = model, robot

    def configuration(self, q) -> np.ndarray:
        from types import SimpleNamespace
        return pinocchio_configuration(self.model, SimpleNamespace(nq=self.robot.nq), q)


def _update(worst: dict, name: str, ours, theirs) -> None:
    worst[name] = max(worst.get(name, 0.0), relative(ours, theirs))


def contact_errors(dynamics, reference: Reference, states, text: str,
                   gains=(0.0, 0.0), seed: int = 7) -> dict:
    """The worst errors of ``contact_dynamics_<text>`` (``a``, ``lambda``) against
    ``constraintDynamics`` with the gains; for Kp > 0 each state gets random anchors
    (standard normal world positions) given to both."""
    import pinocchio_contacts
    from symdyn.checks.tree_references import friction
    rng = np.random.default_rng(seed)
    count = len(text.split(","))
    worst = {}
    for q, v, _, tau in states:
        anchors = rng.standard_normal((count, 3)) if gains[0] else None
        acceleration, forces = dynamics.contact_dynamics(text, q, v, tau, anchor=anchors)
        theirs = pinocchio_contacts.constraint_dynamics(
            reference.model, text, reference.configuration(q), v,
            tau - friction(reference.robot, v), gains, anchors)
        _update(worst, "a", acceleration, theirs[0])
        _update(worst, "lambda", forces, theirs[1])
    return worst


def impulse_errors(dynamics, reference: Reference, states, text: str) -> dict:
    """The worst errors of ``impulse_dynamics_<text>`` (``v+``, ``impulses``)."""
    import pinocchio_contacts
    worst = {}
    for q, v, _, _ in states:
        velocity, impulses = dynamics.impulse_dynamics(text, q, v)
        theirs = pinocchio_contacts.impulse_dynamics(reference.model, text,
                                                     reference.configuration(q), v)
        _update(worst, "v+", velocity, theirs[0])
        _update(worst, "impulses", impulses, theirs[1])
    return worst


def centroidal_errors(dynamics, reference: Reference, states) -> dict:
    """The worst errors of ``centroidal_map``, ``centroidal_drift``,
    ``centroidal_inertia``."""
    import pinocchio_contacts
    worst = {}
    for q, v, _, _ in states:
        theirs = pinocchio_contacts.centroidal_values(reference.model,
                                                      reference.configuration(q), v)
        ours = (dynamics.centroidal_map(q), dynamics.centroidal_drift(q, v),
                dynamics.centroidal_inertia(q))
        for name, value, expected in zip(("A_G", "A_G' v", "I_G"), ours, theirs):
            _update(worst, name, value, expected)
    return worst


def task_space_errors(dynamics, reference: Reference, states, text: str) -> dict:
    """The worst errors of ``task_space_inertia_<text>`` (``Lambda``, ``J_bar``)."""
    import pinocchio_contacts
    from symdyn.runtime.tree_dynamics import task_frame
    frame, kind = task_frame(text)
    worst = {}
    for q, _, _, _ in states:
        pin_q = reference.configuration(q)
        inertia, inverse = dynamics.task_space_inertia(text, q)
        expected = pinocchio_contacts.delassus_inverse(reference.model, frame, kind, pin_q)
        rows = pinocchio_contacts.local_rows(reference.model, frame, kind, pin_q)
        mass = pinocchio_contacts.mass_matrix(reference.model, pin_q)
        _update(worst, "Lambda", inertia, expected)
        _update(worst, "J_bar", inverse, np.linalg.solve(mass, rows.T) @ expected)
    return worst


def compare_module(dynamics, reference: Reference, states, contact_sets, task_frames,
                   gains=(0.0, 0.0)) -> dict:
    """The worst error of each of :data:`QUANTITIES` over ``states``, across the contact
    sets and task frames."""
    worst = dict.fromkeys(QUANTITIES, 0.0)
    parts = [centroidal_errors(dynamics, reference, states)]
    for text in contact_sets:
        parts += [contact_errors(dynamics, reference, states, text, gains),
                  impulse_errors(dynamics, reference, states, text)]
    parts += [task_space_errors(dynamics, reference, states, text) for text in task_frames]
    for part in parts:
        for name, error in part.items():
            worst[name] = max(worst[name], error)
    return worst


def failures(worst: dict, tolerance: float = TOLERANCE) -> list:
    """The quantities of a :func:`compare_module` result above ``tolerance``."""
    return [f"{name} {error:.2e} > {tolerance:g}" for name, error in worst.items()
            if not error <= tolerance]


def error_table(rows: list) -> str:
    """Markdown rows: robot, backend, nv, the sets, then each quantity's worst error."""
    lines = ["| robot | backend | nv | contacts | " + " | ".join(QUANTITIES) + " |",
             "|---|---|---|---|" + "---|" * len(QUANTITIES)]
    for row in rows:
        lines.append(f"| {row['name']} | {row['backend']} | {row['nv']} | "
                     f"{'; '.join(row['contact_sets'])} | "
                     + " | ".join(f"{row['errors'][q]:.1e}" for q in QUANTITIES) + " |")
    return "\n".join(lines)


def check_case(case: ContactCase, folder: Path, out_dir: Path, states: int, backends,
               gains=(0.0, 0.0), reuse: bool = False, seed: int = 23) -> list:
    """Emit (or with ``reuse`` load) and compare one robot: one row per backend."""
    from symdyn.checks.tree import random_tree_states
    tree_case = {c.name: c for c in CASES}[case.name]
    options = {"contact_sets": case.contact_sets, "task_frames": case.task_frames,
               "baumgarte": tuple(gains)}
    emitted = emit_robot(tree_case, folder, out_dir, backends, reuse=reuse, options=options)
    pinocchio = PinocchioOfFile(tree_case, folder, emitted.robot)
    reference = Reference(pinocchio.model, emitted.robot)
    drawn = random_tree_states(emitted.robot, states, seed)
    rows = []
    for backend, dynamics in emitted.modules.items():
        start = time.perf_counter()
        worst = compare_module(dynamics, reference, drawn, case.contact_sets,
                               case.task_frames, gains)
        print(f"  {case.name} {backend}: compared in {time.perf_counter() - start:.1f} s",
              file=sys.stderr, flush=True)
        rows.append({"name": case.name, "backend": backend, "nv": emitted.robot.nv,
                     "contact_sets": case.contact_sets, "errors": worst,
                     "seconds": emitted.seconds, "cpu": emitted.cpu})
    return rows


def main(argv=None) -> int:
    from symdyn.symbolic.tree import baumgarte_gains
    from urdf_chains import robots_folder
    cases = {case.name: case for case in CONTACT_CASES}
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--states", type=int, default=100)
    parser.add_argument("--robots", default=",".join(cases))
    parser.add_argument("--backends", default="c")
    parser.add_argument("--baumgarte", default="0,0", metavar="KP,KD")
    parser.add_argument("--reuse", action="store_true",
                        help="load the modules already emitted in --output")
    parser.add_argument("--compile-timeout", type=float, default=None, metavar="SECONDS")
    parser.add_argument("--output", default=None, help="folder for the emitted modules "
                        "(default: a temporary one)")
    options = parser.parse_args(argv)
    if options.compile_timeout:
        from symdyn.runtime import compiler
        compiler.run_compiler.__defaults__ = (options.compile_timeout,)
    folder = robots_folder()
    if folder is None:
        print("example-robot-data is not installed")
        return 1
    names = [name.strip() for name in options.robots.split(",") if name.strip()]
    unknown = [name for name in names if name not in cases]
    if unknown:
        parser.error(f"unknown robot {', '.join(unknown)}; expected some of {', '.join(cases)}")
    gains = baumgarte_gains(options.baumgarte)
    backends = tuple(b.strip() for b in options.backends.split(",") if b.strip())
    rows, failed = [], []
    with tempfile.TemporaryDirectory(prefix="symdyn-tree-contacts-") as scratch:
        out_dir = Path(options.output or scratch)
        for name in names:
            new = check_case(cases[name], folder, out_dir, options.states, backends, gains,
                             options.reuse)
            rows += new
            failed += [f"{row['name']} {row['backend']}: {line}" for row in new
                       for line in failures(row["errors"])]
            print(error_table(new), flush=True)
    print(f"\nemitted contact functions against Pinocchio, {options.states} random states, "
          f"Baumgarte Kp = {gains[0]:g}, Kd = {gains[1]:g}: worst max|ours - Pinocchio| / "
          "max|Pinocchio|")
    print(error_table(rows))
    print("\n".join(failed) if failed else f"all within {TOLERANCE:g}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
