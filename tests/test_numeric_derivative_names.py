"""The numeric references' derivative fields carry Pinocchio's names (ddq_dq, ddq_dv,
ddq_dtau); the earlier da_* names still read them, with a DeprecationWarning."""
import numpy as np
import pytest

from symdyn.numeric.contact_derivatives import ContactDerivatives
from symdyn.numeric.tree_derivatives import AbaDerivatives


@pytest.mark.parametrize("kind, extra", [(AbaDerivatives, 0), (ContactDerivatives, 3)])
def test_the_earlier_names_read_pinocchios_with_a_warning(kind, extra):
    blocks = [np.full((2, 2), float(k)) for k in range(3 + extra)]
    derivatives = kind(*blocks)
    assert kind._fields[:3] == ("ddq_dq", "ddq_dv", "ddq_dtau")
    for old, new in (("da_dq", "ddq_dq"), ("da_dv", "ddq_dv"), ("da_dtau", "ddq_dtau")):
        with pytest.warns(DeprecationWarning, match=f"{old} is deprecated: use {new}"):
            assert getattr(derivatives, old) is getattr(derivatives, new)
