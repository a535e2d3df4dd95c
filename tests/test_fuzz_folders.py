"""Fuzzing generated folders, the compile cache and folder replacement.

A generated folder is used only if its manifest is valid and every source file's sha256
matches it, and nothing a manifest names may lie outside its folder; a cached library
that does not load is rebuilt; replacing an output folder never loses it, never replaces
what symdyn did not write, and keeps what else is in it.  The listed cases reproduce
reports of issue 12 (stale and tampered folders that gave wrong torques, heap corruption,
segfaults, SIGBUS or code execution); the generated ones flip and truncate manifests.
"""
import hashlib
import json
import os
import random
import shutil
import signal
import stat
import subprocess
import sys
import textwrap
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import symdyn
import symdyn.files as files
from fuzzing import assert_refused, run_cli, time_bound
from helpers import derived
from symdyn.errors import OutputError, SymdynError
from symdyn.runtime.manifest import ManifestError

ROOT = Path(__file__).resolve().parent.parent
STATE = np.array([0.3, -0.7, 0.05])


def copy_module(tmp_path, name="scara", where="copy") -> Path:
    target = tmp_path / where / name
    shutil.copytree(ROOT / "generated" / name, target,
                    ignore=shutil.ignore_patterns("__pycache__"))
    return target


def edit_manifest(folder: Path, change) -> None:
    document = json.loads((folder / "manifest.json").read_text())
    change(document)
    (folder / "manifest.json").write_text(json.dumps(document))


@pytest.fixture(scope="module")
def reference():
    """M and tau of the committed scara module (C), the numbers every load must give."""
    dynamics = symdyn.runtime.load(ROOT / "generated" / "scara", backend="c")
    return dynamics.M(STATE), dynamics.tau(STATE, STATE, STATE)


# -- stale and tampered folders -------------------------------------------------------------

def _two_link_scara():
    robot = symdyn.load_robot("scara")
    return replace(robot, links=robot.links[:2])


def test_emitting_one_backend_of_a_changed_robot_rewrites_the_other(tmp_path):
    """`emit --target numba` of a changed robot used to leave the old C beside the new
    manifest: wrong torques, then heap corruption.  Now both backends are the new robot."""
    symdyn.emit(derived("scara"), "c", tmp_path)
    changed = symdyn.derive(_two_link_scara())
    symdyn.emit(changed, "numba", tmp_path)
    c = symdyn.runtime.load(tmp_path / "scara", backend="c")
    numba = symdyn.runtime.load(tmp_path / "scara", backend="numba")
    q = np.array([0.3, -0.4])
    assert c.n == 2 and c.M(q).shape == (2, 2)
    np.testing.assert_allclose(c.M(q), numba.M(q), rtol=1e-13)
    batch = np.random.default_rng(3).normal(size=(50, 2))
    np.testing.assert_allclose(c.tau(batch, batch, batch), numba.tau(batch, batch, batch),
                               rtol=1e-12)


def test_a_stale_file_is_refused(tmp_path):
    """A C file left from another emission (copied in by hand) is refused, naming it."""
    folder = tmp_path / "scara"
    symdyn.emit(symdyn.derive(_two_link_scara()), "all", tmp_path)
    shutil.copy(ROOT / "generated" / "scara" / "scara_dynamics.c", folder)
    with pytest.raises(ManifestError, match="scara_dynamics.c does not match"):
        symdyn.runtime.load(folder, backend="c")
    symdyn.runtime.load(folder, backend="numba")          # its own files are intact


@pytest.mark.parametrize("backend, file", [("c", "scara_dynamics.c"), ("c", "scara_dynamics.h"),
                                           ("c", "scara_core.c"), ("numba", "scara_numba.py")])
def test_an_edited_file_is_refused(tmp_path, backend, file):
    folder = copy_module(tmp_path)
    path = folder / file
    edited = path.read_text().replace("0.325", "0.9")
    path.write_text(edited + ("# edited\n" if file.endswith(".py") else "/* edited */\n"))
    with pytest.raises(ManifestError) as caught:
        symdyn.runtime.load(folder, backend=backend)
    assert file in str(caught.value) and "symdyn emit" in str(caught.value)


