"""The timers' compilers (``symdyn.bench.timer_build.run_compilers``, which the C timer's
units and the Pinocchio C++ timer's build go through) run as the runtime's do
(``symdyn.runtime.compiler.run_compiler``): each in a process group of its own, ended
with its children at the time limit; the statuses come back in the commands' order.
Stand-in drivers (shell scripts), no real compile."""
import os
import time
from pathlib import Path

import pytest

from symdyn.bench import pinocchio_timer, timer_build
from symdyn.errors import CompilationError

pytestmark = pytest.mark.skipif(not hasattr(os, "killpg"), reason="no process groups")


def script(folder: Path, name: str, body: str) -> str:
    path = folder / name
    path.write_text(f"#!/bin/sh\n{body}\n")
    path.chmod(0o755)
    return str(path)


def test_statuses_and_output_in_the_commands_order(tmp_path):
    slow = script(tmp_path, "slow", "sleep 0.3\necho slow output\nexit 3")
    fast = script(tmp_path, "fast", "echo fast output")
    assert timer_build.run_compilers([[slow], [fast]]) == [(3, "slow output\n"),
                                                           (0, "fast output\n")]
    assert timer_build.run_compilers([]) == []


def test_the_time_limit_ends_each_compiler_with_its_children(tmp_path):
    pid_file = tmp_path / "child.pid"
    driver = script(tmp_path, "cc", f"sleep 30 &\necho $! > {pid_file}\nwait")
    start = time.monotonic()
    with pytest.raises(CompilationError, match="ran longer than 0.5 s"):
        timer_build.run_compilers([[driver]], timeout=0.5)
    assert time.monotonic() - start < 10
    child = int(pid_file.read_text())
    deadline = time.monotonic() + 5
    while Path(f"/proc/{child}").exists() and time.monotonic() < deadline:
        if "State:\tZ" in Path(f"/proc/{child}/status").read_text():
            break
        time.sleep(0.01)
    else:
        assert not Path(f"/proc/{child}").exists(), "the compiler's child runs on"


def test_the_pinocchio_timer_is_compiled_through_run_compiler(tmp_path, monkeypatch):
    """``_compile`` hands its command to ``run_compiler`` (with the timer's own limit) and
    leaves no temporary file behind when the compiler fails."""
    asked = []

    def failing(command, timeout=None):
        asked.append((command, timeout))
        return 1, "error: stand-in"
    monkeypatch.setattr(pinocchio_timer, "run_compiler", failing)
    executable = tmp_path / "timer"
    with pytest.raises(RuntimeError, match="error: stand-in"):
        pinocchio_timer._compile("c++", ["-DX"], ["-lm"], tmp_path, executable,
                                 pinocchio_timer.TIMER)
    [(command, timeout)] = asked
    assert command[0] == "c++" and "-DX" in command and str(pinocchio_timer.TIMER) in command
    assert timeout == pinocchio_timer.BUILD_TIMEOUT
    assert list(tmp_path.iterdir()) == []
