"""Output stores right after their temporaries (``FunctionSpec.early_stores``,
``symdyn.codegen.store_placement``; what a tree's ``dtau`` and ``dfd`` are emitted with):
where the stores go, and that a C module so emitted computes bit for bit what the default
one does, single state and blocked (planar 2R: each function marked)."""
import json
from dataclasses import replace

import numpy as np

from helpers import derived, loaded
from symdyn.codegen import emission
import sympy

from symdyn.codegen.store_placement import demand_ordered, interleaved_stores
from symdyn.programs.optimisation import Block
from symdyn.files import replace_folder


def test_each_store_of_one_temporary_follows_it_and_the_others_stay_at_the_end():
    temporaries = [("t0", "q[0]*q[1]"), ("t1", "t0 + 1"), ("w2", "t1*t1")]
    stores = [(0, "w2"), (1, "-t0"), (2, "0"), (3, "t0 + t1"), (4, "t0"), (5, "q[2]")]
    steps, late = interleaved_stores(temporaries, stores)
    assert steps == [("t0", "q[0]*q[1]", [(1, "-t0"), (4, "t0")]),
                     ("t1", "t0 + 1", []), ("w2", "t1*t1", [(0, "w2")])]
    assert late == [(2, "0"), (3, "t0 + t1"), (5, "q[2]")]


def test_demand_order_computes_each_value_before_the_first_output_that_needs_it():
    x, y = sympy.symbols("x y")
    a, b, c, d = sympy.symbols("a b c d")
    # a and b feed the second output only, c the first; d both
    block = Block(((a, x * y), (b, a + 1), (d, x - y), (c, d * x)), (c, b * d))
    ordered = demand_ordered(block)
    assert [symbol for symbol, _ in ordered.assignments] == [d, c, a, b]
    assert ordered.outputs == block.outputs
    assert sorted(ordered.assignments, key=str) == sorted(block.assignments, key=str)


def _module(equations, folder, early: bool):
    functions = emission.OptimisedModule(equations).functions
    marked = [replace(spec, early_stores=early) for spec in functions]
    optimised = emission.OptimisedModule(equations, marked)
    files = emission.render(equations, "c", optimised)
    files["manifest.json"] = emission.manifest(equations, optimised, files)
    replace_folder(folder / equations.robot.name, files, marker="manifest.json")
    return folder / equations.robot.name, files


def test_early_stores_compute_the_same_bits_single_and_blocked(tmp_path):
    equations = derived("planar2r")
    default_path, _ = _module(equations, tmp_path / "default", False)
    early_path, files = _module(equations, tmp_path / "early", True)
    text = "\n".join(files[name] for name in files if name.endswith(".c"))
    assert "    const double" in text
    lines = text.splitlines()
    moved = [k for k, line in enumerate(lines) if line.strip().startswith("out[")
             and lines[k - 1].strip().startswith("const double ")
             and lines[k - 1].split()[2] in line.split("=", 1)[1]]
    assert moved, "no store follows its temporary"
    assert "_M(const double *restrict q, const double *restrict params, double *restrict out)" \
        in text                                                          # M's definition
    old, new = loaded(default_path, "c"), loaded(early_path, "c")
    rng = np.random.default_rng(5)
    n = equations.robot.dof
    manifest = json.loads((early_path / "manifest.json").read_text())
    q, v, a = (rng.uniform(-2, 2, (16, n)) for _ in range(3))
    count = len(manifest.get("parameters") or ())
    options = {"params": rng.uniform(0.5, 1.5, count)} if count else {}
    checked = 0
    for name in ("M", "tau", "h", "g", "fd"):
        if name not in manifest["functions"]:
            continue
        arguments = {"M": (q,), "g": (q,), "h": (q, v), "tau": (q, v, a), "fd": (q, v, a)}[name]
        single = np.asarray(getattr(new, name)(*(x[0] for x in arguments), **options))
        expected = np.asarray(getattr(old, name)(*(x[0] for x in arguments), **options))
        assert np.array_equal(single, expected), name
        batch_new = np.asarray(getattr(new, name)(*arguments, **options))
        batch_old = np.asarray(getattr(old, name)(*arguments, **options))
        assert np.array_equal(batch_new, batch_old), name
        checked += 1
    assert checked >= 3
