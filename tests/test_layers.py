"""The layer rule: the pure modules import neither a simulator, an optimizer nor a plotter.

Each module is imported in a fresh interpreter (a module imported earlier in this
process would hide what the next one pulls in) and ``sys.modules`` is read back.
Every module of the package is checked unless it is listed in :data:`IMPURE`, so a
new module is pure until someone says otherwise here.
"""

import fnmatch
import json
import subprocess
import sys
from pathlib import Path

import pytest

import wheeljump

HEAVY = ("mujoco", "optuna", "torch", "matplotlib")
# Modules allowed to import the heavy ones (simulation, optimization, outputs, the CLI); globs
IMPURE = (
    "model",
    "importer",
    "importer.*",
    "sim",
    "reach",
    "render",
    "render.*",
    "report",
    "perturbations",
    "botp",
    "botp.*",
    "botp_*",
    "library",
    "robustness",
    "reproduce",
    "cli",
    "cli.*",
    "__main__",
)
# Must exist and be pure: the analytic models, the control layer and the plain data
REQUIRED_PURE = (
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
)

PACKAGE_DIR = Path(wheeljump.__file__).parent


def _modules() -> list[str]:
    """Dotted names (relative to ``wheeljump``) of every module and subpackage, found on disk."""
    names = []
    for f in sorted(PACKAGE_DIR.rglob("*.py")):
        parts = f.relative_to(PACKAGE_DIR).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if parts:
            names.append(".".join(parts))
    return names


def _impure(name: str) -> bool:
    return any(fnmatch.fnmatchcase(name, pat) for pat in IMPURE)


PURE = [m for m in _modules() if not _impure(m)]


def _imported_by(module: str) -> list[str]:
    """Heavy and impure-package modules in ``sys.modules`` after importing ``module`` afresh."""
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
    upper = [m for m in loaded if m.startswith("wheeljump.") and _impure(m.removeprefix("wheeljump."))]
    return sorted({m.split(".")[0] for m in heavy}) + upper


def test_the_required_pure_modules_exist():
    assert set(REQUIRED_PURE) <= set(PURE), set(REQUIRED_PURE) - set(PURE)


def test_import_wheeljump_is_light():
    assert _imported_by("wheeljump") == []


@pytest.mark.parametrize("name", PURE)
def test_a_pure_module_imports_no_simulator_optimizer_or_plotter(name):
    assert _imported_by(f"wheeljump.{name}") == []


def test_the_check_sees_a_heavy_import():
    """The probe itself: an impure module does show MuJoCo (else the tests above prove nothing)."""
    assert "mujoco" in _imported_by("wheeljump.model")
