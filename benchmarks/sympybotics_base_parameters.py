"""Base-parameter counts of the Puma 560, symdyn beside SymPyBotics (the peer), side by side.

SymPyBotics (C. D. Sousa, BSD) is not on the package index; it is looked for in
``$SYMPYBOTICS_PATH`` or ``shared/peers`` beside the checkout
(:func:`symdyn.bench.peers.sympybotics_folder`).  Its ``calc_base_parms`` fails on numpy 2
(``numpy.mat`` is gone); this script only lends it ``numpy.mat = numpy.asmatrix`` (a
comparison shim, nothing of it is used by symdyn).  SymPyBotics finds the rank from the QR
of its regressor at 10000 random states, rounding R's diagonal to 10 decimals.

Usage:  python benchmarks/sympybotics_base_parameters.py [--json]
"""
from __future__ import annotations

import json
import sys
import time


def sympybotics_counts():
    """{case: (count, seconds)} from SymPyBotics, or None where it is not found."""
    from symdyn.bench.peers import sympybotics_folder
    folder = sympybotics_folder()
    if folder is None:
        return None
    sys.path.insert(0, str(folder))
    import numpy
    if not hasattr(numpy, "mat"):
        numpy.mat = numpy.asmatrix                  # the shim: removed in numpy 2.0
    import sympy
    import sympybotics
    pi = sympy.pi
    q = sympybotics.robotdef.q
    table = [(pi / 2, 0, 0, q), (0, 0.4318, 0, q), (-pi / 2, 0.0203, 0.15005, q),
             (pi / 2, 0, 0.4318, q), (-pi / 2, 0, 0, q), (0, 0, 0, q)]
    out = {}
    for case, friction in (("inertial", False), ("inertial+rotor+friction", True)):
        definition = sympybotics.RobotDef("Puma 560", table, dh_convention="standard")
        if friction:
            definition.frictionmodel = {"viscous", "Coulomb"}
            definition.driveinertiamodel = "simplified"
        else:
            definition.frictionmodel = None
        began = time.perf_counter()
        robot = sympybotics.RobotDynCode(definition)
        numpy.random.seed(0)
        robot.calc_base_parms()
        out[case] = (robot.dyn.n_base, len(definition.dynparms()),
                     time.perf_counter() - began)
    return out


def symdyn_counts():
    import symdyn
    from symdyn.programs.base_parameters import _base_parameters, base_parameters
    robot = symdyn.load_robot("puma560")
    out = {}
    for case, friction in (("inertial", False), ("inertial+rotor+friction", True)):
        _base_parameters.cache_clear()
        began = time.perf_counter()
        base = base_parameters(robot, rotor=friction, friction=friction)
        out[case] = (base.count, base.standard.count, time.perf_counter() - began)
    return out


def main():
    report = {"symdyn": symdyn_counts(), "sympybotics": sympybotics_counts()}
    if "--json" in sys.argv:
        print(json.dumps(report, indent=1))
        return
    print(f"{'Puma 560 (standard DH)':<28s}{'symdyn':>22s}{'SymPyBotics':>26s}")
    for case, (count, standard, seconds) in report["symdyn"].items():
        peer = report["sympybotics"]
        other = (f"{peer[case][0]} of {peer[case][1]} ({peer[case][2]:.1f} s)" if peer
                 else "not found")
        print(f"{case:<28s}{f'{count} of {standard} ({seconds:.1f} s)':>22s}{other:>26s}")


if __name__ == "__main__":
    main()
