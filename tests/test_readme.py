"""The README's first Python example runs as it stands and writes its PNG."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def python_example() -> str:
    """The first fenced ```python block of the README's "## Python" section."""
    text = README.read_text(encoding="utf-8")
    section = text.split("\n## Python", 1)
    assert len(section) == 2, "README has no '## Python' section"
    match = re.search(r"```python\n(.*?)```", section[1], re.S)
    assert match, "the README's Python section has no ```python block"
    return match.group(1)


@pytest.mark.slow
def test_readme_python_example_runs(tmp_path: Path) -> None:
    code = python_example()
    pngs = re.findall(r"[\"']([\w./-]+\.png)[\"']", code)
    assert pngs, "the example should write a PNG"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    for png in pngs:
        data = (tmp_path / png).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, png
    assert "height error" in proc.stdout
