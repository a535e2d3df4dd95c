"""TreeDynamics.baumgarte: the manifest's gains, given to the constructor by load() (read
only), (0, 0) for a module without them."""
import pytest

from symdyn.runtime.caller import Caller
from symdyn.runtime.tree_dynamics import TreeDynamics

FUNCTIONS = {"M": {"inputs": ["q"], "sizes": [3], "shape": [3, 3]}}


def made(manifest: dict) -> TreeDynamics:
    return TreeDynamics("arm", 3, (), FUNCTIONS, "c", Caller(),
                        **TreeDynamics.manifest_options(manifest))


def test_the_gains_come_from_the_manifest_and_are_read_only():
    dynamics = made({"baumgarte": {"Kp": 30, "Kd": 5.5}})
    assert dynamics.baumgarte == (30.0, 5.5)
    assert made({}).baumgarte == (0.0, 0.0)
    with pytest.raises(AttributeError):
        dynamics.baumgarte = (1.0, 2.0)


@pytest.mark.parametrize("gains", [{"Kp": 30}, [30, 5], {"Kp": "30", "Kd": 5},
                                   {"Kp": float("nan"), "Kd": 5}, {"Kp": True, "Kd": 5}])
def test_malformed_gains_are_refused_by_the_manifest_check_naming_the_key(gains):
    import json
    from pathlib import Path

    from symdyn.runtime.manifest import ManifestError, validate_manifest
    folder = Path(__file__).resolve().parents[1] / "generated" / "planar2r"
    document = json.loads((folder / "manifest.json").read_text())
    assert validate_manifest(dict(document, baumgarte={"Kp": 30, "Kd": 5.5}), folder)
    with pytest.raises(ManifestError, match="'baumgarte' must be"):
        validate_manifest(dict(document, baumgarte=gains), folder)
