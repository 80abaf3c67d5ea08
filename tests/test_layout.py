"""The package's layout, as docs/architecture.md states it: no import circles, no import up the
layers, imports at the top of modules (but optional dependencies), no function over 60 lines,
surfaces asked and never told apart by class, a problem class that only assembles, and the
page's example of adding a scene, run."""

import ast
import re
import subprocess
import sys
from collections import defaultdict

from wholebody import paths

PACKAGE = paths.SOURCE_ROOT / "lib" / "wholebody"
ARCHITECTURE = paths.SOURCE_ROOT / "docs" / "architecture.md"
# The layers of docs/architecture.md, bottom up: each top-level module or folder of the package.
LAYERS = {
    0: {"__init__", "errors", "paths", "kernels", "_dart", "spatial", "display", "provenance", "parameters"},
    1: {"robot", "knot_kinematics", "kinematics", "dynamics", "loops", "collision", "testing"},
    2: {"friction", "surfaces", "contact"},
    3: {"trajectory", "checks", "physical", "verify", "energetics", "viz"},
    4: {"constraints", "ik", "statics"},
    5: {"trajopt"},
    6: {"scenarios", "scenes"},
    7: {"cli", "figures", "replay", "sweep", "homework"},
}
LAYER = {unit: layer for layer, units in LAYERS.items() for unit in units}
# Imports inside functions that are allowed: optional dependencies (the sweeps' and the
# homework's extras), and the kernels module's, which must come after it sets the environment.
INNER_IMPORTS = {"kernels.py": {"ctypes", "importlib.metadata", "numpy", "numpy._core._multiarray_umath",
                                "numpy.core._multiarray_umath"},
                 "sweep/record.py": {"distributed"}, "sweep/runner.py": {"dask", "distributed"},
                 "sweep/store.py": {"pandas"}, "homework/course.py": {"nbgrader.apps", "traitlets.config"},
                 "homework/lab.py": {"tornado.websocket"},
                 "homework/checks.py": {"IPython", "IPython.display"}, "figures.py": {"nbformat", "nbclient"}}
MAX_FUNCTION_LINES = 60         # a function's body, its docstring not counted
MAX_PROBLEM_CLASS_LINES = 330
SURFACE_CLASSES = {"Plane", "Bar"}


def modules() -> dict[str, object]:
    """Each module of the package by dotted name, with its path and syntax tree."""
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = (path, ast.parse(path.read_text()))
    return out


def import_graph() -> dict[str, set[str]]:
    """The package's modules and the package modules each imports, at the top or inside a
    function (an import of a name from a package counts as an import of that package, or of its
    submodule of that name)."""
    mods = modules()
    graph = defaultdict(set)
    for name, (path, tree) in mods.items():
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        for node in ast.walk(tree):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parts = package.split(".")
                    base = ".".join(parts[:len(parts) - node.level + 1] + ([base] if base else []))
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base for a in node.names]
            for target in targets:
                while target not in mods and "." in target:
                    target = target.rsplit(".", 1)[0]
                if target in mods and target != name:
                    graph[name].add(target)
    return graph


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one node (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in list(graph):
        if v not in index:
            visit(v)
    return out


def unit(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def test_circles_are_found():
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert circles({"a": {"b"}, "b": set()}) == []


def test_no_import_circles():
    assert circles(import_graph()) == []


def test_every_unit_has_a_layer_and_no_import_goes_up():
    graph = import_graph()
    units = {unit(m) for m in modules()}
    assert units == set(LAYER), f"units without a layer: {units - set(LAYER)}; gone: {set(LAYER) - units}"
    upward = sorted(f"{a} -> {b}" for a, targets in graph.items() for b in targets
                    if LAYER[unit(b)] > LAYER[unit(a)])
    assert upward == []
    unit_graph = defaultdict(set)
    for a, targets in graph.items():
        unit_graph[unit(a)] |= {unit(b) for b in targets if unit(b) != unit(a)}
    assert circles(unit_graph) == []


def test_imports_are_at_the_top_but_optional_ones():
    inner = defaultdict(set)
    for path, tree in modules().values():
        for function in ast.walk(tree):
            if isinstance(function, ast.FunctionDef | ast.AsyncFunctionDef):
                for node in ast.walk(function):
                    if isinstance(node, ast.Import):
                        inner[str(path.relative_to(PACKAGE))] |= {a.name for a in node.names}
                    elif isinstance(node, ast.ImportFrom):
                        inner[str(path.relative_to(PACKAGE))].add("." * node.level + (node.module or ""))
    assert dict(inner) == INNER_IMPORTS


def _body_lines(function) -> int:
    body = function.body
    docstring = (isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
                 and isinstance(body[0].value.value, str) and len(body) > 1)
    return function.end_lineno - (body[1] if docstring else body[0]).lineno + 1


def test_no_function_is_long():
    functions = [(path, f) for path, tree in modules().values() for f in ast.walk(tree)
                 if isinstance(f, ast.FunctionDef | ast.AsyncFunctionDef)]
    long = sorted((_body_lines(f), f"{path.relative_to(PACKAGE)}:{f.lineno} {f.name}")
                  for path, f in functions if _body_lines(f) > MAX_FUNCTION_LINES)
    assert long == []


def test_surfaces_are_asked_not_told_apart_by_class():
    """No isinstance(..., Plane or Bar) outside surfaces.py: code asks a surface (its kind, cone,
    gap, frame, torque), so that a new surface needs no change elsewhere."""
    found = []
    for path, tree in modules().values():
        if path.name == "surfaces.py":
            continue
        for node in ast.walk(tree):
            if (isinstance(node, ast.Call) and getattr(node.func, "id", None) == "isinstance"
                    and len(node.args) == 2):
                names = {n.id if isinstance(n, ast.Name) else getattr(n, "attr", None)
                         for n in ast.walk(node.args[1])}
                if names & SURFACE_CLASSES:
                    found.append(f"{path.relative_to(PACKAGE)}:{node.lineno}")
    assert found == []


def test_the_problem_class_only_assembles():
    _, tree = modules()["wholebody.trajopt.transcription"]
    (cls,) = [n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Transcription"]
    assert cls.end_lineno - cls.lineno + 1 <= MAX_PROBLEM_CLASS_LINES
    for path, tree in modules().values():         # no module edits another's private attributes
        for node in ast.walk(tree):
            if isinstance(node, ast.Assign | ast.AugAssign):
                for target in node.targets if isinstance(node, ast.Assign) else [node.target]:
                    if (isinstance(target, ast.Attribute) and target.attr.startswith("_")
                            and not target.attr.startswith("__") and isinstance(target.value, ast.Name)
                            and target.value.id not in ("self", "cls")):
                        raise AssertionError(f"{path.relative_to(PACKAGE)}:{node.lineno} sets "
                                             f"{target.value.id}.{target.attr}")


def test_no_scene_is_told_apart_by_its_attributes():
    for name in ("scenes.py", "cli.py", "figures.py"):
        assert "hasattr(" not in (PACKAGE / name).read_text(), name


def test_adding_a_scene_as_the_architecture_page_shows():
    """The page's example, run as a user would: a LittleDog scene on a slope, registered,
    planned by the registry and certified."""
    text = ARCHITECTURE.read_text()
    section = text.split("## Adding a scene", 1)[1]
    (code,) = re.findall(r"```python\n(.*?)```", section, re.DOTALL)[:1]
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    assert "slope_shift: converged" in done.stdout and "PASSED" in done.stdout, done.stdout[-2000:]
