"""The documentation says what the repository holds and measures.

- Every file under docs/ and bench/results/ is listed in docs/MANIFEST.toml with the command
  that makes it, and every file listed is there.
- BENCHMARKS.md is what bench/summary.py makes from the JSON now.
- Every figure marked in README.md and docs/known-limits.md equals the JSON it comes from. A
  figure is marked by an HTML comment right after it, ``-0.013<!-- fig FILE KEY FORMAT --> %``:
  FILE is the JSON (from the repository root), KEY the path to the value inside it (``/``
  between keys; a list is indexed by position, ``heights/1``, or by a field,
  ``rows/[robot=upkie]``), FORMAT a Python format spec (``%`` = per cent, ``+.3%`` gives
  ``-0.013``).
- The README's Python block runs as it stands.
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any

import pytest

from bench import summary

ROOT = Path(__file__).resolve().parents[1]
MANIFEST = ROOT / "docs" / "MANIFEST.toml"
CHECKED = ("README.md", "docs/known-limits.md")  # the files whose marked figures are checked
MARK = re.compile(r"<!--\s*fig\b(?P<body>.*?)-->", re.S)
MARKED = re.compile(
    r"(?P<figure>[-+]?\d[\d,]*(?:\.\d+)?)<!--\s*fig\s+(?P<file>\S+)\s+(?P<key>\S+)\s+(?P<format>\S+)\s*-->"
)


# ---------------------------------------------------------------- the marked figures
def _step(node: Any, segment: str) -> Any:
    """One step down a JSON path: a dict key, a list index, or ``[field=value]`` in a list."""
    if isinstance(node, list):
        selector = re.fullmatch(r"\[(\w+)=([^\]]+)\]", segment)
        if selector is None:
            return node[int(segment)]
        field, wanted = selector.groups()

        def same(value: Any) -> bool:
            if isinstance(value, int | float) and not isinstance(value, bool):
                return math.isclose(value, float(wanted), abs_tol=1e-9)
            return str(value) == wanted

        found = [item for item in node if isinstance(item, dict) and same(item.get(field))]
        if len(found) != 1:
            raise KeyError(f"{len(found)} items with {field} = {wanted}")
        return found[0]
    return node[segment]


def value_at(data: Any, key: str) -> Any:
    """The value at ``key`` (segments joined by ``/``) in the JSON ``data``."""
    for segment in key.split("/"):
        data = _step(data, segment)
    return data


def stale_figures(path: Path, root: Path = ROOT) -> tuple[int, list[str]]:
    """(how many figures ``path`` marks, one message per marked figure that does not match
    its JSON or whose mark cannot be read)."""
    text = path.read_text(encoding="utf-8")
    problems: list[str] = []
    well_formed = {m.start("file") for m in MARKED.finditer(text)}
    for mark in MARK.finditer(text):
        if not any(mark.start() <= start < mark.end() for start in well_formed):
            line = text.count("\n", 0, mark.start()) + 1
            problems.append(f"{path.name}:{line}: a mark not right after a figure: {mark.group(0)!r}")
    cache: dict[str, Any] = {}
    count = 0
    for m in MARKED.finditer(text):
        count += 1
        line = text.count("\n", 0, m.start()) + 1
        where = f"{path.name}:{line}: {m['figure']} ({m['file']} {m['key']})"
        try:
            if m["file"] not in cache:
                cache[m["file"]] = json.loads((root / m["file"]).read_text(encoding="utf-8"))
            value = value_at(cache[m["file"]], m["key"])
            expected = format(value, m["format"]).removesuffix("%")
        except (OSError, ValueError, KeyError, IndexError, TypeError) as exc:
            problems.append(f"{where}: cannot read it: {exc}")
            continue
        if expected != m["figure"]:
            problems.append(f"{where}: the JSON says {expected}")
    return count, problems


@pytest.mark.parametrize("name", CHECKED)
def test_every_marked_figure_matches_its_json(name: str) -> None:
    count, problems = stale_figures(ROOT / name)
    assert not problems, "\n".join(problems)
    if name == "README.md":
        assert count >= 5, "the README's headline figures should be marked"


def test_an_edited_figure_is_caught(tmp_path: Path) -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    first = next(MARKED.finditer(text))
    figure = first["figure"]
    edited = figure[:-1] + ("1" if figure[-1] != "1" else "2")  # the last digit changed
    copy = tmp_path / "README.md"
    copy.write_text(text[: first.start()] + edited + text[first.end("figure") :], encoding="utf-8")
    count, problems = stale_figures(copy)
    assert count >= 1 and len(problems) == 1
    assert f"{edited} ({first['file']} {first['key']})" in problems[0]
    assert f"the JSON says {figure}" in problems[0]


def test_a_mark_away_from_its_figure_is_caught(tmp_path: Path) -> None:
    copy = tmp_path / "page.md"
    copy.write_text("took 12 s <!-- fig bench/results/botp_time.json wall_time_s .1f -->\n")
    assert len(stale_figures(copy)[1]) == 1


# ---------------------------------------------------------------- the manifest
def listed_files() -> dict[str, dict[str, Any]]:
    """Each path of docs/MANIFEST.toml -> its entry."""
    entries = tomllib.loads(MANIFEST.read_text(encoding="utf-8"))["file"]
    out: dict[str, dict[str, Any]] = {}
    for entry in entries:
        assert ("command" in entry) != ("by_hand" in entry), entry  # one way to make it
        for path in entry["paths"]:
            assert path not in out, f"{path} is listed twice"
            out[path] = entry
    return out


def present_files() -> set[str]:
    """The files under docs/ and bench/results/ (tracked or not, but not ignored by git)."""
    dirs = ["docs", "bench/results"]
    try:
        proc = subprocess.run(
            ["git", "ls-files", "--cached", "--others", "--exclude-standard", *dirs],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=True,
        )
        names = set(proc.stdout.split())
    except (OSError, subprocess.CalledProcessError):  # not a git checkout
        names = {p.relative_to(ROOT).as_posix() for d in dirs for p in (ROOT / d).rglob("*") if p.is_file()}
    return {n for n in names if (ROOT / n).is_file()} - {"docs/MANIFEST.toml"}


def test_every_file_under_docs_and_results_is_in_the_manifest() -> None:
    missing = sorted(present_files() - set(listed_files()))
    assert not missing, f"not in docs/MANIFEST.toml (add each with the command that makes it): {missing}"


def test_every_manifest_entry_exists() -> None:
    gone = sorted(p for p in listed_files() if not (ROOT / p).is_file())
    assert not gone, f"in docs/MANIFEST.toml but not in the repository: {gone}"


# ---------------------------------------------------------------- BENCHMARKS.md
def test_benchmarks_md_is_what_the_json_makes() -> None:
    made = summary.render(ROOT / "bench" / "results", ROOT / "bench" / "results" / "quick")
    assert (ROOT / "BENCHMARKS.md").read_text(encoding="utf-8") == made, (
        "BENCHMARKS.md is stale: run `python -m bench --summary`"
    )


# ---------------------------------------------------------------- the README's Python block
def readme_python() -> str:
    """The README's ```python block (there is one)."""
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(encoding="utf-8"), re.S)
    assert len(blocks) == 1, "the README should have one Python block"
    return blocks[0]


@pytest.mark.slow
def test_the_readme_python_block_runs(tmp_path: Path) -> None:
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [sys.executable, "-c", readme_python()],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    # It prints what the README says it prints (the accuracy bench's W-JBD jump at 0.3 m).
    wjbd = value_at(
        json.loads((ROOT / "bench/results/botp_acceptance.json").read_text()), "heights/[height=0.3]/wjbd"
    )
    assert (
        f"height error {100 * wjbd['height_error']:+.2f} %, knee energy {wjbd['energy']:.1f} J" in proc.stdout
    )
    for png in re.findall(r"[\"']([\w./-]+\.png)[\"']", readme_python()):
        assert (tmp_path / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png
