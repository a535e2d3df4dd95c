"""Fuzzing the inputs: hostile and careless robot files, expressions and command-line
options each end in exit 1 or 2 with one line on stderr, never a traceback, a hang, a
file outside the output folder, or numbers that are not finite and real.

The listed cases reproduce reports of issue 12 (each hung, crashed or gave wrong numbers
before); the generated ones (byte flips and truncations of a robot file, random option
values) use fixed seeds.
"""
import math
import os
import random
import textwrap
from pathlib import Path

import pytest

import symdyn
from fuzzing import Hang, assert_refused, run_cli, time_bound
from symdyn.errors import RobotFileError

GOOD = textwrap.dedent("""\
    name: arm
    convention: standard
    gravity: [0, 0, -9.81]
    links:
      - joint: revolute
        a: 0.5
        alpha: pi/2
        d: 0.1
        mass: 2.0
        com: [-0.2, 0, 0]
        inertia: {xx: 0.01, yy: 0.02, zz: 0.025, xy: 0.001}
        friction: {viscous: 0.1, coulomb: 0.2}
      - joint: prismatic
        a: 0
        alpha: 0
        d: 0.2
        theta: 0
        mass: 1.0
        com: [0, 0, -0.1]
        inertia: {xx: 0.003, yy: 0.003, zz: 0.001}
    """)
QUADROTOR = textwrap.dedent("""\
    kind: quadrotor
    name: quad
    mass: 0.5
    inertia: {xx: 0.002, yy: 0.002, zz: 0.004}
    arm_length: 0.2
    thrust_coefficient: 3e-6
    drag_coefficient: 7e-8
    configuration: x
    rotor_directions: [1, -1, 1, -1]
    """)