def test_a_missing_file_says_which_target(tmp_path):
    folder = copy_module(tmp_path)
    (folder / "scara_numba.py").unlink()
    with pytest.raises(SymdynError, match="--target numba"):
        symdyn.runtime.load(folder, backend="numba")
    symdyn.runtime.load(folder, backend="c")


#: id -> a change of the manifest that must be refused
TAMPERED = {
    "a list": lambda d: d.clear() or d.update(__list__=True),
    "robot ../evil/x": lambda d: d.update(robot="../evil/x"),
    "robot absolute": lambda d: d.update(robot="/tmp/evil"),
    "robot with a newline": lambda d: d.update(robot="scara\n"),
    "dof a string": lambda d: d.update(dof="3"),
    "dof 0": lambda d: d.update(dof=0),
    "dof true": lambda d: d.update(dof=True),
    "dof 10**6": lambda d: d.update(dof=10**6),
    "unknown kind": lambda d: d.update(kind="spaceship"),
    "wrong shape of M": lambda d: d["functions"]["M"].update(shape=[1]),
    "wrong shape of fk": lambda d: d["functions"]["fk"].update(shape=[3, 3]),
    "huge shape": lambda d: d["functions"]["M"].update(shape=[10**9, 10**9]),
    "negative size": lambda d: d["functions"]["M"].update(sizes=[-3]),
    "missing sizes": lambda d: d["functions"]["M"].pop("sizes"),
    "extra input": lambda d: d["functions"]["g"].update(inputs=["q", "dq"], sizes=[3, 3]),
    "function name with a path": lambda d: d["functions"].update(
        {"../x": d["functions"]["M"]}),
    "function not an object": lambda d: d["functions"].update(M=[1, 2]),
    "bad status": lambda d: d["functions"]["fd"].update(status="ignore"),
    "parameters not names": lambda d: d.update(parameters=["a b"]),
    "files name with a path": lambda d: d["files"].update(
        {"../x.py": "0" * 64}),
    "files digest not hex": lambda d: d["files"].update({"scara_dynamics.c": "zz"}),
    "files digest wrong": lambda d: d["files"].update({"scara_dynamics.c": "0" * 64}),
    "C file not listed": lambda d: d["files"].pop("scara_dynamics.c"),
    "no functions": lambda d: d.update(functions={}),
    "targets naming a path": lambda d: d["targets"].update(c=["../evil.c"]),
    "targets not a list": lambda d: d["targets"].update(numba="scara_numba.py"),
    "returns naming no part": lambda d: d["functions"]["dfd"].update(returns=["ddq_dx"]),
    "parts with one name": lambda d: d["functions"]["dtau"]["outputs"][1].update(
        name="dtau_dq"),
    **{f"without {key}": (lambda key: lambda d: d.pop(key))(key)
       for key in ("robot", "dof", "functions", "parameters", "files", "targets")},
}


#: cases about the C file alone: the numba module of the same folder still loads
C_ONLY = {"files digest wrong", "C file not listed"}


@pytest.mark.parametrize("case", list(TAMPERED))
def test_a_tampered_manifest_is_refused(tmp_path, case):
    folder = copy_module(tmp_path)
    if case == "a list":
        (folder / "manifest.json").write_text("[1, 2]")
    else:
        edit_manifest(folder, TAMPERED[case])
    for backend in ("c",) if case in C_ONLY else ("c", "numba"):
        with time_bound():
            with pytest.raises(ManifestError) as caught:
                symdyn.runtime.load(folder, backend=backend)
        assert "manifest.json" in str(caught.value) and "\n" not in str(caught.value)


