"""The URDF regression suite: every serial chain of example-robot-data's URDFs, read by
symdyn and by Pinocchio, compared by the numeric RNEA and mass matrix (no derivation).

For each URDF file and each leaf link (a link no joint leaves) whose path from the root has
1 to 10 movable joints, the chain root -> leaf is one case (leaves whose chains have the
same movable joints are one case).  symdyn reads it (``symdyn.load_robot(path, tip=leaf)``,
joints off the chain locked at 0); Pinocchio reads the whole file
(``buildModelFromUrdf``) and locks the same joints at its neutral configuration
(``buildReducedModel``).  At random states the mass matrix (``mass_matrix_from_rnea`` vs
``crba``) and the torque (``rnea`` vs ``rnea``, friction off) must agree to
``TOLERANCE`` relative to max(1, largest entry).  A case symdyn refuses counts as refused (not
failed) only when Pinocchio refuses it too, or when symdyn's one-line reason is one the
suite expects and checks on its own: a link inertia that is clearly not a body's --
checked here from the file with numpy (a principal moment below -1e-6 of the largest);
Pinocchio reads such tensors without a check.

Mimic joints: a chain with a mimic joint on it is compared with Pinocchio's mimic model
(``buildModelFromUrdf(path, mimic=True)``, reduced the same way), whose q and v are the
chain's coordinates only, as symdyn's are (:mod:`symdyn.model.mimic`).  A mimic joint off
the chain is held by both (symdyn warns).  A mimic joint on the chain whose driving joint is
off it is refused by both.

Run as a script for the report: ``python tests/urdf_chains.py`` (one line per case that
does not pass, then the counts).
"""
from __future__ import annotations

import functools
import importlib.metadata
import math
import re
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

TOLERANCE = 1e-10
MOST_JOINTS = 10
STATES = 5
MOVABLE = ("revolute", "continuous", "prismatic")
#: symdyn's refusals that are limits of what it models, not reading errors
EXPECTED_REFUSALS = ("floating", "planar")
INDEFINITE = "is not positive semidefinite"


@functools.lru_cache(maxsize=4)
def _document(path: Path):
    """The parsed file (each file is parsed once for all its chains)."""
    return ElementTree.parse(path).getroot()


def _mimic_joints(path: Path) -> set:
    """The names of the file's joints that have a ``<mimic>``."""
    return {joint.get("name") for joint in _document(path).findall("joint")
            if joint.find("mimic") is not None}