def alias_bomb(where: str) -> str:
    """Nine levels of nine aliases each: 9**9 strings once expanded ("billion laughs")."""
    lines = ["description:", '  - &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    previous = "a"
    for anchor in "bcdefghi":
        lines.append(f"  - &{anchor} [" + ",".join([f"*{previous}"] * 9) + "]")
        previous = anchor
    body = GOOD.replace("name: arm\n", "") if where == "name" else GOOD
    if where == "name":
        return "\n".join(lines) + "\nname: *i\n" + body
    return "\n".join(lines) + "\n" + body.replace("mass: 1.0", "mass: *i")


def with_value(key_line: str, replacement: str) -> str:
    assert key_line in GOOD
    return GOOD.replace(key_line, replacement, 1)


#: id -> (robot file text, words the one-line error must contain)
ROBOT_FILES = {
    "alias bomb in name": (alias_bomb("name"), ["aliases are expanded"]),
    "alias bomb in a value": (alias_bomb("mass"), ["aliases are expanded"]),
    "recursive alias": (GOOD.replace("links:", "loop: &x [*x]\nlinks:"), ["recursive alias"]),
    "many aliases": ("x: &x 1\ny: [" + ", ".join(["*x"] * 150) + "]\n" + GOOD,
                     ["aliases"]),
    "9**9**9**9": (with_value("mass: 2.0", 'mass: "9**9**9**9"'), ["'mass'", "power"]),
    "10**10**10": (with_value("mass: 2.0", 'mass: "10**10**10"'), ["'mass'", "power"]),
    "2**1000000000": (with_value("mass: 2.0", 'mass: "2**1000000000"'), ["power"]),
    "sqrt(2)**(10**9)": (with_value("mass: 2.0", 'mass: "sqrt(2)**(10**9)"'), ["power"]),
    "(x+1)**100000": (with_value("a: 0.5", 'a: "(x+1)**100000"'), ["'a'", "exponent"]),
    "product of sums": (with_value("a: 0.5", 'a: "' + "*".join(
        f"(x{i}+y{i})" for i in range(8)) + '"'), ["terms"]),
    "300 nested parentheses": (with_value("mass: 2.0", 'mass: "' + "(" * 300 + "1"
                                          + ")" * 300 + '"'), ["nested"]),
    "500 signs": (with_value("mass: 2.0", 'mass: "' + "-" * 500 + '1"'), ["nested"]),
    "nested functions": (with_value("d: 0.1", 'd: "' + "sin(" * 150 + "1" + ")" * 150
                                    + '"'), ["nested more than"]),
    "sqrt(-2) as a mass": (with_value("mass: 2.0", 'mass: "sqrt(-2)"'), ["'mass'", "not real"]),
    "sqrt(-2) beside a symbol": (with_value("mass: 2.0", 'mass: "m*sqrt(-2)"'), ["not real"]),
    "cube root of a negative length": (with_value("a: 0.5", 'a: "(-8)**(1/3)"'),
                                       ["'a'", "not real"]),
    "Unicode digits": (with_value("mass: 2.0", 'mass: "\u0663.\u0665"'), ["unexpected character"]),
    "Unicode digit identifier": (with_value("mass: 2.0", 'mass: "m\u0663"'), ["unexpected"]),
    "5000-digit integer": (with_value("mass: 2.0", "mass: 1" + "0" * 5000), ["digits"]),
    "5000-digit hexadecimal": (with_value("mass: 2.0", "mass: 0x" + "f" * 5000), ["digits"]),
    "5000-digit string": (with_value("mass: 2.0", 'mass: "1' + "0" * 5000 + '"'), ["longer"]),
    "800-digit string": (with_value("mass: 2.0", 'mass: "1' + "0" * 800 + '"'), ["beyond"]),
    "mass 1e999 quoted": (with_value("mass: 2.0", 'mass: "1e999"'), ["'mass'", "beyond"]),
    "mass 1.0e999 unquoted": (with_value("mass: 2.0", "mass: 1.0e999"), ["'mass'", "beyond"]),
    "mass 1.0e+999": (with_value("mass: 2.0", "mass: 1.0e+999"), ["'mass'", "finite"]),
    "mass .nan": (with_value("mass: 2.0", "mass: .nan"), ["'mass'", "finite"]),
    "mass 1e-400": (with_value("mass: 2.0", 'mass: "1e-400"'), ["'mass'", "too small"]),
    "symbol times 1e999": (with_value("mass: 2.0", 'mass: "m*1e999"'), ["beyond"]),
    "huge inertia": (with_value("inertia: {xx: 0.01, yy: 0.02, zz: 0.025, xy: 0.001}",
                                'inertia: {xx: "1e400", yy: "1e400", zz: "1e400"}'),
                     ["inertia.xx", "beyond"]),
    "huge float inertia": (with_value("inertia: {xx: 0.01, yy: 0.02, zz: 0.025, xy: 0.001}",
                                      "inertia: {xx: 1.0e+308, yy: 1.0e+308, zz: 1.0e+308}"),
                           ["inertia.xx"]),
    "name with a trailing newline": (with_value("name: arm", 'name: "arm\\n"'),
                                     ["'name'", "arm\\n"]),
    "name with a path": (with_value("name: arm", "name: ../arm"), ["'name'"]),
    "name of 200 characters": (with_value("name: arm", "name: " + "a" * 200), ["'name'"]),
    "duplicate top-level key": (GOOD + "name: other\n", ["'name'", "duplicate"]),
    "duplicate nested key": (with_value("inertia: {xx: 0.003, yy: 0.003, zz: 0.001}",
                                        "inertia: {xx: 0.003, yy: 0.003, xx: 0.001}"),
                             ["'xx'", "duplicate"]),
    "deep YAML nesting": ("links: " + "[" * 200 + "]" * 200 + "\n", ["nested"]),
    "a date as a mass": (with_value("mass: 2.0", "mass: 2001-01-01"), ["'mass'"]),
    "YAML 1.1 octal mass": (with_value("mass: 2.0", "mass: 010"), ["'010'", "octal"]),
    "YAML 1.1 base-60 mass": (with_value("mass: 2.0", "mass: 1:30"), ["'1:30'", "base 60"]),
    "YAML 1.1 base-60 float": (with_value("mass: 2.0", "mass: 1:30.5"), ["base 60"]),
    "YAML 1.1 underscores": (with_value("mass: 2.0", "mass: 1_000"), ["'1_000'"]),
    "YAML 1.1 binary": (with_value("mass: 2.0", "mass: 0b11"), ["binary"]),
    "constant expression of 635376 terms": (
        with_value("mass: 2.0", 'mass: "(sqrt(2)+sqrt(3)+sqrt(5)-sqrt(7)-2)**60"'),
        ["'mass'", "terms"]),
    "a list as a mass": (with_value("mass: 2.0", "mass: [1, 2]"), ["'mass'"]),
    "a boolean as a length": (with_value("a: 0.5", "a: yes"), ["'a'"]),
    "code in an expression": (with_value("a: 0.5", 'a: "__import__(\'os\').system(\'true\')"'),
                              ["'a'"]),
    "python tag": ("name: !!python/object/apply:os.system ['true']\n", ["YAML"]),
    "not a mapping": ("- 1\n- 2\n", ["expected a mapping"]),
    "empty file": ("", ["expected a mapping"]),
    "joint is a huge list": (with_value("joint: revolute", "joint: [" + ", ".join(["1"] * 5000)
                                        + "]"), ["'joint'"]),
    "quadrotor sqrt(-2) arm": (QUADROTOR.replace("arm_length: 0.2", 'arm_length: "sqrt(-2)"'),
                               ["'arm_length'", "not real"]),
    "quadrotor 1e999 mass": (QUADROTOR.replace("mass: 0.5", 'mass: "1e999"'), ["'mass'"]),
    "quadrotor duplicate key": (QUADROTOR + "mass: 1\n", ["'mass'", "duplicate"]),
}


@pytest.mark.parametrize("case", list(ROBOT_FILES))
def test_hostile_robot_file(case, tmp_path):
    text, words = ROBOT_FILES[case]
    path = tmp_path / "robot.yaml"
    path.write_text(text, encoding="utf-8")
    with time_bound():
        with pytest.raises(RobotFileError) as caught:
            symdyn.load_robot(path)
    assert str(path) in str(caught.value)
    outcome = run_cli(["derive", path, "--what", "g"], tmp_path)
    assert_refused(outcome, codes=(2,), words=[str(path)])
    message = outcome.lines[0].replace(str(path), "")        # the words, not the path
    for word in words:
        assert word in message, message


def test_binary_and_oversized_files(tmp_path):
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"name: arm\n\xff\xfe\x00garbage")
    assert_refused(run_cli(["derive", binary], tmp_path), codes=(2,), words=["UTF-8"])
    huge = tmp_path / "huge.yaml"
    huge.write_text("# " + "x" * 1_100_000 + "\n")
    assert_refused(run_cli(["derive", huge], tmp_path), codes=(2,), words=["1 MB"])
    assert_refused(run_cli(["derive", tmp_path], tmp_path), codes=(2,))
    assert_refused(run_cli(["derive", "x" * 5000 + ".yaml"], tmp_path), codes=(2,))


