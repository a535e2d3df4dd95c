"""Solo12 (free flyer) as a symdyn tree: the time of each stage from Pinocchio's model to
the first call, the operation counts of each emitted function, and per-call times of the
emitted C (through the compiled extension, from Python) beside Pinocchio's ``rnea``,
``crba``, ``aba`` and ``computeJointJacobians`` + ``getFrameJacobian`` of the eight leg
frames (J: LOCAL_WORLD_ALIGNED, all frames in one flat output; J{}: the same split into
a dict by frame) in the same run.  Not a test: ``python tests/tree_solo12_timing.py``
(timings are noisy on a shared machine; compare the ratios)."""
from __future__ import annotations

import json
import resource
import sys
import tempfile
import time
import timeit
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))


def _cpu() -> float:
    """CPU seconds of this process and its finished children (the C compiler)."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), \
        resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def stage(label, function, *arguments):
    start, cpu = time.perf_counter(), _cpu()
    result = function(*arguments)
    print(f"{label:28s} {time.perf_counter() - start:7.2f} s wall {_cpu() - cpu:7.2f} s CPU")
    return result


def main():
    import pinocchio as pin
    from pinocchio_trees import example_robot, tree_from_pinocchio

    import symdyn
    from symdyn.codegen.emission import OptimisedModule, manifest, render
    from symdyn.codegen.tree_functions import tree_functions
    from symdyn.files import replace_folder
    path = example_robot("solo_description/robots/solo12.urdf")
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    robot, _ = stage("pin.Model -> TreeRobot", tree_from_pinocchio, model, "solo12")
    equations = stage("derive (symbols)", symdyn.derive, robot)
    functions = stage("programs (function table)", tree_functions, equations)
    optimised = stage("optimise (CSE)", OptimisedModule, equations, functions)
    files = stage("render C", render, equations, "c", optimised)
    files.update(stage("render numba", render, equations, "numba", optimised))
    text = stage("manifest (counting)", manifest, equations, optimised, files)
    files["manifest.json"] = text
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch) / "solo12"
        replace_folder(folder, files, marker="manifest.json")
        dynamics = stage("compile C and load", symdyn.runtime.load, folder, "c")
        counts = json.loads(text)["operation_counts"]
        print("operation counts (multiplications + additions + divisions + functions):")
        for name, count in counts.items():
            print(f"  {name:15s} {count['total']:6d}  ({count['multiplications']} mul, "
                  f"{count['additions']} add, {count['divisions']} div, {count['functions']} fn)")
        data = model.createData()
        rng = np.random.default_rng(0)
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        v, a, tau = (rng.normal(size=model.nv) for _ in range(3))
        out_vector, out_matrix = np.empty(model.nv), np.empty((model.nv, model.nv))
        pairs = [("tau", lambda: dynamics.tau(q, v, a, out=out_vector),
                  lambda: pin.rnea(model, data, q, v, a)),
                 ("M", lambda: dynamics.M(q, out=out_matrix), lambda: pin.crba(model, data, q)),
                 ("fd", lambda: dynamics.fd(q, v, tau, out=out_vector),
                  lambda: pin.aba(model, data, q, v, tau)),
                 ("J", lambda: dynamics.call("jacobian_world", q, out=out_jacobians),
                  lambda: feet_jacobians(q)),
                 ("J{}", lambda: dynamics.jacobian_world(q), lambda: feet_jacobians(q))]
        out_jacobians = np.empty(dynamics.output_shape("jacobian_world"))
        frames = [model.getFrameId(name) for name in dynamics.jacobian_world(q)]

        def feet_jacobians(q):
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            return [pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
                    for frame in frames]
        print("per call from Python (best of 5 x 20000), emitted C vs Pinocchio:")
        for name, ours, theirs in pairs:
            mine = min(timeit.repeat(ours, number=20000, repeat=5)) / 20000
            other = min(timeit.repeat(theirs, number=20000, repeat=5)) / 20000
            print(f"  {name:4s} symdyn {mine * 1e6:6.2f} us   Pinocchio {other * 1e6:6.2f} us"
                  f"   ratio {other / mine:5.2f}")


if __name__ == "__main__":
    main()
