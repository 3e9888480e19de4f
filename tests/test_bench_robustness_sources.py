"""bench/robustness_sources.py: each group perturbs only its own model errors (fast: no simulation)."""

from dataclasses import fields

import numpy as np

from bench.robustness_sources import GROUPS, group_perturbation
from wheeljump import botp, robot
from wheeljump import robustness as rb


def test_the_groups_cover_every_perturbation_once():
    names = [n for keep in GROUPS.values() for n in keep]
    assert sorted(names) == sorted(f.name for f in fields(rb.Perturbation))


def test_a_group_draws_the_nominal_robot_but_for_its_own_errors():
    spec = robot.RobotSpec()
    full = botp.Settings(ranges=rb.drive_ranges()).perturbation()
    masses = group_perturbation(full, GROUPS["masses"])
    assert masses.body_mass == full.body_mass and masses.knee_damping == (1.0, 1.0)
    plant, dist = rb.sample(spec, masses, np.random.default_rng(3))
    assert plant.body.mass != spec.body.mass  # its own error drawn
    assert plant.leg.thigh_length == spec.leg.thigh_length and plant.ground == spec.ground
    assert (
        plant.actuators == spec.actuators
        and dist == rb.sample(spec, rb.Perturbation().scaled(0.0), np.random.default_rng(3))[1]
    )