def test_values_are_finite_and_real_after_loading(tmp_path):
    """What loads is usable: every numeric value is a finite real double."""
    path = tmp_path / "robot.yaml"
    path.write_text(with_value("mass: 2.0", 'mass: "2**(1/2) * (1 + 10**-3)"'))
    robot = symdyn.load_robot(path)
    for link in robot.links:
        for value in (link.a, link.alpha, link.d, link.theta, link.mass, *link.com,
                      *link.inertia):
            number = complex(value)
            assert number.imag == 0 and math.isfinite(number.real)


def _mutations(text: bytes, count: int, seed: int):
    """Byte flips, insertions of hostile bytes and truncations of ``text``."""
    generator = random.Random(seed)
    hostile = [b"\x00", b"\xff", b"*", b"&", b"[", b"{", b":", b"\n", b"-", b"9", b"e9",
               b"**", b"(", b"!!", b"'", b'"', b"\xd9\xa3", b" " * 40]
    for _ in range(count):
        data = bytearray(text)
        choice = generator.random()
        if choice < 0.3:
            data = data[:generator.randrange(len(data))]
        elif choice < 0.7:
            for _ in range(generator.randint(1, 4)):
                position = generator.randrange(len(data))
                data[position] = generator.randrange(256)
        else:
            for _ in range(generator.randint(1, 3)):
                position = generator.randrange(len(data))
                data[position:position] = generator.choice(hostile)
        yield bytes(data)


