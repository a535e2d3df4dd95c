"""Functions with translation units of their own (``FunctionSpec.unit == "own"``,
symdyn.codegen.units): a contact set's derivatives, emitted through ``symdyn.emit`` for a
free-floating body with one point contact (C only, nothing compiled), are written as
``NAME_<function>.c`` and its blocked twin, listed in the manifest's C targets and units
(after the core), included by ``NAME_dynamics.c``, and hold that function alone."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import symdyn  # noqa: E402
from symdyn.symbolic.tree import derive_tree  # noqa: E402
from test_tree_contact_derivatives import free_body  # noqa: E402

FUNCTION = "contact_dynamics_derivatives_toe"


def test_a_contact_set_s_derivatives_get_units_of_their_own(tmp_path):
    symdyn.emit(derive_tree(free_body(), contacts="toe", derivatives=True), "c", tmp_path)
    folder = tmp_path / "free_body"
    manifest = json.loads((folder / "manifest.json").read_text())
    own = [f"free_body_{FUNCTION}.c", f"free_body_{FUNCTION}_blocked.c"]
    units = {unit["file"]: unit for unit in manifest["units"]["c"]}
    assert list(units)[0] == "free_body_core.c"
    assert list(units)[-2:] == own
    assert units[own[0]]["symbols"] == [f"free_body_{FUNCTION}", f"free_body_{FUNCTION}_batch"]
    assert units[own[1]]["symbols"] == [f"free_body_{FUNCTION}_blocked"]
    assert not any(FUNCTION in symbol for unit in manifest["units"]["c"][:-2]
                   for symbol in unit["symbols"])
    assert set(own) <= set(manifest["targets"]["c"]) <= set(manifest["files"])
    whole = (folder / "free_body_dynamics.c").read_text()
    for file in own:
        assert (folder / file).is_file() and f'#include "{file}"' in whole
    assert "free_body_dtau" in units["free_body_derivatives.c"]["symbols"]
