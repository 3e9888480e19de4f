"""The test session keeps the simulated results it caches (:mod:`wheeljump.disk_cache`) in a
directory of its own, shared with the commands it runs, so the suite reads nothing a user's
earlier runs stored."""

import os
import tempfile

from wheeljump.disk_cache import CACHE_DIR_ENV


def pytest_configure(config):
    os.environ[CACHE_DIR_ENV] = tempfile.mkdtemp(prefix="wheeljump-test-cache-")