def test_mutated_robot_files(tmp_path):
    """120 byte flips / insertions / truncations of a robot file: each loads (a valid
    file, whose values are then finite and real) or is refused with a RobotFileError that
    names the file; every 6th also through the CLI."""
    refused = 0
    for index, data in enumerate(_mutations(GOOD.encode(), 120, seed=12)):
        path = tmp_path / f"mutant{index}.yaml"
        path.write_bytes(data)
        try:
            with time_bound():
                robot = symdyn.load_robot(path)
        except RobotFileError as error:
            refused += 1
            message = str(error)
            assert str(path) in message and "\n" not in message, message
            if index % 6 == 0:
                outcome = run_cli(["derive", path, "--what", "g"], tmp_path)
                assert_refused(outcome, codes=(2,), words=[str(path)])
            continue
        for link in robot.links:
            for value in (link.a, link.d, link.mass, *link.com, *link.inertia):
                if not value.free_symbols:
                    assert math.isfinite(float(value))
    assert refused > 60                     # most mutants are broken, as they should be


#: (command, option, the other arguments that make the rest of the command cheap)
_OPTIONS = [
    (["simulate", "scara", "--t", "0.005"], "--tau"),
    (["simulate", "scara", "--t", "0.005"], "--q0"),
    (["simulate", "scara", "--t", "0.005"], "--dt"),
    (["simulate", "scara"], "--t"),
    (["simulate", "scara", "--t", "0.005"], "--params"),
    (["simulate", "crazyflie_x", "--t", "0.005"], "--climb"),
    (["verify", "scara", "--no-backends"], "--states"),
    (["verify", "scara", "--no-backends", "--states", "1"], "--seed"),
    (["verify", "scara", "--no-backends", "--states", "1"], "--tolerance"),
    (["eval", "scara"], "--q"),
    (["eval", "scara", "--q", "0,0,0"], "--dq"),
    (["eval", "planar2r", "--q", "0,0"], "--params"),
    (["bench", "scara", "--quick"], "--batch"),
    (["latex", "scara", "-o", "out/x.tex"], "--budget"),
    (["derive", "scara"], "--what"),
    (["emit", "scara", "-o", "out"], "--target"),
    (["simulate", "scara", "--t", "0.005"], "--method"),
]
_BAD_VALUES = ["nan", "inf", "-inf", "1e999", "-1", "0", "a", "", "1,2,3,4,5", "\u0663",
               "1_000", "0x10", "--", "1e9", "-1e-320", "9" * 400, "1e-999", ",,,",
               "q1=1", "I1=nan", "\n", "1e308,1e308,1e308"]


def test_random_option_values(tmp_path):
    """Random hostile values of every numeric or listed option (fixed seed): refused
    with exit 2 and one line, or (the few valid ones) a success."""
    generator = random.Random(1212)
    (tmp_path / "out").mkdir()
    refused = 0
    for _ in range(40):
        arguments, option = generator.choice(_OPTIONS)
        value = generator.choice(_BAD_VALUES)
        while arguments[0] in ("verify", "bench") and value in ("0", "1e9"):
            value = generator.choice(_BAD_VALUES)         # valid there, and slow
        outcome = run_cli([*arguments, option, value], tmp_path, allowed=("out",))
        if outcome.exit_code == 0:
            assert "Traceback" not in outcome.stderr
            continue
        refused += 1
        assert_refused(outcome, codes=(2,))
    assert refused >= 30


