"""A compiler run by ``symdyn.runtime.compiler.run_compiler`` is ended with its process
group (``end_compiler``): at exit (``end_compilers``, background builds nobody waited for)
and at the time limit, the driver's children (``cc1`` under ``cc``) end too instead of
running on with the output pipe open.  A stand-in driver (a shell script that starts a
child and waits for it), no real compile."""
import os
import threading
import time
from pathlib import Path

import pytest

from symdyn.errors import CompilationError
from symdyn.runtime import compiler

pytestmark = pytest.mark.skipif(not hasattr(os, "killpg"), reason="no process groups")


def alive(pid: int) -> bool:
    status = Path(f"/proc/{pid}/status")
    try:
        return "State:\tZ" not in status.read_text()
    except OSError:
        return False


@pytest.fixture
def driver(tmp_path):
    """(command, the file its child writes its pid to); the child is ended afterwards
    if the code under test left it running."""
    pid_file = tmp_path / "child.pid"
    script = tmp_path / "cc"
    script.write_text(f"#!/bin/sh\nsleep 30 &\necho $! > {pid_file}\nwait\n")
    script.chmod(0o755)
    yield [str(script)], pid_file
    if pid_file.exists() and alive(int(pid_file.read_text())):
        os.kill(int(pid_file.read_text()), 9)


def child_of(pid_file: Path) -> int:
    deadline = time.monotonic() + 10
    while not (pid_file.exists() and pid_file.read_text().strip()):
        assert time.monotonic() < deadline, "the stand-in driver did not start its child"
        time.sleep(0.01)
    return int(pid_file.read_text())


def test_an_interrupted_compile_ends_with_its_children(driver):
    command, pid_file = driver
    outcome = []
    thread = threading.Thread(target=lambda: outcome.append(compiler.run_compiler(command, 60)))
    thread.start()
    child = child_of(pid_file)
    deadline = time.monotonic() + 10          # registered: on a busy machine the child can
    while not compiler._running:              # write its pid before run_compiler adds it
        assert time.monotonic() < deadline, "run_compiler did not register the compiler"
        time.sleep(0.01)
    compiler.end_compilers()                           # what the interpreter's exit runs
    thread.join(10)
    assert not thread.is_alive(), "the output pipe stayed open: the child runs on"
    assert outcome and outcome[0][0] != 0
    deadline = time.monotonic() + 5
    while alive(child) and time.monotonic() < deadline:
        time.sleep(0.01)
    assert not alive(child)


def test_the_time_limit_ends_the_children(driver):
    command, pid_file = driver
    start = time.monotonic()
    with pytest.raises(CompilationError, match="ran longer than 0.5 s"):
        compiler.run_compiler(command, 0.5)
    assert time.monotonic() - start < 10
    child = child_of(pid_file)
    deadline = time.monotonic() + 5
    while alive(child) and time.monotonic() < deadline:
        time.sleep(0.01)
    assert not alive(child)
