"""``symdyn eval``: M, C, g and tau of a manipulator at one state, beside the numeric RNEA."""
from __future__ import annotations

import json

import click

from .. import registry
from ..errors import SymdynError
from .common import (load_model, main, method_option, parse_parameters, parse_vector,
                     robot_options)


def _format_matrix(name, value):
    import numpy as np
    value = np.atleast_2d(value)
    rows = [" ".join(f"{x: .9e}" for x in row) for row in value]
    return f"{name} =\n  " + "\n  ".join(rows)


def evaluate_manipulator(robot, method, q, dq, ddq, parameters) -> dict:
    """M, C, g, tau from the derived model and tau from the numeric RNEA at one state."""
    from ..numeric.equations import numeric_equations
    from ..numeric.rnea import rnea
    from ..symbolic.derivation import derive as derive_equations
    eom = derive_equations(robot, method, show_progress=True)
    numeric = numeric_equations(eom, parameters)
    return {"M": numeric.M(q), "C": numeric.C(q, dq), "g": numeric.g(q),
            "tau": numeric.tau(q, dq, ddq),
            "tau_rnea": rnea(robot, q, dq, ddq, parameters or None)}


def evaluate_tree(tree, method, q, v, a, parameters) -> dict:
    """M, h, g, tau (RNEA), the forward dynamics of that tau (the articulated-body
    algorithm: it gives ``a`` back) and the centre of mass of a tree at one state, from the
    numeric reference (:mod:`symdyn.numeric.tree`; a floating base's quaternion
    normalised first).  ``method`` is not used: a tree's functions are programs."""
    from ..numeric import tree as tree_reference
    from ..runtime.configuration import normalize
    model = tree_reference.tree_model_of(tree.substitute(parameters) if parameters else tree)
    q = normalize(q, model.floating)
    tau = tree_reference.rnea(model, q, v, a)
    return {"M": tree_reference.crba(model, q), "h": tree_reference.nonlinear_effects(model, q, v),
            "g": tree_reference.gravity(model, q), "tau": tau,
            "fd": tree_reference.aba(model, q, v, tau),
            "com": tree_reference.center_of_mass(model, q)}


registry.register("manipulator", evaluate=evaluate_manipulator)
registry.register("tree", evaluate=evaluate_tree)


@main.command("eval")
@click.argument("robot")
@robot_options
@click.option("--q", "q_text", required=True, help="Joint positions, comma-separated.")
@click.option("--dq", "dq_text", help="Joint velocities (default 0).")
@click.option("--ddq", "ddq_text", help="Joint accelerations (default 0).")
@click.option("--params", "params_text", help="Free parameters: name=value,...")
@method_option
@click.option("--json", "as_json", is_flag=True)
def evaluate(robot, q_text, dq_text, ddq_text, params_text, method, as_json):
    """Evaluate M, C, g and tau of ROBOT at one state (and the numeric RNEA's tau); a
    tree's M, h, g, tau, fd and centre of mass (q: nq entries, a floating base's position
    and quaternion x y z w first; dq, ddq: nv)."""
    import numpy as np
    model = load_model(robot)
    evaluate_model = registry.slot(model, "evaluate", "'eval'")
    nq, nv = getattr(model, "nq", model.dof), getattr(model, "nv", model.dof)   # a tree's
    q, dq, ddq = (parse_vector(q_text, nq, "--q"), parse_vector(dq_text, nv, "--dq"),
                  parse_vector(ddq_text, nv, "--ddq"))
    parameters = parse_parameters(params_text, model)
    result = evaluate_model(model, method, q, dq, ddq, parameters)
    broken = [key for key, value in result.items() if not np.all(np.isfinite(value))]
    if broken:
        raise SymdynError(f"{', '.join(broken)} not finite at this state (the values "
                          "overflow double precision)")
    if as_json:
        click.echo(json.dumps({"robot": model.name, "q": q.tolist(), "dq": dq.tolist(),
                               "ddq": ddq.tolist(),
                               **{k: v.tolist() for k, v in result.items()}}, indent=1))
        return
    for key, value in result.items():
        click.echo(_format_matrix(key, value))
    if "tau_rnea" in result:
        difference = np.abs(result["tau"] - result["tau_rnea"]).max()
        click.echo(f"max |tau - tau_rnea| = {difference:.3e}")
