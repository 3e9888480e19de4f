"""Every script in examples/ runs as documented: exit 0, and it writes the files it says.

Each runs in its own process with a time budget (seconds, a few times what it takes here);
those that take over 20 s here are marked slow.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

# script -> (the files it writes into its OUT_DIR, time budget s, seconds it takes here)
SCRIPTS: dict[str, tuple[tuple[str, ...], float, float]] = {
    "jump_and_plot.py": (("jump.png", "jump.csv"), 60, 3),
    "botp_study.py": (("plan.json", "studies.db"), 120, 11),
    "library.py": (("library.json",), 180, 19),
    "rolling_step.py": (("rolling.json", "rolling.png"), 60, 7),
    "import_urdf.py": (("robot.toml",), 60, 4),
}
SLOW_S = 20.0  # s: a script slower than this here is marked slow


def run(script: str, out_dir: Path, budget_s: float) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "MPLBACKEND": "Agg"}
    return subprocess.run(
        [sys.executable, str(EXAMPLES / script), str(out_dir)],
        cwd=out_dir,
        env=env,
        capture_output=True,
        text=True,
        timeout=budget_s,
    )


def check_written(path: Path) -> None:
    """The file is there and is what its suffix says."""
    assert path.is_file() and path.stat().st_size > 0, f"{path.name} not written"
    if path.suffix == ".png":
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", path.name
    elif path.suffix == ".json":
        json.loads(path.read_text())
    elif path.suffix == ".toml":
        tomllib.loads(path.read_text())


def test_every_example_is_tested() -> None:
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(SCRIPTS)


@pytest.mark.parametrize(
    "script",
    [
        pytest.param(s, marks=[pytest.mark.slow] if took > SLOW_S else [])
        for s, (_, _, took) in SCRIPTS.items()
    ],
)
def test_the_example_runs_and_writes_its_files(script: str, tmp_path: Path) -> None:
    outputs, budget_s, _ = SCRIPTS[script]
    proc = run(script, tmp_path, budget_s)
    assert proc.returncode == 0, proc.stderr[-3000:]
    for name in outputs:
        check_written(tmp_path / name)
        assert name in proc.stdout or name.endswith(".db"), f"{script} should say it wrote {name}"
