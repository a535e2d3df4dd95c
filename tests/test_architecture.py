"""The package's layers import downward only, and there is no import cycle
(docs/ARCHITECTURE.md).  Imports are read from the source (module level and inside
functions), not by importing it."""
import ast
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "symdyn"

# docs/ARCHITECTURE.md: a module may import its own package and packages of lower rank
RANKS = {"base": 0, "model": 1, "runtime": 1, "io": 2, "symbolic": 3, "programs": 4,
         "codegen": 5, "numeric": 6, "checks": 7, "sim": 7, "latex": 7, "identification": 7,
         "view": 7,
         "bench": 8,
         "cli": 9, "root": 10}
BASE_MODULES = {"_version", "errors", "files", "registry", "progress"}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def modules() -> dict:
    return {module_name(p): p for p in PACKAGE.rglob("*.py")}


def imported_modules(name: str, path: Path, known: set) -> set:
    """symdyn modules imported anywhere in the file (relative imports resolved)."""
    tree = ast.parse(path.read_text(), str(path))
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
            found.update(t for t in targets if t.split(".")[0] == "symdyn")
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            if source.split(".")[0] != "symdyn":
                continue
            for alias in node.names:
                candidate = f"{source}.{alias.name}"
                found.add(candidate if candidate in known else source)
    return {f for f in found if f in known and f != name}


def layer(name: str) -> str:
    parts = name.split(".")
    if len(parts) == 1:
        return "root"
    if parts[1] in BASE_MODULES:
        return "base"
    return parts[1]


def graph() -> dict:
    known = modules()
    names = set(known)
    return {name: imported_modules(name, path, names) for name, path in known.items()}


def test_every_module_has_a_layer():
    unknown = {name for name in modules() if layer(name) not in RANKS}
    assert not unknown, f"modules outside the layers of docs/ARCHITECTURE.md: {unknown}"


def test_layers_import_downward_only():
    upward = []
    for name, targets in graph().items():
        mine = layer(name)
        for target in targets:
            theirs = layer(target)
            if theirs == mine:
                continue
            if RANKS[theirs] >= RANKS[mine]:
                upward.append(f"{name} -> {target} ({mine} may not import {theirs})")
    assert not upward, "\n".join(sorted(upward))


def test_no_import_cycles():
    edges = graph()
    index, low, on_stack, stack, cycles = {}, {}, set(), [], []
    counter = [0]

    def visit(node):
        index[node] = low[node] = counter[0]
        counter[0] += 1
        stack.append(node)
        on_stack.add(node)
        for target in edges[node]:
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    sys.setrecursionlimit(10000)
    for node in edges:
        if node not in index:
            visit(node)
    assert not cycles, f"import cycles: {cycles}"


def test_the_architecture_test_sees_an_upward_import(tmp_path):
    """The rules catch what they are meant to (a function-level upward import)."""
    known = {"symdyn.model.robot", "symdyn.codegen.emission", "symdyn.codegen"}
    source = tmp_path / "robot.py"
    source.write_text("def f():\n    from ..codegen.emission import emit\n")
    found = imported_modules("symdyn.model.robot", source, known)
    assert found == {"symdyn.codegen.emission"}
    assert RANKS[layer("symdyn.codegen.emission")] > RANKS[layer("symdyn.model.robot")]


def test_at_most_eight_plain_modules_at_the_top():
    plain = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert len(plain) <= 8, plain


def test_no_scattered_kind_tests():
    """Model kinds are dispatched through symdyn.registry only."""
    pattern = re.compile(r"getattr\([^)]*[\"']kind[\"']|hasattr\([^)]*input_symbols|"
                         r"==\s*[\"'](quadrotor|manipulator)[\"']|\.name\s*==\s*[\"'](c|numba)"
                         r"[\"']|function\s*==\s*[\"'](fd|rotor_speeds)[\"']")
    offenders = [f"{p.relative_to(ROOT)}:{number}: {line.strip()}"
                 for p in PACKAGE.rglob("*.py")
                 for number, line in enumerate(p.read_text().splitlines(), 1)
                 if pattern.search(line)]
    assert not offenders, "\n".join(offenders)


def test_loading_generated_code_imports_no_symbolic_side(tmp_path):
    script = f"""
import sys
import numpy as np
import symdyn.runtime
for backend in ("c", "numba"):
    dyn = symdyn.runtime.load({str(ROOT / 'generated' / 'puma560')!r}, backend=backend)
    dyn.tau(np.zeros(6), np.zeros(6), np.zeros(6))
heavy = [m for m in ("sympy", "jinja2", "symdyn.symbolic", "symdyn.codegen", "symdyn.io")
         if m in sys.modules]
print("heavy:", heavy)
"""
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                            timeout=600, cwd=tmp_path,
                            env={"SYMDYN_CACHE_DIR": str(tmp_path / "cache"),
                                 "PATH": "/usr/bin:/bin", "HOME": str(tmp_path)})
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().endswith("heavy: []"), result.stdout
