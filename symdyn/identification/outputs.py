"""What an identification writes: ``robot.yaml`` (the robot with the identified values,
ready to derive and emit), ``base_parameters.json`` and ``report.png``."""
from __future__ import annotations

import io
import json
import math
import os
from pathlib import Path

import numpy as np
import sympy
import yaml

from .._version import __version__
from ..errors import OutputError, SymdynError
from ..files import replace_folder
from ..io.robot_writer import robot_to_yaml


def _number(value):
    value = sympy.sympify(value)
    if value.free_symbols or not value.is_number:
        return str(value)
    if value.is_Integer:
        return int(value)
    number = float(value)
    return 0.0 if number == 0 else number


def robot_document(robot, template: dict, identified: dict | None = None) -> dict:
    """The robot file mapping of ``robot``: ``template`` (the YAML mapping the robot was
    read from) with each link's ``mass``, ``com``, ``inertia``, ``friction`` and ``motor``
    replaced, so that every other key stays as written; ``identified`` (the mapping of the
    robot file's ``identified`` key) follows the name."""
    document = json.loads(json.dumps(template, default=str))
    links = document.get("links")
    if not isinstance(links, list) or len(links) != robot.dof:
        raise SymdynError("the robot file's links do not match the robot")
    document["name"] = robot.name
    document.pop("identified", None)
    if identified is not None:
        document = {"name": document.pop("name"), "identified": identified, **document}
    for raw, link in zip(document["links"], robot.links):
        raw["mass"] = _number(link.mass)
        raw["com"] = [_number(c) for c in link.com]
        raw["inertia"] = {key: _number(value) for key, value in
                          zip(("xx", "yy", "zz", "xy", "xz", "yz"), link.inertia)}
        raw["friction"] = {"viscous": _number(link.viscous), "coulomb": _number(link.coulomb)}
        raw["motor"] = {"inertia": _number(link.motor_inertia),
                        "gear_ratio": _number(link.gear_ratio)}
    return document


def robot_yaml(robot, template=None, header: str = "", identified: dict | None = None) -> str:
    """The text of ``robot.yaml``: a comment header, then the mapping (the robot file it was
    read from with the new values, or, for a robot from elsewhere — a URDF, Python — the
    robot-file form of :func:`symdyn.io.robot_writer.robot_to_yaml`), with the
    ``identified`` key (``{"physically_consistent": bool}``, docs/DESIGN.md) after the
    name: a set that is not physically consistent then loads with one warning."""
    if template is None:
        return robot_to_yaml(robot, header, identified=identified)
    document = robot_document(robot, template, identified)
    body = yaml.safe_dump(document, sort_keys=False, default_flow_style=None, width=100)
    comment = "".join(f"# {line}\n" if line else "#\n" for line in header.splitlines())
    return comment + body


def _finite(values):
    return [None if not math.isfinite(float(v)) else float(v) for v in values]


def report_document(result) -> dict:
    """The content of ``base_parameters.json`` (see :class:`Identification`)."""
    base, estimate = result.base, result.estimate
    document = {
        "generator": f"symdyn {__version__}",
        "robot": result.robot.name,
        "data": result.measurements.source,
        "samples": estimate.samples,
        "equations": estimate.equations,
        "method": "weighted least squares" if estimate.weighted else "ordinary least squares",
        "derivatives": result.measurements.derived or "dq, ddq given",
        "columns": {"rotor": base.standard.rotor, "friction": base.standard.friction,
                    "offset": base.standard.offset},
        "count": base.count,
        "rank": result.rank,
        "rank_tolerance": result.rank_tolerance,
        "standard_parameter_count": base.standard.count,
        "exact_expressions": base.exact,
        "names": list(base.names),
        "expressions": list(base.formatted()),
        "values": _finite(estimate.values),
        "standard_deviations": _finite(estimate.standard_deviations),
        "relative_standard_deviations_percent": _finite(
            estimate.relative_standard_deviations),
        "condition_number": estimate.condition_number,
        "residual_rms": _finite(estimate.residual_rms),
        "torque_spread": _finite(estimate.torque_spread),
        "relative_residual_rms": _finite(estimate.residual_rms / np.where(
            estimate.torque_spread > 0, estimate.torque_spread, np.inf)),
        "standard_parameters": {
            "names": list(base.standard.names),
            "units": list(base.standard.units()),
            "values": _finite(result.standard_values),
            "physically_consistent": not result.problems,
            "problems": list(result.problems),
            "how": result.how,
        },
    }
    if estimate.weighted:
        document["joint_sigma"] = _finite(estimate.joint_sigma)
    if result.physical is not None:
        document["physical_fit"] = {
            "base_values": _finite(result.physical.base_values),
            "residual_rms_increase": result.physical.residual_increase,
            "method": result.physical.method,
            "iterations": result.physical.iterations,
        }
    return document


