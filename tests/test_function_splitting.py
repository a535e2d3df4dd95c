"""A huge single-state C function split into pieces, each a translation unit of its own
(symdyn/codegen/splitting.py, issue 23).

The split is forced on a small floating tree (test_tree_programs' two legs, ten
velocities) by low thresholds: its M (CRBA) and tau (RNEA, with sin and cos of the angles
in the first piece) in pieces must give the unsplit module's results at random states (to
1e-14: the same expressions, rounded alike but where gcc fuses a pair, see
:func:`_equal`), and their batch (the loop over single calls: a split function has no blocked entry
point) the single calls'.  What the pieces pass on is checked on the plan itself: each piece
loads only values of earlier pieces, from the slot they were saved in, not overwritten in
between, and every operand is defined before it is read.  TALOS, the case the split is for,
is checked by hand (``python tests/tree_contact_derivative_cases.py --robots talos_reduced``).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from symdyn.codegen import emission, splitting
from symdyn.codegen.functions import FunctionSpec

STATES = 5


def _specs(equations):
    """M and tau of the tree, as symdyn.codegen.tree_functions emits them (compact)."""
    from symdyn.programs.program import Program
    from symdyn.programs.tree_dynamics import crba_program, rnea_program
    robot = equations.robot
    q, v, a = equations.q, equations.v, equations.a
    reserved = [*q, *v, *a, *equations.tau, *equations.params]
    mass_program, mass = crba_program(robot, q, Program("wm", reserved))
    torque_program, torque = rnea_program(robot, q, v, a, program=Program("wt", reserved))
    return [FunctionSpec("M", ("q",), (robot.nv, robot.nv), tuple(mass), "M(q)",
                         sizes=(robot.nq,), assignments=tuple(mass_program.assignments),
                         compact=True),
            FunctionSpec("tau", ("q", "v", "a"), (robot.nv,), tuple(torque), "tau(q, v, a)",
                         sizes=(robot.nq, robot.nv, robot.nv),
                         assignments=tuple(torque_program.assignments), compact=True)]


def _write(equations, optimised, folder):
    files = emission.render(equations, "c", optimised)
    files["manifest.json"] = emission.manifest(equations, optimised, files)
    folder.mkdir(parents=True)
    for name, text in files.items():
        (folder / name).write_text(text)
    return folder


@pytest.fixture(scope="module")
def modules(tmp_path_factory):
    """(robot, unsplit module, split module, the split module's OptimisedModule)."""
    import symdyn
    from symdyn.symbolic.tree import derive_tree
    from test_tree_programs import floating_two_legs
    robot = floating_two_legs()
    equations = derive_tree(robot)
    whole = emission.OptimisedModule(equations, _specs(equations))
    assert whole.split == {}                      # small: not split by default
    least, piece = splitting.SPLIT_LEAST, splitting.PIECE_OPERATIONS
    try:
        splitting.SPLIT_LEAST, splitting.PIECE_OPERATIONS = 100, 80
        parted = emission.OptimisedModule(        # the same blocks, not optimised again
            equations, [replace(spec, block=whole.blocks[spec.name])
                        for spec in whole.functions])
    finally:
        splitting.SPLIT_LEAST, splitting.PIECE_OPERATIONS = least, piece
    assert set(parted.split) == {"M", "tau"} and min(parted.split.values()) >= 3
    folder = tmp_path_factory.mktemp("split")
    unsplit = _write(equations, whole, folder / "whole" / robot.name)
    split = _write(equations, parted, folder / "parts" / robot.name)
    return (robot, symdyn.runtime.load(unsplit, backend="c"),
            symdyn.runtime.load(split, backend="c"), parted, split)


def test_split_functions_give_the_unsplit_bits(modules):
    from tree_helpers import floating_states
    robot, unsplit, split, _, folder = modules
    pieces = sorted(path.name for path in folder.glob("*_part*.c"))
    assert any("_M_part" in name for name in pieces) and any("_tau_part" in name
                                                             for name in pieces)
    rng = np.random.default_rng(3)
    states = list(floating_states(robot, STATES, 7))
    for q, v in states:
        a = rng.normal(size=robot.nv)
        _equal(split.M(q), unsplit.M(q))
        _equal(split.tau(q, v, a), unsplit.tau(q, v, a))
    q = np.array([state[0] for state in states])
    v = np.array([state[1] for state in states])
    a = rng.normal(size=v.shape)
    batch = split.tau(q, v, a)
    assert np.array_equal(batch, np.array([split.tau(*x) for x in zip(q, v, a)]))
    _equal(batch, unsplit.tau(q, v, a))
    _equal(split.M(q), unsplit.M(q))


def _equal(ours, theirs):
    """Bit for bit: the same expressions, each product rounded on its own (the runtime's
    flags keep gcc from fusing a*b +- c pairs, symdyn.runtime.flags.NO_FMA), so a piece and
    the whole function round every entry alike."""
    assert np.array_equal(ours, theirs)


def test_the_parts_pass_on_what_later_parts_read():
    """A chain of temporaries in which each reads the one before and the first: every piece
    loads what it reads from earlier pieces, from the slot it was saved in, and a slot is
    taken again only after its last reader has loaded it."""
    count = 30
    temporaries = [(f"x{i}", "q[0]" if i == 0 else f"x{i - 1} + x0") for i in range(count)]
    outputs = ["x5", "x29 * x3", "0"]

    def operands(index):
        code = temporaries[index][1] if index < count else outputs[index - count]
        return [token for token in code.replace("*", " ").replace("+", " ").split()]

    pieces, slots = splitting.split_pieces(4, temporaries, outputs, operands, (), (2,))
    assert len(pieces) == 4 and all(piece.temporaries for piece in pieces)
    assert [name for piece in pieces for name, _ in piece.temporaries] == \
        [name for name, _ in temporaries]
    assert sorted(index for piece in pieces for index, _ in piece.stores) == [0, 1]
    held = {}                                       # slot -> the name it holds now
    for piece in pieces:
        defined = {name for name, _ in piece.temporaries} | {name for name, _ in piece.loads}
        for name, slot in piece.loads:
            assert held[slot] == name
        reads = {n for i, (name, _) in enumerate(temporaries)
                 if name in {t for t, _ in piece.temporaries} for n in operands(i)}
        reads |= {n for index, code in piece.stores for n in operands(count + index)}
        assert {n for n in reads if n.startswith("x")} <= defined
        for name, slot in piece.saves:
            held[slot] = name
    assert slots == 3          # x0 and x3 (read by the last store), and the chain's link


def test_a_manifest_whose_unit_lists_a_piece_it_lacks_is_refused(modules):
    import json

    from symdyn.runtime.manifest import ManifestError, validate_manifest
    folder = modules[4]
    document = json.loads((folder / "manifest.json").read_text())
    unit = next(unit for unit in document["units"]["c"] if unit.get("parts"))
    validate_manifest(json.loads(json.dumps(document)), folder)
    unit["parts"] = [*unit["parts"], "elsewhere_part0.c"]
    with pytest.raises(ManifestError, match="parts"):
        validate_manifest(document, folder)


def test_the_bench_timer_compiles_the_parts_too(modules):
    """symdyn bench links the module's units into its C timer: the pieces with them."""
    from symdyn.bench.timer_build import _units
    from symdyn.runtime.manifest import read_manifest
    folder = modules[4]
    compiled = {path.name for path, _ in _units(folder, read_manifest(folder))}
    assert {path.name for path in folder.glob("*_part*.c")} <= compiled


def test_a_function_too_large_to_compile_whole_gives_up_its_early_stores(modules):
    """A function marked early_stores above the split threshold is written in pieces (its
    stores at the end); below it keeps the marking (TALOS's contact derivatives against
    Solo12's)."""
    from dataclasses import replace
    _, _, _, parted, _ = modules
    spec = replace(next(spec for spec in parted.functions if spec.name == "tau"),
                   early_stores=True)
    total = parted.blocks["tau"].operation_counts()["total"]
    assert splitting.compiled_form(spec, total, least=total - 1).early_stores is False
    assert splitting.piece_count(splitting.compiled_form(spec, total, least=total - 1), total,
                                least=total - 1) >= 2
    assert splitting.compiled_form(spec, total, least=total) is spec
    assert splitting.piece_count(spec, total, least=total - 1) == 0
