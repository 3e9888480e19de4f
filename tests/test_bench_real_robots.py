"""bench/real_robots.py: its robots and heights as the acceptance asks (fast: no simulation)."""

import numpy as np
import pytest

from bench.real_robots import LEAST_CLEARANCE, SHARES, heights_of, robots, where_it_fell
from wheeljump import reach, trajectory


def test_the_robot_of_another_build_is_the_one_asked():
    other = robots()["other build"]
    assert other.total_mass == pytest.approx(15.0, abs=1e-9)
    assert other.wheel.radius == 0.12 and other.leg.thigh_length == other.leg.calf_length == 0.30
    assert other.actuators.joint_speed_limit == 20.0
    assert robots()["tita"].total_mass == pytest.approx(27.69, abs=0.01)


def test_the_heights_are_shares_of_the_reachable_range():
    for spec in robots().values():
        top, heights = heights_of(spec)
        assert top == reach.reachable_max(spec) and heights == sorted(heights)
        for share, h in zip(SHARES, heights, strict=True):
            assert h == pytest.approx(
                LEAST_CLEARANCE + share * (top - LEAST_CLEARANCE), abs=5e-4 + 1e-9
            )  # rounded to mm
            reach.check_height(spec, h)  # a height the commands accept


def test_where_it_fell_names_the_phase_and_the_last_event():
    n = 5
    cols = {name: np.zeros((n, w)) if w > 1 else np.zeros(n) for name, (_, w) in trajectory.COLUMNS.items()}
    cols["time"] = np.linspace(1.0, 1.4, n)
    cols["phase"] = np.array([1, 1, 2, 2, 3])
    tr = trajectory.Trajectory(**cols)
    tr.events = {"push_start": 0.9, "liftoff": 1.1, "touchdown": 1.3}
    assert where_it_fell(tr) is None
    tr.fell = True
    assert where_it_fell(tr) == "fell in landing at t = 1.400 s, 0.100 s after touchdown"
