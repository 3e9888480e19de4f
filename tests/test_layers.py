"""The layer rule, read from the source: every import of every module, inside functions too.

:data:`LAYERS` writes the intended order down once, lowest first; each layer is a list of
module globs (dotted names under ``wheeljump``; ``__init__`` is the package itself). A module
may import a module of its own layer or of a lower one, never of a higher one. Each module's
source is parsed with :mod:`ast` and every ``import`` and ``from ... import`` in it is read:
at the top, inside functions, under ``if TYPE_CHECKING:`` (a lower layer does not name a
higher one's types either). The import graph must have no cycle; a cycle is read over the
imports that run (an import under ``if TYPE_CHECKING:`` runs only in a type checker, so it
counts for the layers, not for the cycles). A module in no layer fails the test with its
name, so each new module is placed here on purpose.

The pure layers (up to the plant protocol) are also imported, each module in a fresh
interpreter, and must pull in neither a simulator, an optimizer nor a plotter.
"""

from __future__ import annotations

import ast
import fnmatch
import json
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

import wheeljump

# Lowest first. A module may import its own layer's modules and lower layers' ones.
LAYERS: list[tuple[str, list[str]]] = [
    ("foundation", ["errors", "files", "disk_cache", "pool"]),
    ("robot spec", ["robot", "spec_checks"]),
    (
        "analytic models and data",
        [
            "kinematics",
            "envelope",
            "leg_range",
            "balance",
            "wjbd",
            "profiles",
            "motion",
            "scene",
            "moving",
            "trajectory",
            "estimate_summary",
            "metrics",
        ],
    ),
    (
        "control",
        [
            "controller",
            "closed_loop",
            "hip_design",
            "joint_gains",
            "laws",
            "flight",
            "contact",
            "landing",
            "landing_paths",
            "push_off",
            "leg_commands",
            "wheel_balance",
            "plan",
            "jump_plan",
            "sequencer",
            "estimation",
            "state_estimation",
            "robot_limits",
            "family",
            "postures",
            "commands",
            "sensors",
            "drive",
        ],
    ),
    ("plans", ["plans"]),
    ("plant protocol", ["plant"]),
    (
        "simulation",
        [
            "model",
            "mujoco_plant",
            "upkie_model",
            "upkie_servos",
            "upkie_plant",
            "recorder",
            "sim",
            "rolling",
            "importer",
            "importer.*",
        ],
    ),
    ("search and replay", ["reach", "botp", "botp.*", "library", "library.*", "perturbations", "robustness"]),
    ("planning", ["planning", "crossing", "scenario"]),
    ("outputs", ["render", "render.*", "report", "reproduce", "reproduce.*"]),
    ("interfaces", ["cli", "cli.*", "__init__"]),
]
PURE_UP_TO = "plant protocol"  # this layer and the ones below import no heavy package
HEAVY = ("mujoco", "optuna", "torch", "matplotlib")
# Must exist (a rename must be made here too, or the checks below would pass on nothing)
REQUIRED = (
    "robot",
    "kinematics",
    "balance",
    "wjbd",
    "profiles",
    "controller",
    "drive",
    "metrics",
    "trajectory",
    "plans",
    "errors",
    "files",
    "scene",
    "motion",
    "moving",
    "sequencer",
    "sim",
    "reach",
    "botp",
    "library",
    "planning",
    "cli",
)

PACKAGE_DIR = Path(wheeljump.__file__).parent
ROOT = "__init__"  # the short name of the package itself


def _short(dotted: str) -> str:
    """``wheeljump.botp._space`` -> ``botp._space``; ``wheeljump`` -> ``__init__``."""
    return ROOT if dotted == "wheeljump" else dotted.removeprefix("wheeljump.")


def _files() -> dict[str, Path]:
    """Short name -> source file of every module and subpackage of the package."""
    out = {}
    for f in sorted(PACKAGE_DIR.rglob("*.py")):
        parts = f.relative_to(PACKAGE_DIR).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts) if parts else ROOT] = f
    return out


FILES = _files()


def _layer_of(name: str) -> int | None:
    for i, (_, globs) in enumerate(LAYERS):
        if any(fnmatch.fnmatchcase(name, g) for g in globs):
            return i
    return None


@dataclass(frozen=True)
class Import:
    target: str  # short name of the imported module
    line: int
    typing_only: bool  # under `if TYPE_CHECKING:`