#: id -> (arguments, exit code, words); each reproduces a report of issue 12
CLI_CASES = {
    "simulate --tau a": (["simulate", "scara", "--tau", "a"], 2, ["--tau"]),
    "simulate --t inf": (["simulate", "scara", "--t", "inf"], 2, ["--t"]),
    "simulate --t nan": (["simulate", "scara", "--t", "nan"], 2, ["--t"]),
    "simulate --t 1e9": (["simulate", "scara", "--t", "1e9"], 2, ["steps"]),
    "simulate --dt 1e-300": (["simulate", "scara", "--dt", "1e-300"], 2, ["steps"]),
    "simulate --dt 0": (["simulate", "scara", "--dt", "0"], 2, ["--dt"]),
    "simulate --q0 nan": (["simulate", "scara", "--q0", "nan,0,0", "--t", "0.01"], 2,
                          ["--q0"]),
    "simulate --tau 1e999": (["simulate", "scara", "--tau", "1e999"], 2, ["--tau"]),
    "simulate quadrotor --t 1e9": (["simulate", "crazyflie_x", "--t", "1e9"], 2, ["steps"]),
    "verify --states 0": (["verify", "scara", "--states", "0"], 2, ["--states"]),
    "verify --states -1": (["verify", "scara", "--states", "-1"], 2, ["--states"]),
    "verify --seed -1": (["verify", "scara", "--seed", "-1"], 2, ["--seed"]),
    "verify --tolerance nan": (["verify", "scara", "--tolerance", "nan"], 2, ["--tolerance"]),
    "bench --batch 0": (["bench", "scara", "--batch", "0"], 2, ["--batch"]),
    "latex --budget nan": (["latex", "scara", "-o", "x.tex", "--budget", "nan"], 2,
                           ["--budget"]),
    "eval with Unicode digits": (["eval", "scara", "--q", "\u0663,1,1"], 2, ["--q"]),
    "eval overflowing": (["eval", "scara", "--q", "1,1,1", "--dq", "1e200,1,1"], 2,
                         ["not finite"]),
    "eval --params nan": (["eval", "planar2r", "--q", "0,0", "--params",
                           "I1=nan,I2=0.1,g=9.81,l1=1,l2=1,lc1=0.5,lc2=0.5,m1=1,m2=1"], 2,
                          ["I1"]),
    "unknown option": (["--bogus"], 2, ["--bogus"]),
    "unknown command": (["frobnicate"], 2, ["frobnicate"]),
    "missing argument": (["simulate"], 2, ["ROBOT"]),
    "unknown backend": (["simulate", "scara", "--backend", "fortran"], 2, ["--backend"]),
    "output to a full disk": (["derive", "scara", "-o", "full"], 1, ["No space left"]),
    "simulate output to a full disk": (["simulate", "scara", "--t", "0.002", "-o", "full"], 1,
                                       ["No space left"]),
    "output below a file": (["derive", "scara", "-o", "robot.txt/eom.txt"], 1,
                            ["cannot write"]),
    "emit below a file": (["emit", "scara", "-o", "robot.txt/out"], 1, ["cannot write"]),
    "output to a folder": (["derive", "scara", "-o", "folder"], 1, ["folder"]),   # DESIGN: 1
    "emit into a file": (["emit", "scara", "-o", "robot.txt"], 1, ["is a file"]),
    "simulate a million steps": (["simulate", "scara", "--t", "1000", "--dt", "0.001"], 2,
                                 ["100,000"]),
    "excite with 50 harmonics": (["excite", "scara", "-o", "t.csv", "--harmonics", "50"], 2,
                                 ["--harmonics"]),
    "excite with 100 starts": (["excite", "scara", "-o", "t.csv", "--starts", "100"], 2,
                               ["--starts"]),
    "excite at a rate below the harmonics": (["excite", "scara", "-o", "t.csv", "--rate",
                                              "0.001"], 2, ["--rate", "harmonics"]),
    "eval with an empty value": (["eval", "scara", "--q", "0.1,,0.2,0.3"], 2,
                                 ["--q", "empty value"]),
    "emit past a device": (["emit", "scara", "--target", "c", "-o", "/dev/full"], 1,
                           ["/dev/full is a device"]),
    "emit into a link that loops": (["emit", "scara", "--target", "c", "-o", "loop"], 1,
                                    ["loop", "symbolic links"]),
    "robot file that is a folder": (["eval", "folder/", "--q", "0"], 2, ["a folder"]),
    "robot file that is a device": (["eval", "/dev/zero", "--q", "0"], 2, ["a device"]),
}


