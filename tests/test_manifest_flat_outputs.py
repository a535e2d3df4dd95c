"""The manifest's check of a function's output shape (symdyn.runtime.manifest): a flat
output of parts is one long dimension, bounded by the output size (TIAGo's Jacobians of
its 17 leaf frames, 17 x 6 x 48 = 4896 entries, were refused by the per-dimension bound
of 4096 that is meant for the extents of a shape), while a shape beyond the output size
is still refused."""
import json
from pathlib import Path

import pytest

from symdyn.runtime.manifest import MAX_OUTPUT_SIZE, ManifestError, validate_manifest

FOLDER = Path(__file__).resolve().parents[1] / "generated" / "planar2r"


def _with_flat_output(size: int, parts: int) -> dict:
    document = json.loads((FOLDER / "manifest.json").read_text())
    spec = dict(document["functions"]["M"])
    spec["shape"] = [size]
    spec["outputs"] = [{"name": f"frame{k}", "shape": [6, size // (6 * parts)]}
                       for k in range(parts)]
    document["functions"]["M"] = spec
    return document


def test_a_flat_output_longer_than_one_extent_is_accepted():
    document = _with_flat_output(17 * 6 * 48, 17)
    assert validate_manifest(document, FOLDER)["functions"]["M"]["shape"] == [4896]


def test_an_output_beyond_the_output_size_is_refused():
    document = _with_flat_output(6 * (MAX_OUTPUT_SIZE // 6 + 1), 1)
    with pytest.raises(ManifestError, match="'shape' must be"):
        validate_manifest(document, FOLDER)