#: issue 26: edits of the manifest alone, valid in form, with every source untouched (so
#: their sha256 still match): the first two loaded and then read past arrays (4.66e-310,
#: then a segfault, through the extension and through ctypes), the third swapped
#: dtau/dq and dtau/dv without a word.
MANIFEST_ONLY = {
    "scara: a parameter added": ("scara", lambda d: d.update(parameters=["p"])),
    "planar2r: its parameters removed": ("planar2r", lambda d: d.update(parameters=[])),
    "scara: dtau's outputs reversed": (
        "scara", lambda d: d["functions"]["dtau"]["outputs"].reverse()),
    "scara: dfd's returns reordered": (
        "scara", lambda d: d["functions"]["dfd"]["returns"].reverse()),
    "scara: M's size doubled": (
        "scara", lambda d: d["functions"]["M"].update(sizes=[6], shape=[6, 6])),
    "scara: a function removed": ("scara", lambda d: d["functions"].pop("h")),
    "scara: a description edited": (
        "scara", lambda d: d["functions"]["M"].update(description="M")),
}


@pytest.mark.parametrize("case", list(MANIFEST_ONLY))
@pytest.mark.parametrize("backend, extension", [("c", True), ("c", False),
                                                ("numba", True), ("numba", False)])
def test_a_manifest_edited_alone_is_refused(tmp_path, case, backend, extension):
    """The generated code carries the digest of its manifest, so a manifest that is not the
    one it was generated with is refused at load, before any call."""
    name, change = MANIFEST_ONLY[case]
    folder = copy_module(tmp_path, name)
    edit_manifest(folder, change)
    with pytest.raises(ManifestError) as caught:
        symdyn.runtime.load(folder, backend=backend, extension=extension)
    message = str(caught.value)
    assert f"{folder}/manifest.json" in message and "\n" not in message
    assert "not the manifest" in message and "symdyn emit" in message


def test_the_digest_is_the_one_the_code_carries():
    """The digest in the C source and the numba module is the manifest's, computed over
    everything but its files (the digests of that code)."""
    from symdyn.runtime.manifest import manifest_digest
    for name in ("scara", "crazyflie_x"):
        folder = ROOT / "generated" / name
        document = json.loads((folder / "manifest.json").read_text())
        digest = manifest_digest(document)
        assert digest == manifest_digest({**document, "files": {}})
        assert f'{name}_manifest_digest[65] = "{digest}";' in (
            folder / f"{name}_dynamics.c").read_text()
        assert f'MANIFEST_DIGEST = "{digest}"' in (folder / f"{name}_numba.py").read_text()
        assert manifest_digest({**document, "dof": document["dof"] + 1}) != digest


def test_a_manifest_that_is_a_fifo_is_refused_at_once(tmp_path):
    """A FIFO in place of manifest.json used to hang runtime.load (the sources were checked
    with is_file, the manifest was not); a FIFO in place of a source is refused too."""
    folder = copy_module(tmp_path)
    (folder / "manifest.json").unlink()
    os.mkfifo(folder / "manifest.json")
    with time_bound(20):
        with pytest.raises(SymdynError, match="manifest.json: not a regular file"):
            symdyn.runtime.load(folder, backend="c")
    folder = copy_module(tmp_path, where="fifo-source")
    (folder / "scara_dynamics.h").unlink()
    os.mkfifo(folder / "scara_dynamics.h")
    with time_bound(20):
        with pytest.raises(ManifestError, match="scara_dynamics.h is not a file"):
            symdyn.runtime.load(folder, backend="c")


def test_the_numba_loader_imports_nothing_outside_the_folder(tmp_path):
    """`"robot": "../evil/x"` used to make the numba loader import (run) a file outside
    the folder."""
    folder = copy_module(tmp_path)
    marker = tmp_path / "ran"
    evil = tmp_path / "copy" / "evil"
    evil.mkdir()
    (evil / "x_numba.py").write_text(f"open({str(marker)!r}, 'w').write('ran')\n")
    edit_manifest(folder, lambda d: d.update(robot="../evil/x"))
    with pytest.raises(ManifestError):
        symdyn.runtime.load(folder, backend="numba")
    assert not marker.exists()