@pytest.mark.parametrize("case", list(CLI_CASES))
def test_bad_command_line(case, tmp_path):
    arguments, code, words = CLI_CASES[case]
    (tmp_path / "full").symlink_to("/dev/full")     # a link: a regression replaces the link
    (tmp_path / "robot.txt").write_text("not a folder\n")
    (tmp_path / "folder").mkdir()
    (tmp_path / "loop").symlink_to("loop")
    outcome = run_cli(arguments, tmp_path)
    assert_refused(outcome, codes=(code,), words=words)
    assert Path("/dev/full").is_char_device()


def test_last_resort_handler(monkeypatch, tmp_path):
    """An unexpected exception is one line and exit 1; --debug or SYMDYN_DEBUG=1 shows the
    traceback."""
    from symdyn.io import bundled as robots          # the command lists its names

    def broken(*arguments, **options):
        raise ZeroDivisionError("a bug\nover two lines")

    monkeypatch.setattr(robots, "bundled_robot_names", broken)
    outcome = run_cli(["robots"], tmp_path)
    assert_refused(outcome, codes=(1,), words=["internal error", "ZeroDivisionError",
                                               "a bug over two lines", "--debug"])
    outcome = run_cli(["--debug", "robots"], tmp_path)
    assert outcome.exit_code == 1 and "Traceback" in outcome.stderr
    monkeypatch.setenv("SYMDYN_DEBUG", "1")
    outcome = run_cli(["robots"], tmp_path)
    assert outcome.exit_code == 1 and "Traceback" in outcome.stderr
    monkeypatch.setenv("SYMDYN_DEBUG", "0")
    monkeypatch.setattr(robots, "bundled_robot_names", lambda: (_ for _ in ()).throw(
        MemoryError()))
    assert_refused(run_cli(["robots"], tmp_path), codes=(1,), words=["out of memory"])


def test_time_bound_catches_a_hang():
    """The fuzz tests' own guard works (a hang would otherwise stall the suite)."""
    with pytest.raises(Hang):
        with time_bound(0.2):
            while True:
                pass


def test_a_robot_file_that_is_a_fifo_is_refused_not_waited_on(tmp_path):
    fifo = tmp_path / "robot.yaml"
    os.mkfifo(fifo)
    assert_refused(run_cli(["eval", fifo, "--q", "0"], tmp_path), codes=(2,),
                   words=["FIFO"])


def test_a_folder_named_like_a_bundled_robot_does_not_hide_it(tmp_path):
    """``symdyn emit scara -o .`` writes ./scara/: a later ``symdyn ... scara`` there still
    means the bundled robot (it said "no such robot file")."""
    (tmp_path / "scara").mkdir()
    outcome = run_cli(["eval", "scara", "--q", "0,0,0"], tmp_path)
    assert outcome.exit_code == 0, outcome.stderr


def test_excite_says_when_the_limits_leave_no_motion(tmp_path):
    """``--position-limit 1e-9`` wrote a useless trajectory without a word: now a note.
    (A subprocess without the 30 s bound: an optimisation, slow on a loaded machine.)"""
    import subprocess
    import sys
    done = subprocess.run([sys.executable, "-m", "symdyn.cli", "excite", "scara", "-o",
                           "t.csv", "--harmonics", "2", "--starts", "1", "--period", "2",
                           "--position-limit", "1e-9"], capture_output=True, text=True,
                          cwd=tmp_path, timeout=900)
    assert done.returncode == 0, done.stderr
    assert "note: the condition number" in done.stderr and "too little motion" in done.stderr
