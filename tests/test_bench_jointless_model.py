"""``symdyn bench`` of a URDF whose joints are all fixed: Pinocchio's model has no joints
(nq = nv = 0), on which the C++ timer crashed (exit 139) and the iteration count divided by
nv; now one SymdynError naming the file, before anything is built or run
(``symdyn.bench.pinocchio_timer.refuse_jointless``)."""
import pytest

from symdyn.errors import SymdynError

pin = pytest.importorskip("pinocchio")

URDF = """<?xml version="1.0"?>
<robot name="box">
  <link name="base"><inertial><origin xyz="0 0 0"/><mass value="1.0"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="lid"><inertial><origin xyz="0 0 0.1"/><mass value="0.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="fix" type="fixed"><parent link="base"/><child link="lid"/>
    <origin xyz="0 0 0.2"/></joint>
</robot>
"""


def test_a_model_without_joints_is_one_clear_error(tmp_path):
    from symdyn.bench.pinocchio_timer import model_text, unavailable_reason
    from symdyn.bench.tree import run_tree_benchmark
    if unavailable_reason() is not None:
        pytest.skip(unavailable_reason())
    urdf = tmp_path / "box.urdf"
    urdf.write_text(URDF)
    with pytest.raises(SymdynError, match=r"box.urdf: Pinocchio's model has no joints "
                                          r"\(nq = nv = 0\): nothing to time"):
        run_tree_benchmark(urdf, floating=False)
    with pytest.raises(SymdynError, match="box: Pinocchio's model has no joints"):
        model_text(pin.buildModelFromUrdf(str(urdf)))
    assert model_text(pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer()))