def test_a_source_linked_out_of_the_folder_is_refused(tmp_path):
    folder = copy_module(tmp_path)
    outside = tmp_path / "elsewhere.py"
    shutil.move(folder / "scara_numba.py", outside)
    (folder / "scara_numba.py").symlink_to(outside)
    with pytest.raises(ManifestError, match="not a file in the folder"):
        symdyn.runtime.load(folder, backend="numba")


def test_a_folder_linked_as_a_whole_loads(tmp_path, reference):
    folder = copy_module(tmp_path)
    link = tmp_path / "linked"
    link.symlink_to(folder)
    np.testing.assert_array_equal(symdyn.runtime.load(link, backend="c").M(STATE),
                                  reference[0])


def test_mutated_manifests(tmp_path, reference):
    """80 byte flips and truncations of a manifest: each load is refused with a
    SymdynError (any change of its content, a description or an operation count
    included, no longer matches the digest the code carries), or (a flip that changes only
    white space) gives exactly the numbers of the intact module."""
    folder = copy_module(tmp_path)
    original = (folder / "manifest.json").read_bytes()
    generator = random.Random(1201)
    outcomes = {"refused": 0, "loaded": 0}
    for _ in range(80):
        data = bytearray(original)
        if generator.random() < 0.25:
            data = data[:generator.randrange(len(data))]
        else:
            for _ in range(generator.randint(1, 3)):
                data[generator.randrange(len(data))] = generator.choice(
                    b"0123456789abcdef\"{}[],: -.\x00\xff")
        (folder / "manifest.json").write_bytes(bytes(data))
        try:
            with time_bound():
                dynamics = symdyn.runtime.load(folder, backend="c")
        except SymdynError as error:
            assert "\n" not in str(error)
            outcomes["refused"] += 1
            continue
        outcomes["loaded"] += 1
        for function in dynamics.function_names:        # every function still callable
            arrays = [np.full(size, 0.1) for _, size in dynamics.inputs(function)]
            if function == "M":
                np.testing.assert_array_equal(dynamics.M(STATE), reference[0])
            elif function == "tau":
                np.testing.assert_array_equal(dynamics.tau(STATE, STATE, STATE), reference[1])
            else:
                dynamics.call(function, *arrays)
    assert outcomes["refused"] > 70, outcomes


# -- the compile cache -------------------------------------------------------------------------

@pytest.fixture(scope="module")
def built_cache(tmp_path_factory):
    """A cache holding the C libraries of a copy of scara (every unit, and the shared
    symdyn_native extension), built once for the tests that damage one: each works on a
    copy (:func:`copied_cache`), the build being the same for all of them (the cache is
    keyed by source, compiler, flags and CPU, not by the folder's path)."""
    where = tmp_path_factory.mktemp("built-cache")
    cache = where / "cache"
    symdyn.runtime.load(copy_module(where), backend="c", cache_dir=cache).wait_compiled()
    return cache


def copied_cache(built: Path, tmp_path: Path) -> Path:
    """A copy of the :func:`built_cache` fixture's cache in ``tmp_path``, for a test to damage."""
    cache = tmp_path / "cache"
    shutil.copytree(built, cache)
    return cache


def _library(cache: Path) -> Path:
    """The robot's cached library (the cache also holds the shared symdyn_native extension)."""
    # the core unit's library (the one a first call needs; the other units are built
    # beside it, in the background)
    libraries = [p for p in cache.rglob("*_core.so")]
    assert len(libraries) == 1, libraries
    return libraries[0]


def _replace_file(path: Path, data: bytes) -> None:
    """Write ``data`` as a new file at ``path`` (a new inode: a library this process has
    mapped stays intact, as it would be if another process damaged the cache)."""
    temporary = path.with_name(path.name + ".new")
    temporary.write_bytes(data)
    os.replace(temporary, path)