def report_png(result) -> bytes:
    """Measured and predicted torque of each joint against time, and the residual."""
    try:
        import matplotlib
    except ImportError:
        raise SymdynError("report.png needs matplotlib: pip install 'symdyn[identify]'") \
            from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = result.measurements.t
    measured = result.measurements.tau
    predicted = result.estimate.predicted
    n = measured.shape[1]
    used = result.estimate.used if result.estimate.used is not None else np.ones_like(measured,
                                                                                    bool)
    figure, axes = plt.subplots(n, 2, figsize=(10, 1.6 * n + 1), sharex=True,
                                squeeze=False, gridspec_kw={"width_ratios": [3, 2]})
    for j in range(n):
        left, right = axes[j]
        left.plot(t, measured[:, j], color="0.55", linewidth=1.2, label="measured")
        left.plot(t, predicted[:, j], color="tab:blue", linewidth=0.9, label="predicted")
        left.set_ylabel(f"tau{j + 1}", fontsize="small")
        residual = np.where(used[:, j], measured[:, j] - predicted[:, j], np.nan)
        right.plot(t, residual, color="tab:red", linewidth=0.7)
        rms = result.estimate.residual_rms[j]
        spread = result.estimate.torque_spread[j]
        share = f" ({100 * rms / spread:.2g} % of spread)" if spread > 0 else ""
        left_out = int(np.count_nonzero(~used[:, j]))
        note = f"; {left_out} samples near rest left out" if left_out else ""
        right.set_title(f"residual RMS {rms:.3g}{share}{note}", fontsize="x-small",
                        loc="left")
        for axis in (left, right):
            axis.grid(True, alpha=0.3)
            axis.tick_params(labelsize="x-small")
    axes[0][0].legend(loc="upper right", fontsize="x-small", ncol=2)
    axes[-1][0].set_xlabel("t (s)", fontsize="small")
    axes[-1][1].set_xlabel("t (s)", fontsize="small")
    method = "weighted" if result.estimate.weighted else "ordinary"
    figure.suptitle(f"{result.robot.name}: {result.base.count} base parameters, {method} least "
                    f"squares, cond {result.estimate.condition_number:.3g}", fontsize="small")
    figure.tight_layout()
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=72)
    plt.close(figure)
    return buffer.getvalue()


#: the file every folder ``identify`` writes holds; a non-empty folder without it is not ours
MARKER = "base_parameters.json"


def write_outputs(result, folder, template=None) -> list:
    """Write ``robot.yaml``, ``base_parameters.json`` and ``report.png`` into ``folder``,
    all three in one rename (:func:`symdyn.files.replace_folder`, emit's folder rules: a
    folder that is not empty and holds no ``base_parameters.json`` is not one symdyn wrote
    and is refused, and so is a folder whose ``robot.yaml`` is the robot file read);
    returns their paths.

    Raises
    ------
    OutputError
        If the folder is not one to replace, or cannot be written.
    """
    folder = Path(folder)
    source = Path(str(result.robot.source or ""))
    target = folder / "robot.yaml"
    if source.is_file() and target.exists() and source.resolve() == target.resolve():
        raise OutputError(f"{target} is the robot file read; identify will not replace it "
                          "(choose another output folder)")
    header = (f"{result.robot.name}: identified by symdyn {__version__} from "
              f"{result.measurements.source}\n({result.how}).\n"
              "Geometry as in the input robot; mass, com, inertia, friction and motor "
              "replaced.")
    identified = {"physically_consistent": not result.problems}
    files = {"robot.yaml": robot_yaml(result.identified_robot, template, header, identified),
             MARKER: json.dumps(report_document(result), indent=1) + "\n",
             "report.png": report_png(result)}
    replace_folder(folder, files, marker=MARKER)
    if folder.is_symlink():
        folder = Path(os.path.realpath(folder))
    return [folder / name for name in files]