def clearly_indefinite(path: Path, link: str) -> bool:
    """Whether ``link``'s inertia tensor in the file has a principal moment below -1e-6
    of its largest (numpy, from the XML: no symdyn code)."""
    for element in _document(path).findall("link"):
        tensor = element.find("inertial/inertia") if element.get("name") == link else None
        if tensor is None:
            continue
        value = {key: float(tensor.get(key, 0)) for key in
                 ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
        matrix = np.array([[value["ixx"], value["ixy"], value["ixz"]],
                           [value["ixy"], value["iyy"], value["iyz"]],
                           [value["ixz"], value["iyz"], value["izz"]]])
        moments = np.linalg.eigvalsh(matrix)
        return bool(moments.min() < -1e-6 * moments.max())
    return False


def _expected_refusal(case: Case, reason: str) -> bool:
    if any(word in reason for word in EXPECTED_REFUSALS):
        return True
    named = re.search(r"link '([^']+)'", reason)
    return INDEFINITE in reason and named is not None and clearly_indefinite(
        case.path, named.group(1))


#: what a refusal is about, by the words of its one line
REASONS = (("which is off the chain", "a mimic joint on the chain follows a joint off it"),
           (INDEFINITE, "an inertia tensor clearly not a body's"),
           ("floating", "a floating joint"), ("planar", "a planar joint"))


def refusal_reason(detail: str) -> str:
    """The class of a refusal (for the report)."""
    return next((reason for words, reason in REASONS if words in detail), detail[:80])


def robots_folder() -> Path | None:
    """example-robot-data's ``robots/`` folder, or None when it is not installed."""
    try:
        distribution = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    folder = Path(distribution.locate_file(
        "cmeel.prefix/share/example-robot-data/robots"))
    return folder if folder.is_dir() else None


@dataclass(frozen=True)
class Case:
    path: Path
    tip: str
    joints: tuple                 # the movable joints of the chain, root to tip

    @property
    def label(self) -> str:
        return f"{self.path.parent.parent.name}/{self.path.name} -> {self.tip}"


def _chains(path: Path, leaves_only: bool):
    """``(link, movable joints root -> link)`` for the links of one file."""
    root = _document(path)
    parent_joint = {j.find("child").get("link"): j for j in root.findall("joint")}
    parents = {j.find("parent").get("link") for j in root.findall("joint")}
    for link in root.findall("link"):
        name = link.get("name")
        if leaves_only and name in parents:
            continue
        chain, walk = [], name
        while walk in parent_joint:
            joint = parent_joint[walk]
            if joint.get("type") in MOVABLE:
                chain.append(joint.get("name"))
            walk = joint.find("parent").get("link")
        yield name, tuple(chain[::-1])


def cases(folder: Path) -> list:
    """One case per distinct serial chain of 1..MOST_JOINTS movable joints to a leaf."""
    found = []
    for path in sorted(folder.rglob("*.urdf")):
        seen = set()
        for tip, chain in _chains(path, leaves_only=True):
            if 1 <= len(chain) <= MOST_JOINTS and chain not in seen:
                seen.add(chain)
                found.append(Case(path, tip, chain))
    return found


def chain_to(folder: Path, file_name: str, tip: str) -> Case:
    """The case of the chain to any link ``tip`` (a leaf or not) of the file named so."""
    path = next(path for path in sorted(folder.rglob(file_name)))
    chain = dict(_chains(path, leaves_only=False))[tip]
    return Case(path, tip, chain)


def _configuration(model, q):
    """Pinocchio's configuration of the chain's coordinates ``q`` (in joint order; mimic
    joints, which have no coordinates of their own, skipped)."""
    parts = []
    joints = [joint for joint in model.joints[1:] if joint.nv > 0]
    for joint, value in zip(joints, q):
        parts += [math.cos(value), math.sin(value)] if joint.nq == 2 else [value]
    return np.array(parts)


def _locked_configuration(pinocchio, model, path: Path):
    """Pinocchio's neutral configuration with each mimic joint at ``offset`` (its source
    at 0): where symdyn locks a mimic joint off the chain (Pinocchio reads mimic joints as
    joints of their own)."""
    configuration = pinocchio.neutral(model)
    for joint in _document(path).findall("joint"):
        mimic = joint.find("mimic")
        if mimic is None or not model.existJointName(joint.get("name")):
            continue
        value = float(mimic.get("offset", 0))
        index = model.joints[model.getJointId(joint.get("name"))]
        if index.nq == 0:                    # a mimic joint of a mimic model: no q of its own
            continue
        configuration[index.idx_q:index.idx_q + index.nq] = (
            [math.cos(value), math.sin(value)] if index.nq == 2 else [value])
    return configuration


@functools.lru_cache(maxsize=4)
def _full_model(path: Path, mimic: bool):
    """Pinocchio's model of the whole file (built once for all its chains; not changed)."""
    import pinocchio
    return pinocchio.buildModelFromUrdf(str(path), mimic=mimic)


def _has_mimic(case: Case) -> bool:
    return bool(_mimic_joints(case.path) & set(case.joints))


def _pinocchio_model(pinocchio, case: Case):
    model = _full_model(case.path, _has_mimic(case))
    locked = [model.getJointId(name) for name in model.names[1:] if name not in case.joints]
    reduced = pinocchio.buildReducedModel(model, locked,
                                          _locked_configuration(pinocchio, model, case.path))
    if tuple(reduced.names[1:]) != case.joints:
        raise ValueError(f"Pinocchio's chain {tuple(reduced.names[1:])} is not {case.joints}")
    return reduced


class _SubModel:
    """The chain's rows and columns of Pinocchio's full model, the other joints at their
    neutral values at rest: what ``buildReducedModel`` gives, for the files whose frame
    names it cannot tell apart ("Several frames match the filter")."""

    def __init__(self, pinocchio, case: Case):
        self.pinocchio = pinocchio
        self.model = _full_model(case.path, False)
        ids = [self.model.getJointId(name) for name in case.joints]
        self.joints = [self.model.joints[i] for i in ids]
        self.data = self.model.createData()
        self.locked = _locked_configuration(pinocchio, self.model, case.path)

    def _states(self, q, dq, ddq):
        model = self.model
        configuration = self.locked.copy()
        velocity, acceleration = np.zeros(model.nv), np.zeros(model.nv)
        for joint, value, rate, second in zip(self.joints, q, dq, ddq):
            configuration[joint.idx_q:joint.idx_q + joint.nq] = (
                [math.cos(value), math.sin(value)] if joint.nq == 2 else [value])
            velocity[joint.idx_v], acceleration[joint.idx_v] = rate, second
        return configuration, velocity, acceleration

    def mass_and_torque(self, q, dq, ddq):
        configuration, velocity, acceleration = self._states(q, dq, ddq)
        rows = [joint.idx_v for joint in self.joints]
        mass = self.pinocchio.crba(self.model, self.data, configuration)
        mass = np.triu(mass) + np.triu(mass, 1).T
        torque = self.pinocchio.rnea(self.model, self.data, configuration, velocity,
                                     acceleration)
        return mass[np.ix_(rows, rows)], torque[rows]


class _Reduced:
    def __init__(self, pinocchio, model):
        self.pinocchio, self.model, self.data = pinocchio, model, model.createData()

    def mass_and_torque(self, q, dq, ddq):
        configuration = _configuration(self.model, q)
        mass = self.pinocchio.crba(self.model, self.data, configuration)
        mass = np.triu(mass) + np.triu(mass, 1).T
        return mass, self.pinocchio.rnea(self.model, self.data, configuration, dq, ddq)


def _reference(pinocchio, case: Case):
    """Pinocchio's reduced model of the chain, or (where it cannot build one) the chain's
    block of the full model."""
    try:
        return _Reduced(pinocchio, _pinocchio_model(pinocchio, case))
    except ValueError as error:
        if "Several frames match" not in str(error):
            raise
        return _SubModel(pinocchio, case)


def check(case: Case) -> tuple:
    """``(outcome, detail)``: outcome "pass", "refused" (both refuse, or an expected
    refusal) or "fail"."""
    import pinocchio

    import symdyn
    from symdyn.errors import SymdynError
    from symdyn.numeric import rnea
    from symdyn.numeric.rnea import mass_matrix_from_rnea

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            robot = symdyn.load_robot(case.path, tip=case.tip)
    except SymdynError as error:
        reason = str(error).splitlines()[0]
        try:
            _reference(pinocchio, case)
        except Exception:                                    # noqa: BLE001 - it refused
            return "refused", f"both refuse: {reason}"
        if _expected_refusal(case, reason):
            return "refused", reason
        return "fail", f"symdyn refuses, Pinocchio reads it: {reason}"
    if tuple(robot.link_joint_names) != case.joints:
        return "fail", f"symdyn's chain {robot.link_joint_names} is not {case.joints}"
    reference = _reference(pinocchio, case)
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(STATES):
        q, dq, ddq = rng.uniform(-1, 1, (3, robot.dof))
        mass, torque = reference.mass_and_torque(q, dq, ddq)
        for ours, theirs in ((mass_matrix_from_rnea(robot, q), mass),
                             (rnea(robot, q, dq, ddq, friction=False), torque)):
            worst = max(worst, float(np.abs(ours - theirs).max()
                                     / max(1.0, np.abs(theirs).max())))
    if worst > TOLERANCE:
        return "fail", f"relative error {worst:.3g}"
    return "pass", f"relative error {worst:.3g}"


def run(folder: Path, progress=None) -> dict:
    """Every case's ``(outcome, detail)`` by label."""
    results = {}
    for case in cases(folder):
        results[case.label] = check(case)
        if progress is not None:
            progress(case, results[case.label])
    return results


def main() -> int:
    folder = robots_folder()
    if folder is None:
        print("example-robot-data is not installed (pip install example-robot-data)")
        return 2
    def progress(case, result):
        if result[0] != "pass":
            print(f"{result[0]:8s} {case.label}: {result[1]}", flush=True)

    results = run(folder, progress)
    counts = {o: sum(1 for v in results.values() if v[0] == o)
              for o in ("pass", "refused", "fail")}
    print(f"{len(results)} chains: {counts['pass']} pass, {counts['refused']} refused "
          f"(with the reason), {counts['fail']} fail")
    reasons = {}
    for outcome, detail in results.values():
        if outcome == "refused":
            reasons[refusal_reason(detail)] = reasons.get(refusal_reason(detail), 0) + 1
    for reason, count in sorted(reasons.items(), key=lambda item: -item[1]):
        print(f"  refused {count:3d}: {reason}")
    return 1 if counts["fail"] else 0


if __name__ == "__main__":
    sys.exit(main())
