"""The package stays readable: no module over 450 lines, no class over 150 (read with ast)."""

from __future__ import annotations

import ast
from pathlib import Path

import wheeljump

PACKAGE_DIR = Path(wheeljump.__file__).parent
MAX_MODULE_LINES = 450
MAX_CLASS_LINES = 150


def _modules() -> list[Path]:
    return sorted(PACKAGE_DIR.rglob("*.py"))


def test_no_module_is_over_its_limit() -> None:
    long = {
        str(f.relative_to(PACKAGE_DIR)): n
        for f in _modules()
        if (n := f.read_text().count("\n")) > MAX_MODULE_LINES
    }
    assert not long, f"modules over {MAX_MODULE_LINES} lines: {long}"


def test_no_class_is_over_its_limit() -> None:
    long = {}
    for f in _modules():
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ClassDef) and node.end_lineno is not None:
                n = node.end_lineno - node.lineno + 1
                if n > MAX_CLASS_LINES:
                    long[f"{f.relative_to(PACKAGE_DIR)}:{node.name}"] = n
    assert not long, f"classes over {MAX_CLASS_LINES} lines: {long}"
