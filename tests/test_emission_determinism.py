"""The emitted text of a tree's ``dtau`` and ``dfd`` does not depend on the hash seed
(issues 21 and 27): the compile cache is keyed by each unit's text, so an emission that
changed with ``PYTHONHASHSEED`` would recompile an unchanged robot.

SymPy's ``Symbol`` hashes its name's ``str`` hash, which ``PYTHONHASHSEED`` varies, so any
iteration over a set or dict of SymPy objects taken as an order (a set of free symbols, a
``cse`` candidate set) would show here.  The derivative functions are the ones with SymPy's
subset search (``sympy.cse``'s ``opt_cse``, FunctionSpec ``subset_search``), value
numbering across programs and dfd's early stores; the robot is the smallest tree on which
the subset search still changes dtau's block (a two-joint chain, tilted axis), so two
processes cost about 4 CPU s.  ``tests/test_generated.py`` checks a chain robot
(``scara``) the same way.  Solo12's whole emission (C and numba, derivatives, both contact
sets' dynamics and derivatives, task frames: 13 files) was checked by hand, the same bytes
under seeds 1 and 2 and twice in one process under seed 3 (2026-12-24, b08e1a2)::

    URDF=.../example-robot-data/robots/solo_description/robots/solo12.urdf
    for seed in 1 2; do PYTHONHASHSEED=$seed symdyn emit $URDF --floating --derivatives \
        --contacts FL_FOOT,FR_FOOT,HL_FOOT,HR_FOOT --contacts FL_FOOT:6d,HR_FOOT \
        --task-frames FL_FOOT --task-frames HR_FOOT:3d -o /tmp/seed$seed; done
    diff -r /tmp/seed1 /tmp/seed2

Run as a script it prints the sha256 of the rendered C of dtau and dfd.
"""
from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

SEEDS = ("1", "2")


def small_tree():
    """A fixed two-joint chain: the first axis tilted, the second joint's origin rotated,
    full inertias (products of inertia), so that dtau has sums with shared terms."""
    from sympy import Rational as R

    from symdyn.model.joints import Frame, Origin
    from symdyn.model.robot import Link
    from symdyn.model.tree import TreeRobot
    links = (
        Link.general("revolute", Origin((R(1, 10), R(1, 20), R(-1, 20)), (R(1, 7), 0, 0)),
                     (R(3, 5), 0, R(-4, 5)), R(1, 2), (R(1, 30), 0, R(-1, 10)),
                     (R(1, 50), R(1, 40), R(1, 100), R(1, 300), 0, R(1, 700)), name="hip"),
        Link.general("revolute", Origin((R(1, 10), R(1, 20), R(-1, 21)), (R(1, 7), 0, 0)),
                     (0, 1, 0), R(1, 3), (R(1, 30), 0, R(-1, 10)),
                     (R(1, 50), R(1, 40), R(1, 100), R(1, 300), 0, R(1, 700)), name="knee"),
    )
    return TreeRobot("small_tree", links, (-1, 0),
                     frames=(Frame("foot", 2, Origin((0, 0, R(-3, 10)))),))


def derivative_files() -> dict:
    """``{file: text}`` of the C module of the small tree's ``dtau`` and ``dfd`` alone."""
    from symdyn.codegen import emission
    from symdyn.codegen.tree_functions import tree_functions
    from symdyn.symbolic.tree import derive_tree
    equations = derive_tree(small_tree(), derivatives=True)
    specs = [spec for spec in tree_functions(equations) if spec.name in ("dtau", "dfd")]
    return emission.render(equations, "c", emission.OptimisedModule(equations, specs))


def digest(files: dict) -> str:
    return hashlib.sha256(repr(sorted(files.items())).encode()).hexdigest()


def test_derivative_emission_is_the_same_under_two_hash_seeds():
    root = str(Path(__file__).resolve().parent.parent)
    path = os.pathsep.join(filter(None, (root, os.environ.get("PYTHONPATH"))))
    digests = {}
    for seed in SEEDS:
        environment = dict(os.environ, PYTHONHASHSEED=seed, PYTHONPATH=path)
        result = subprocess.run([sys.executable, __file__], capture_output=True, text=True,
                                env=environment, timeout=300, check=True)
        digests[seed] = result.stdout.strip()
    assert len(set(digests.values())) == 1, digests


if __name__ == "__main__":
    print(digest(derivative_files()))