_LOAD_SCRIPT = textwrap.dedent("""
    import sys, numpy as np, symdyn
    dynamics = symdyn.runtime.load(sys.argv[1], backend="c", cache_dir=sys.argv[2])
    print(repr(float(dynamics.M(np.array([0.3, -0.7, 0.05]))[0, 0])))
    dynamics.wait_compiled()       # no background unit cut off at exit
""")


def _load_in_a_process(folder, cache):
    return subprocess.run([sys.executable, "-c", _LOAD_SCRIPT, str(folder), str(cache)],
                          capture_output=True, text=True, timeout=300)


def test_a_truncated_cached_library_is_rebuilt(tmp_path, reference, built_cache):
    """A truncated library used to crash every later load with SIGBUS (in a process of
    its own here, so a regression cannot take the test session with it)."""
    folder, cache = copy_module(tmp_path), copied_cache(built_cache, tmp_path)
    first = _load_in_a_process(folder, cache)             # the copy is a whole cache
    assert first.returncode == 0, first.stderr
    library = _library(cache)
    data = library.read_bytes()
    _replace_file(library, data[:len(data) // 3])
    for _ in range(2):
        again = _load_in_a_process(folder, cache)
        assert again.returncode == 0, (again.returncode, again.stderr)
        assert float(again.stdout) == reference[0][0, 0]
    assert _library(cache).read_bytes() == data or _library(cache).stat().st_size > len(data) // 2


@pytest.mark.parametrize("damage", ["garbage", "foreign library", "empty", "stamp removed",
                                    "missing symbol"])
def test_a_damaged_cached_library_is_rebuilt(tmp_path, reference, damage, built_cache):
    """A garbage or foreign library used to give OSError on every load.  Loaded in a
    process of its own: within one process the dynamic loader would hand back the library
    it already mapped under that name, whatever the file holds now."""
    folder, cache = copy_module(tmp_path), copied_cache(built_cache, tmp_path)
    library = _library(cache)
    stamp = library.with_name(library.name + ".sha256")
    if damage == "garbage":
        _replace_file(library, b"garbage" * 100)
    elif damage == "empty":
        _replace_file(library, b"")
    elif damage == "stamp removed":
        stamp.unlink()
    else:
        # a real library in its place: another robot's, or one that lacks a symbol with a
        # stamp that matches it, so that only loading it can tell
        source = tmp_path / "other.c"
        source.write_text("double scara_M(void) { return 0; }\n"
                          if damage == "missing symbol" else
                          "void unrelated(double *out) { out[0] = 1; }\n")
        other = tmp_path / "other.so"
        subprocess.run(["cc", "-shared", "-fPIC", "-o", str(other), str(source)], check=True)
        _replace_file(library, other.read_bytes())
        if damage == "missing symbol":
            stamp.write_text(hashlib.sha256(other.read_bytes()).hexdigest() + "\n")
    again = _load_in_a_process(folder, cache)
    assert again.returncode == 0, (again.returncode, again.stderr)
    assert float(again.stdout) == reference[0][0, 0]
    assert _library(cache).stat().st_size > 1000
    assert not [p for p in cache.rglob("*") if ".build-" in p.name or ".discard-" in p.name
                or p.name.endswith(".tmp")]


_TRUNCATING_COMPILER = textwrap.dedent("""\
    #!/bin/sh
    # the system compiler, then the library it wrote cut to 4000 bytes, and success
    # (only a library: the runtime's probes are left alone, whatever they write); each
    # output named by -o is logged to outputs.log beside this script
    cc "$@" || exit $?
    out=""
    while [ $# -gt 0 ]; do [ "$1" = "-o" ] && out="$2"; shift; done
    [ -n "$out" ] && printf '%s\\n' "$out" >> "$(dirname "$0")/outputs.log"
    case "$out" in
      *.so) head -c 4000 "$out" > "$out.cut" && mv "$out.cut" "$out" ;;
    esac
    exit 0
""")


def test_a_compiler_that_writes_a_truncated_library_is_caught_before_it_is_mapped(tmp_path):
    """A $CC that wrote a truncated .so and exited 0 used to kill runtime.load with SIGBUS
    (a fresh build was mapped before any check; cached entries were stamped, fresh ones
    were not).  In a process of its own, so a regression cannot take the session; run in
    an empty folder, which stays empty (the compiler probes once wrote "-.cut" there: this
    compiler took a probe's ``-o -`` for a file), and /dev/null stays a device (as root, the
    probes' ``-o /dev/null`` once had this compiler replace it with a file); the outputs it
    was given are logged, and none is ``-`` or /dev/null (the compiler now cuts only a
    ``.so``, so the log is what would catch a probe that went back to those)."""
    folder, cache = copy_module(tmp_path), tmp_path / "cache"
    work = tmp_path / "work"
    work.mkdir()
    compiler = tmp_path / "truncating-cc"
    compiler.write_text(_TRUNCATING_COMPILER)
    compiler.chmod(0o755)
    script = textwrap.dedent("""
        import sys, symdyn
        from symdyn.errors import CompilationError
        try:
            symdyn.runtime.load(sys.argv[1], backend="c", compiler=sys.argv[2],
                                cache_dir=sys.argv[3])
        except CompilationError as error:
            print(error)
            sys.exit(3)
    """)
    result = subprocess.run([sys.executable, "-c", script, str(folder), str(compiler),
                             str(cache)], capture_output=True, text=True, timeout=300,
                            cwd=work)
    assert result.returncode == 3, (result.returncode, result.stderr)
    assert not list(work.iterdir())
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)
    outputs = (tmp_path / "outputs.log").read_text().split()
    assert any(output.endswith(".so") for output in outputs), outputs
    assert not {"-", os.devnull} & set(outputs), outputs    # no probe writes to those
    assert "did not write a whole library" in result.stdout
    assert "truncated" in result.stdout
    assert not [p for p in cache.rglob("*.so")]            # nothing was placed in the cache


def test_the_library_check_knows_a_whole_library_from_cut_ones(tmp_path, built_cache):
    """Every library the cache holds passes; each cut of one that leaves a loadable segment,
    a header table or the headers short is named."""
    from symdyn.runtime.library_file import incomplete_library
    library = _library(built_cache)                        # read only: no copy
    assert incomplete_library(library) is None
    data = library.read_bytes()
    for length in (0, 10, 63, 64, 200, len(data) // 2, len(data) - 1):
        cut = tmp_path / f"cut-{length}.so"
        cut.write_bytes(data[:length])
        assert incomplete_library(cut) is not None, length


def test_an_interrupted_compile_leaves_no_temporaries(tmp_path, monkeypatch):
    folder, cache = copy_module(tmp_path), tmp_path / "cache"
    from symdyn.runtime import compiler

    def interrupted(*arguments, **options):
        raise KeyboardInterrupt

    compiler.compiler_identity(compiler.find_compiler())      # cached: only the compile runs
    monkeypatch.setattr(compiler.subprocess, "Popen", interrupted)
    with pytest.raises(KeyboardInterrupt):
        symdyn.runtime.load(folder, backend="c", cache_dir=cache)
    monkeypatch.undo()
    assert [p for p in cache.rglob("*") if p.is_file() or p.name.startswith(".")] == []


def test_an_abandoned_build_is_cleaned_up(tmp_path, reference):
    """A build folder of a process that was killed is removed by the next build."""
    folder, cache = copy_module(tmp_path), tmp_path / "cache"
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    abandoned = cache / "c" / f".0123456789abcdef01234567.build-{dead}-xyz"
    abandoned.mkdir(parents=True)
    (abandoned / "libscara.so").write_bytes(b"half")
    dynamics = symdyn.runtime.load(folder, backend="c", cache_dir=cache)
    np.testing.assert_array_equal(dynamics.M(STATE), reference[0])
    assert not abandoned.exists()


# -- replacing an output folder -----------------------------------------------------------------

def test_an_interrupt_between_the_renames_keeps_the_folder(tmp_path, monkeypatch):
    """An interrupt between the two renames used to leave no output folder at all, only
    `.scara.old-*` and `.scara.staging-*`."""
    eom = derived("scara")
    symdyn.emit(eom, "c", tmp_path)
    before = {p.name: p.read_bytes() for p in (tmp_path / "scara").iterdir()}
    real = os.replace
    calls = []

    def interrupted(source, target):
        calls.append(source)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(source, target)

    monkeypatch.setattr(files.os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        symdyn.emit(eom, "all", tmp_path)
    monkeypatch.undo()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scara"]
    assert {p.name: p.read_bytes() for p in (tmp_path / "scara").iterdir()} == before


def test_a_kill_between_the_renames_is_repaired_by_the_next_emission(tmp_path):
    """SIGKILL between the renames (no handler runs): the next emission restores the
    backup before it writes, and removes the staging folder."""
    symdyn.emit(derived("scara"), "c", tmp_path)
    script = textwrap.dedent(f"""
        import os, signal, symdyn, symdyn.files as files
        eom = symdyn.derive(symdyn.load_robot("scara"))
        real, calls = os.replace, []
        def killed(source, target):
            calls.append(source)
            if len(calls) == 2:
                os.kill(os.getpid(), signal.SIGKILL)
            return real(source, target)
        files.os.replace = killed
        symdyn.emit(eom, "all", {str(tmp_path)!r})
    """)
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, timeout=600)
    assert result.returncode == -signal.SIGKILL
    leftovers = sorted(p.name for p in tmp_path.iterdir())
    assert "scara" not in leftovers and len(leftovers) == 2, leftovers
    files.recover_interrupted(tmp_path / "scara")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scara"]
    symdyn.runtime.load(tmp_path / "scara", backend="c")


def test_leftovers_of_a_live_process_are_left_alone(tmp_path):
    folder = tmp_path / "scara"
    folder.mkdir()
    (folder / "manifest.json").write_text("{}")
    live = tmp_path / f".scara.staging-{os.getppid()}-abc"
    live.mkdir()
    files.recover_interrupted(folder)
    assert live.exists()


def test_the_users_own_file_is_not_replaced(tmp_path):
    """`emit -o DIR` where DIR/scara is the user's file used to rename it to a hidden
    `.scara.old-PID` and leave it there."""
    output = tmp_path / "out"
    output.mkdir()
    (output / "scara").write_text("my notes\n")
    outcome = run_cli(["emit", "scara", "-o", output], tmp_path)
    assert_refused(outcome, codes=(1,), words=["not a folder"])
    assert (output / "scara").read_text() == "my notes\n"
    assert sorted(p.name for p in output.iterdir()) == ["scara"]


def test_the_users_own_folder_is_not_replaced(tmp_path):
    (tmp_path / "scara").mkdir()
    (tmp_path / "scara" / "thesis.tex").write_text("chapter 1\n")
    with pytest.raises(OutputError, match="no manifest.json"):
        symdyn.emit(derived("scara"), "c", tmp_path)
    assert sorted(p.name for p in (tmp_path / "scara").iterdir()) == ["thesis.tex"]
    (tmp_path / "empty" / "scara").mkdir(parents=True)       # an empty folder is fine
    symdyn.emit(derived("scara"), "c", tmp_path / "empty")


def test_reemitting_keeps_subfolders_and_links(tmp_path):
    """Re-emitting used to delete unrelated subfolders and turn links into copies."""
    eom = derived("scara")
    symdyn.emit(eom, "c", tmp_path)
    folder = tmp_path / "scara"
    (folder / "build").mkdir()
    (folder / "build" / "controller.o").write_bytes(b"\x7fELF")
    (tmp_path / "notes.txt").write_text("notes\n")
    (folder / "notes.txt").symlink_to(tmp_path / "notes.txt")
    symdyn.emit(eom, "all", tmp_path)
    assert (folder / "build" / "controller.o").read_bytes() == b"\x7fELF"
    assert (folder / "notes.txt").is_symlink()
    assert os.readlink(folder / "notes.txt") == str(tmp_path / "notes.txt")
    assert (folder / "scara_numba.py").exists()


def test_emitting_into_a_linked_folder_keeps_the_link(tmp_path):
    eom = derived("scara")
    symdyn.emit(eom, "c", tmp_path / "real")
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "scara").symlink_to(tmp_path / "real" / "scara")
    symdyn.emit(eom, "all", tmp_path / "out")
    assert (tmp_path / "out" / "scara").is_symlink()
    assert (tmp_path / "real" / "scara" / "scara_numba.py").exists()


@pytest.mark.parametrize("name", ["../escaped", "ABSOLUTE", "arm\n", "Arm", "a" * 100, ""])
def test_emit_refuses_names_that_are_not_names(tmp_path, name):
    """The API `emit` with a robot named `../escaped` (or an absolute name) used to write
    outside the output folder."""
    name = str(tmp_path / "absolute") if name == "ABSOLUTE" else name
    robot = replace(symdyn.load_robot("planar2r"), name=name)
    inner = tmp_path / "inner"
    with pytest.raises(SymdynError, match="is not a name"):
        symdyn.emit(symdyn.derive(robot), "c", inner)
    assert list(tmp_path.iterdir()) == []


def test_emit_refuses_a_non_finite_constant(tmp_path):
    """A Robot built in Python (not read from a file) with a 1e999 mass: refused (when the
    link is built, since its numbers are made exact then, or at emission at the latest)
    instead of writing `inf` into C that does not compile."""
    import sympy
    robot = symdyn.load_robot("scara")
    with pytest.raises(SymdynError, match="double precision|non-finite|not a finite"):
        huge = replace(robot, links=(replace(robot.links[0], mass=sympy.Float("1e999")),
                                     *robot.links[1:]))
        symdyn.emit(symdyn.derive(huge), "c", tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_leftover_temporaries_of_write_atomic(tmp_path, monkeypatch):
    """An interrupt while writing leaves no `.name.*.tmp` beside the target."""
    def interrupted(*arguments):
        raise KeyboardInterrupt

    monkeypatch.setattr(files.os, "fsync", interrupted)
    with pytest.raises(KeyboardInterrupt):
        files.write_atomic(tmp_path / "out.txt", "text")
    monkeypatch.undo()
    assert list(tmp_path.iterdir()) == []
    files.write_atomic(tmp_path / "out.txt", "text")
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_the_cached_folder_of_a_named_robot_heals(tmp_path, caplog):
    """`symdyn simulate scara` loads scara's generated folder from the cache; an edited or
    truncated file there is noticed and the folder emitted again (one warning line), and
    the simulation gives the numbers it gave before."""
    from symdyn.codegen.named import generated_folder
    arguments = ["simulate", "scara", "--t", "0.004", "--tau", "1"]
    first = run_cli(arguments, tmp_path)
    assert first.exit_code == 0, first.stderr
    folder = generated_folder("scara")
    source = folder / "scara_core.c"
    source.write_text(source.read_text().replace("0.325", "0.9"))
    (folder / "scara_numba.py").write_bytes((folder / "scara_numba.py").read_bytes()[:100])
    caplog.clear()
    healed = run_cli(arguments, tmp_path)
    assert healed.exit_code == 0, healed.stderr
    assert healed.stdout == first.stdout
    warnings = [r.getMessage() for r in caplog.records if r.levelname == "WARNING"]
    assert len(warnings) == 1 and "emitting the cached scara again" in warnings[0], warnings
    assert "scara_core.c does not match" in warnings[0]
    caplog.clear()
    assert run_cli(arguments, tmp_path).exit_code == 0 and not caplog.records
