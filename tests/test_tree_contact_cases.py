"""tests/tree_contact_cases.py's comparison (the emitted contact, impulse, centroidal and
task-space functions against Pinocchio) on the shared Solo12 module
(tree_helpers.solo12_module) at a few states: within the issue's 1e-10, and a perturbation
of 1e-8 relative in one quantity is caught."""
import numpy as np
import pytest

from helpers import loaded
from tree_contact_cases import QUANTITIES, TOLERANCE, Reference, compare_module, failures
from tree_helpers import SOLO12_CONTACTS, TASK_FRAMES, solo12_contact_module

pytest.importorskip("pinocchio")


@pytest.fixture(scope="module")
def solo12():
    from symdyn.checks.tree import random_tree_states
    robot, model, folder = solo12_contact_module()
    return loaded(folder, "c"), Reference(model, robot), random_tree_states(robot, 3, 5)


def test_the_comparison_passes_on_solo12(solo12):
    dynamics, reference, states = solo12
    worst = compare_module(dynamics, reference, states, SOLO12_CONTACTS, TASK_FRAMES)
    assert set(worst) == set(QUANTITIES)
    assert not failures(worst), worst
    assert all(error > 0 for error in worst.values())      # each was compared


class Perturbed:
    """A module whose contact forces are off by ``scale`` relative."""

    def __init__(self, dynamics, scale):
        self._dynamics, self._scale = dynamics, scale

    def __getattr__(self, name):
        return getattr(self._dynamics, name)

    def contact_dynamics(self, *inputs, **options):
        acceleration, forces = self._dynamics.contact_dynamics(*inputs, **options)
        return acceleration, forces * (1 + self._scale * np.arange(len(forces)) / len(forces))


def test_the_comparison_catches_a_perturbation(solo12):
    dynamics, reference, states = solo12
    worst = compare_module(Perturbed(dynamics, 1e-8), reference, states[:1],
                           SOLO12_CONTACTS[:1], ())
    assert [line.split()[0] for line in failures(worst)] == ["lambda"]
    assert 1e-9 < worst["lambda"] < 1e-7 and worst["a"] <= TOLERANCE
