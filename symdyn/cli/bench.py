"""``symdyn bench``: derivation and generated code against the numeric RNEA and Pinocchio."""
from __future__ import annotations

import tempfile
import time
from pathlib import Path

import click

from .. import registry
from ..errors import SymdynError
from .common import (Count, LateOption, emit_and_load, fd_method_option, load_model, main,
                     parse_numbers, refuse_tree_options, robot_options)


def bench_manipulator(robot, name, batch, quick, contacts=(), derivatives=False,
                      fd_method=None) -> tuple:
    """``(report, text)``: the full benchmark, or derivation and operation counts only for a
    robot with free parameters (a manipulator's module always has its derivatives)."""
    from ..bench import (format_report, format_symbolic_report, run_benchmark,
                         run_symbolic_benchmark)
    refuse_tree_options(robot, contacts=contacts, fd_method=fd_method)
    if robot.parameters:
        report = run_symbolic_benchmark(robot)
        return report, format_symbolic_report(report)
    report = run_benchmark(robot, batch=batch, quick=quick)
    return report, format_report(report)


def bench_tree(tree, name, batch, quick, contacts=(), derivatives=False,
               fd_method=None) -> tuple:
    """``(report, text)``: the tree's generated C called from C beside Pinocchio's C++ on
    the same URDF (:mod:`symdyn.bench.tree`), after the stages from robot file to first
    call; each contact set of ``contacts`` emitted and timed against
    ``constraintDynamics``; ``derivatives``: also dtau, dfd and each set's contact dynamics
    derivatives (against computeRNEADerivatives, computeABADerivatives and
    computeConstraintDynamicsDerivatives); ``fd_method``: how fd is emitted
    (``--fd-method``)."""
    from ..bench.tree import format_tree_report, run_tree_benchmark
    from ..programs.tree_kinematics import leaf_frames
    from ..runtime.configuration import neutral
    from ..io.load import is_urdf_file
    if not is_urdf_file(tree.source):
        raise SymdynError(f"bench of a tree compares with Pinocchio's model of its URDF; "
                          f"{tree.name} comes from {tree.source}")
    with tempfile.TemporaryDirectory(prefix="symdyn-bench-") as work:
        dynamics, stages = emit_and_load(tree, Path(work), contacts=contacts,
                                         derivatives=derivatives, fd_method=fd_method)
        start = time.perf_counter()
        dynamics.M(neutral(tree.dof, tree.floating))
        stages["first call"] = time.perf_counter() - start
        stages["total (robot file to first call)"] = sum(stages.values())
        report = run_tree_benchmark(tree.source, tree.floating, Path(work) / tree.name,
                                    leaf_frames(tree), quick, min(batch, 1024))
    report["stages_seconds"] = stages
    text = format_tree_report(report) + "\nrobot file to first call (s): " + ", ".join(
        f"{stage} {seconds:.2f}" for stage, seconds in stages.items())
    return report, text


registry.register("manipulator", bench=bench_manipulator)
registry.register("tree", bench=bench_tree)


def _scaling_dofs() -> dict:
    from ..bench.latency import SCALING_DOFS
    return {"default": ",".join(map(str, SCALING_DOFS))}


@main.command()
@click.argument("robot", default="puma560")
@robot_options
@click.option("--batch", type=Count(1, 100_000), default=1000, show_default=True,
              help="States per batched call (1 to 100000).")
@click.option("--quick", is_flag=True, help="Few repeats (a smoke run; times are rough).")
@click.option("--latency", is_flag=True,
              help="Time robot file -> first call stage by stage (cold and warm cache), and "
                   "the growth of each stage over random chains (--scaling).")
@click.option("--scaling", cls=LateOption, late=_scaling_dofs, show_default=True,
              help="With --latency: joint counts of the random chains ('' for none).")
@click.option("--contacts", multiple=True, metavar="FRAME,FRAME,...",
              help="A tree: emit this contact set (NAME:6d for a 6-D contact; repeatable) "
                   "and time it against Pinocchio's constraintDynamics.")
@click.option("--derivatives", is_flag=True,
              help="A tree: also emit and time dtau, dfd and each contact set's "
                   "contact_dynamics_derivatives (minutes of emission).")
@fd_method_option
@click.option("--json", "as_json", is_flag=True)
def bench(robot, batch, quick, latency, scaling, contacts, derivatives, fd_method, as_json):
    """Benchmark derivation and generated code against the numeric RNEA and Pinocchio.

    A robot with free parameters (such as benchmarks/puma560_symbolic_inertia.yaml, the
    SymPyBotics workload) gets derivation times and operation counts only, with
    SymPyBotics run side by side where it is found."""
    from ..bench import report_json
    if latency:
        if fd_method is not None:
            raise SymdynError("--fd-method applies to the benchmark of a tree, not to "
                              "--latency")
        dofs = [] if not scaling.strip() else parse_numbers(scaling, "--scaling",
                                                             range(1, 9))
        if any(not float(n).is_integer() or not 2 <= n <= 16 for n in dofs):
            raise SymdynError(f"--scaling: joint counts from 2 to 16, got {scaling}")
        from ..bench.latency import format_latency_report, run_latency_benchmark
        report = run_latency_benchmark(robot, [int(n) for n in dofs], load=load_model)
        click.echo(report_json(report) if as_json else format_latency_report(report))
        return
    model = load_model(robot)
    report, text = registry.slot(model, "bench", "'bench'")(model, robot, batch, quick,
                                                           contacts=contacts,
                                                           derivatives=derivatives,
                                                           fd_method=fd_method)
    click.echo(report_json(report) if as_json else text)
