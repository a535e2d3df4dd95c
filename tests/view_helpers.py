"""What the view tests share: example-robot-data's robots and the symbolic fk."""
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy

from symdyn.symbolic.kinematics import forward_kinematics


def example_robot_data() -> Path:
    """The folder of example-robot-data's robots (a cmeel wheel: the test extra), or skip."""
    for entry in sys.path:
        folder = Path(entry or ".") / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if folder.is_dir():
            return folder
    pytest.skip("example-robot-data is not installed (pip install example-robot-data)")


def symbolic_fk(robot, q) -> np.ndarray:
    """The tool pose from the symbolic kinematics (symdyn.symbolic), 30 digits, (4, 4)."""
    pose = forward_kinematics(robot, [sympy.Float(float(v), 30) for v in q])
    return np.array(pose.evalf(30).tolist(), dtype=float)
