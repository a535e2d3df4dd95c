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


def test_an_outermost_scope_enters_and_leaves_once_across_threads():
    import random
    import threading

    from symdyn.symbolic.nesting import OutermostScope
    events, open_now = [], []
    scope = OutermostScope(lambda: events.append("enter") or len(events),
                           lambda token: events.append(("leave", token)))
    start = threading.Barrier(6)

    def work(seed):
        rng = random.Random(seed)
        start.wait()
        for _ in range(200):
            try:
                with scope():
                    open_now.append(scope.depth >= 1)
                    with scope():
                        if rng.random() < 0.3:
                            raise KeyError("inside")
            except KeyError:
                pass

    threads = [threading.Thread(target=work, args=(seed,)) for seed in range(6)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert scope.depth == 0 and all(open_now) and len(open_now) == 1200
    enters = [index for index, event in enumerate(events) if event == "enter"]
    # strictly alternating, each leave given the token of its own enter
    assert events[0::2] == ["enter"] * len(enters)
    assert events[1::2] == [("leave", index + 1) for index in enters]


def test_thresholds_set_meanwhile_are_kept(thresholds):
    """An application (or another thread) that sets its own thresholds while symdyn works
    keeps them: symdyn puts back what it found only where its own setting still holds."""
    with collection.relaxed():
        gc.set_threshold(5000, 20, 20)
    assert gc.get_threshold() == (5000, 20, 20)
    with collection.relaxed():
        assert gc.get_threshold() == (collection.YOUNG_THRESHOLD, 20, 20)
    assert gc.get_threshold() == (5000, 20, 20)
