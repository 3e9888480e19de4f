"""The disk cache: a result is read back only by the code that stored it, and a cache that
cannot be used is skipped."""

import math

import pytest

from wheeljump import disk_cache, reach, robot


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv(disk_cache.CACHE_DIR_ENV, str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_a_stored_result_is_read_back(cache_dir):
    disk_cache.store("reach", "abc", {"clearance": 0.5, "hop": None})
    assert disk_cache.load("reach", "abc") == {"clearance": 0.5, "hop": None}
    assert disk_cache.load("reach", "other") is None
    assert len(list((cache_dir / "reach").iterdir())) == 1


def test_another_codes_result_is_not_read(cache_dir, monkeypatch):
    disk_cache.store("reach", "abc", {"clearance": 0.5})
    monkeypatch.setattr(disk_cache, "code_digest", lambda: "0" * 20)
    assert disk_cache.load("reach", "abc") is None


def test_the_digest_follows_the_code():
    assert disk_cache.code_digest() == disk_cache.code_digest()
    assert len(disk_cache.code_digest()) == 20


def test_an_empty_directory_setting_switches_it_off(monkeypatch):
    monkeypatch.setenv(disk_cache.CACHE_DIR_ENV, "")
    assert disk_cache.directory() is None
    disk_cache.store("reach", "abc", {"clearance": 0.5})
    assert disk_cache.load("reach", "abc") is None


def test_a_cache_that_cannot_be_written_or_read_is_skipped(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv(disk_cache.CACHE_DIR_ENV, str(blocker))
    disk_cache.store("reach", "abc", {"clearance": 0.5})  # no error
    assert disk_cache.load("reach", "abc") is None


def test_a_truncated_entry_is_flown_again(cache_dir):
    disk_cache.store("reach", "abc", {"clearance": 0.5})
    (path,) = (cache_dir / "reach").iterdir()
    path.write_text('{"clear')
    assert disk_cache.load("reach", "abc") is None


def test_the_reach_reads_its_stored_top_and_keeps_an_unbounded_one(cache_dir, monkeypatch):
    spec = robot.RobotSpec()
    stored = reach.SimulatedTop(math.inf, None, "diverged in push at 0.80 s")
    disk_cache.store("reach", spec.hash(), stored._asdict())  # inf is kept as null
    monkeypatch.setattr(reach, "_SIMULATED", {})
    monkeypatch.setattr(reach, "_fly_top", lambda spec: pytest.fail("flown though stored"))
    assert reach.simulated_top(spec) == stored
