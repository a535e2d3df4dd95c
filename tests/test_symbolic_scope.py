"""symdyn.symbolic.scope: the collector's thresholds and the Float facts table in place
only inside symdyn's work, nested, restored on leaving, and each switched off by its
environment variable."""
import gc

import pytest
import sympy

from symdyn.symbolic import collection, float_facts
from symdyn.symbolic.scope import scoped, working

SYMPYS_OWN = sympy.Float.__dict__["_new"]


@pytest.fixture
def thresholds():
    """The collector's thresholds set to known values for the test, put back after it."""
    found = gc.get_threshold()
    gc.set_threshold(700, 10, 10)
    yield (700, 10, 10)
    gc.set_threshold(*found)


def test_inside_the_scope_the_young_threshold_is_raised_and_restored_after(thresholds):
    seen = []

    @scoped
    def work(fail):
        seen.append((gc.get_threshold(), float_facts.installed()))
        with working():                          # nested: set and restored at the outermost
            seen.append((gc.get_threshold(), float_facts.installed()))
        seen.append((gc.get_threshold(), float_facts.installed()))
        if fail:
            raise RuntimeError("inside")

    work(False)
    with pytest.raises(RuntimeError):
        work(True)
    inside = ((collection.YOUNG_THRESHOLD, 10, 10), float_facts.usable())
    assert seen == [inside] * 6
    assert gc.get_threshold() == thresholds and gc.isenabled()
    assert sympy.Float.__dict__["_new"] is SYMPYS_OWN


def test_a_higher_threshold_is_kept(thresholds):
    gc.set_threshold(50_000, 10, 10)
    with collection.relaxed():
        assert gc.get_threshold() == (50_000, 10, 10)
    assert gc.get_threshold() == (50_000, 10, 10)


def test_the_environment_switches_each_off(thresholds, monkeypatch):
    monkeypatch.setenv(collection.SWITCH, "off")
    monkeypatch.setenv(float_facts.SWITCH, "Off")
    with working():
        assert gc.get_threshold() == thresholds
        assert not float_facts.installed() and not float_facts.usable()
    monkeypatch.setenv(collection.SWITCH, "on")
    monkeypatch.delenv(float_facts.SWITCH)
    with working():
        assert gc.get_threshold()[0] == collection.YOUNG_THRESHOLD
        assert float_facts.installed() == float_facts.usable()
    assert gc.get_threshold() == thresholds
