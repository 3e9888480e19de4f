"""Measured figures of wheeljump: ``python -m bench [--quick] [--only NAME]`` (see ``__main__``)."""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core per process, before numpy loads
