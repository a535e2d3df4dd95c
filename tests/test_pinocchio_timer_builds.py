"""Which build of the Pinocchio C++ timer each bench asks for (symdyn.bench.pinocchio_timer
``build_timer``): without the contact algorithms (``-DSYMDYN_TIMER_WITHOUT_CONTACTS``)
where no contact set is timed, unless the full build is already cached; the full one for
a contact set; one cache entry for every checkout of the same source.  The compiler is
replaced by a stub that records its calls (the real builds: test_benchmark.py,
test_tree_runtime.py)."""
import shutil

import pytest

from symdyn.bench import pinocchio_timer, tree

if pinocchio_timer.unavailable_reason() is not None:
    pytest.skip(pinocchio_timer.unavailable_reason(), allow_module_level=True)


@pytest.fixture
def builds(tmp_path, monkeypatch):
    """The include lists of the stubbed compiles, in a private cache."""
    monkeypatch.setenv("SYMDYN_CACHE_DIR", str(tmp_path / "cache"))
    calls = []

    def compile_stub(compiler, include, link, folder, executable, source):
        calls.append(list(include))
        executable.write_text("#!/bin/sh\n")
    monkeypatch.setattr(pinocchio_timer, "_compile", compile_stub)
    return calls


def test_without_contacts_the_smaller_build_unless_the_full_one_is_cached(builds):
    small = pinocchio_timer.build_timer(contacts=False)
    assert len(builds) == 1 and pinocchio_timer.WITHOUT_CONTACTS in builds[0]
    assert pinocchio_timer.build_timer(contacts=False) == small and len(builds) == 1
    full = pinocchio_timer.build_timer()
    assert full != small and len(builds) == 2
    assert pinocchio_timer.WITHOUT_CONTACTS not in builds[1]
    assert pinocchio_timer.build_timer(contacts=False) == full and len(builds) == 2


def test_one_cache_entry_for_every_checkout_of_the_same_source(builds, tmp_path,
                                                                monkeypatch):
    """The timer's folder (the checkout's path) is not part of the key; its source and
    timing.h are: another checkout finds the build, an edited source is built again."""
    full = pinocchio_timer.build_timer()
    other = tmp_path / "clone" / "timers"
    shutil.copytree(pinocchio_timer.TIMERS, other)
    monkeypatch.setattr(pinocchio_timer, "TIMERS", other)
    monkeypatch.setattr(pinocchio_timer, "TIMER", other / pinocchio_timer.TIMER.name)
    assert pinocchio_timer.build_timer() == full and len(builds) == 1
    assert f"-I{other}" in pinocchio_timer._timer_command(())[1]
    (other / "timing.h").write_text((other / "timing.h").read_text() + "\n")
    assert pinocchio_timer.build_timer() != full and len(builds) == 2
    assert f"-I{other}" in builds[1]


@pytest.mark.parametrize("options, contacts", [
    ((), False), (("--time", "dtau", "--only", "tau"), False),
    (("--contact", "feet", "FL_FOOT"), True), (("--impulse", "feet", "FL_FOOT"), True),
    (("--time", "C", "--contact-derivatives", "feet", "FL_FOOT"), True)])
def test_the_tree_bench_asks_for_contacts_only_where_a_set_is_timed(
        options, contacts, tmp_path, monkeypatch):
    import numpy as np
    pin = pytest.importorskip("pinocchio")
    asked = []
    monkeypatch.setattr(tree, "build_timer",
                        lambda contacts=True: asked.append(contacts) or tmp_path / "timer")
    model = pin.buildSampleModelHumanoidRandom()
    model.armature = np.zeros(model.nv)
    frame = model.frames[len(model.frames) - 1].name
    command = tree.pinocchio_tree_command(model, [frame], 10, 7, tmp_path, options)
    assert asked == [contacts] and command[0] == str(tmp_path / "timer")
    assert command[-1] == frame and list(command[4:-1]) == list(options)
