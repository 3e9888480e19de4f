"""The package's own facts: one version everywhere, the licence, the changelog."""

import importlib.metadata
import re
from pathlib import Path

import wheeljump

ROOT = Path(__file__).resolve().parent.parent


def test_the_version_is_written_once():
    assert re.fullmatch(r"\d+\.\d+\.\d+(\.dev\d+|rc\d+)?", wheeljump.__version__)
    assert importlib.metadata.version("wheeljump") == wheeljump.__version__  # read from __init__
    assert 'dynamic = ["version"]' in (ROOT / "pyproject.toml").read_text()


def test_cli_version():
    from click.testing import CliRunner

    from wheeljump import cli

    res = CliRunner().invoke(cli.cli, ["--version"])
    assert res.exit_code == 0 and wheeljump.__version__ in res.output


def test_licence_and_changelog():
    licence = (ROOT / "LICENSE").read_text()
    assert licence.startswith("MIT License") and "The wheeljump developers" in licence
    log = (ROOT / "CHANGELOG.md").read_text()
    assert "## [Unreleased]" in log
    released = re.findall(r"^## \[(\d+\.\d+\.\d+)\]", log, flags=re.M)
    assert released  # the newest release first, and not newer than the package

    def key(v: str) -> tuple[int, ...]:
        return tuple(int(x) for x in re.findall(r"\d+", v)[:3])

    assert key(released[0]) <= key(wheeljump.__version__)
    assert released == sorted(released, key=key, reverse=True)