def _dotted(name: str) -> str | None:
    """The package's module a dotted import names: its longest prefix that is a module."""
    parts = name.split(".")
    if parts[0] != "wheeljump":
        return None
    while parts:
        short = _short(".".join(parts))
        if short in FILES:
            return short
        parts.pop()
    return None


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(name: str) -> list[Import]:
    """Every import of the package's modules in ``name``'s source, wherever it stands."""
    path = FILES[name]
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    dotted = "wheeljump" if name == ROOT else f"wheeljump.{name}"
    package = dotted if path.name == "__init__.py" else dotted.rpartition(".")[0]
    out: list[Import] = []

    def add(target: str | None, node: ast.stmt, typing_only: bool) -> None:
        if target is not None and target != name:
            out.append(Import(target, node.lineno, typing_only))

    def visit(node: ast.AST, typing_only: bool) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for child in node.body:
                visit(child, True)
            for child in node.orelse:
                visit(child, typing_only)
            return
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(_dotted(alias.name), node, typing_only)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            for alias in node.names:  # `from wheeljump import botp` imports the module botp
                add(_dotted(f"{module}.{alias.name}") or _dotted(module), node, typing_only)
        for child in ast.iter_child_nodes(node):
            visit(child, typing_only)

    visit(tree, False)
    return out


IMPORTS = {name: _imports(name) for name in FILES}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def strongconnect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                strongconnect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            strongconnect(v)
    return found


def test_every_module_is_placed_in_a_layer():
    unplaced = sorted(name for name in FILES if _layer_of(name) is None)
    assert not unplaced, (
        f"modules in no layer: {', '.join(unplaced)}; add each to the layer it belongs to in "
        f"tests/test_layers.py LAYERS ({' < '.join(n for n, _ in LAYERS)})"
    )


def test_the_required_modules_exist():
    assert set(REQUIRED) <= set(FILES), sorted(set(REQUIRED) - set(FILES))


def test_no_import_climbs_to_a_higher_layer():
    climbs = []
    for name, imports in sorted(IMPORTS.items()):
        mine = _layer_of(name)
        if mine is None:
            continue  # reported by test_every_module_is_placed_in_a_layer
        for imp in imports:
            theirs = _layer_of(imp.target)
            if theirs is not None and theirs > mine:
                climbs.append(
                    f"{FILES[name].relative_to(PACKAGE_DIR.parent)}:{imp.line} {name} "
                    f"({LAYERS[mine][0]}) imports {imp.target} ({LAYERS[theirs][0]})"
                )
    assert not climbs, "imports that climb:\n" + "\n".join(climbs)


def test_there_is_no_import_cycle():
    graph = {name: {i.target for i in imports if not i.typing_only} for name, imports in IMPORTS.items()}
    cycles = _cycles(graph)
    assert not cycles, "import cycles: " + "; ".join(" <-> ".join(c) for c in cycles)


def test_the_reader_sees_imports_inside_functions_and_relative_ones():
    """The probe itself: imports the runtime check would miss are found."""
    targets = {i.target for i in IMPORTS["metrics"]}
    assert "scene" in targets  # `from wheeljump.scene import wheel_gaps` inside a function
    assert "botp._settings" in {i.target for i in IMPORTS["botp._objective"]}  # `from ._settings`
    assert "botp" in {i.target for i in IMPORTS["library._build"]}  # `from wheeljump import botp`
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _cycles(graph) == [["a", "b", "c"]]


# ---------------------------------------------------------------- the pure layers, imported
PURE_LAYERS = [n for n, _ in LAYERS[: [n for n, _ in LAYERS].index(PURE_UP_TO) + 1]]
PURE = [name for name in FILES if (i := _layer_of(name)) is not None and LAYERS[i][0] in PURE_LAYERS]


def _imported_by(module: str) -> list[str]:
    """Heavy and impure-layer modules in ``sys.modules`` after importing ``module`` afresh."""
    code = (
        "import importlib, json, sys\n"
        f"importlib.import_module({module!r})\n"
        "print(json.dumps(sorted(sys.modules)))\n"
    )
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert res.returncode == 0, res.stderr
    loaded = json.loads(res.stdout.strip().splitlines()[-1])
    heavy = [m for m in loaded if m.split(".")[0] in HEAVY]
    upper = [m for m in loaded if m.startswith("wheeljump.") and _short(m) not in PURE]
    return sorted({m.split(".")[0] for m in heavy}) + upper


def test_import_wheeljump_is_light():
    assert _imported_by("wheeljump") == []


@pytest.mark.parametrize("name", PURE)
def test_a_pure_module_imports_no_simulator_optimizer_or_plotter(name):
    assert _imported_by(f"wheeljump.{name}") == []


def test_the_check_sees_a_heavy_import():
    """The probe itself: an impure module does show MuJoCo (else the tests above prove nothing)."""
    assert "mujoco" in _imported_by("wheeljump.model")
