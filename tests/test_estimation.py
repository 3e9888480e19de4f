"""estimation: the leg load, the command timing and the in-flight apex estimate (no MuJoCo)."""

import math

import numpy as np
import pytest

from wheeljump.estimation import ApexEstimate, PushMomentum, WeightEstimate
from wheeljump.robot import RobotSpec

SPEC = RobotSpec()
G = SPEC.gravity
DT = SPEC.sim.timestep


def _flight(k: float, v_com0: float, rates: np.ndarray, noise: float = 0.0, seed: int = 0) -> ApexEstimate:
    """A ballistic flight whose body takes the share ``k`` of the leg's extension rates."""
    rng = np.random.default_rng(seed)
    est = ApexEstimate(SPEC)
    length = 0.30  # m
    est.add(0.0, 0.0, length, 0.0, on_ground=True)  # the last step on the ground
    for i, rate in enumerate(rates, start=1):
        t = i * DT
        vz = v_com0 - G * t + k * rate + noise * rng.standard_normal()
        length += rate * DT
        est.add(t, vz, length, rate, on_ground=False)
    return est


def test_the_fit_recovers_the_com_speed_and_the_body_share_from_the_motion():
    rates = np.linspace(2.8, 0.0, 40)  # m/s, a leg braking its extension
    est = _flight(0.32, 2.0, rates)
    c0, k = est.fit()
    assert k == pytest.approx(0.32, abs=1e-9)  # not the spec's slope: the robot's own motion
    assert c0 == pytest.approx(2.0, abs=1e-9)  # m/s, the CoM's speed plus g t
    noisy = _flight(0.32, 2.0, rates, noise=0.005)  # 5 mm/s white noise on the body speed
    c0, k = noisy.fit()
    assert k == pytest.approx(0.32, abs=0.01) and c0 == pytest.approx(2.0, abs=0.005)


def test_a_leg_at_rest_falls_back_on_the_spec_slope():
    est = _flight(0.3, 2.0, np.zeros(10))
    _, k = est.fit()
    assert k == pytest.approx(1.0 - est.spec_slope(0.30), abs=1e-9)


def test_the_wheel_apex_of_a_rigid_leg_is_the_ballistic_one():
    """Legs fixed: the wheels rise v^2 / 2 g above where the axle is, less the radius."""
    est = _flight(0.3, 2.5, np.zeros(20))
    t = 20 * DT
    v = 2.5 - G * t
    apex = est.wheel_apex(t, lambda times: np.full_like(times, 0.30))
    rise = v * v / (2 * G)
    assert apex == pytest.approx(est.axle_height - SPEC.wheel.radius + rise, abs=1e-4)  # 1 kHz grid


def test_a_deeper_tuck_lifts_the_wheels_by_the_measured_share_of_the_com_change():
    est = _flight(0.3, 2.5, np.linspace(1.0, 0.0, 30))
    t = 30 * DT
    shallow = est.wheel_apex(t, lambda times: np.full_like(times, 0.25))
    deep = est.wheel_apex(t, lambda times: np.full_like(times, 0.15))
    spec_change = float(est.com_height(0.25) - est.com_height(0.15))
    share = (1.0 - 0.3) / est.spec_slope(est._sums[5] / est._sums[0])
    assert deep - shallow == pytest.approx(share * spec_change, rel=1e-6)
    assert not math.isnan(deep) and deep > shallow


def test_no_airborne_step_no_estimate():
    est = ApexEstimate(SPEC)
    est.add(0.0, 1.0, 0.3, 1.0, on_ground=True)
    assert est.fit() is None and est.wheel_apex(0.0, lambda t: t) is None


def test_the_weight_is_the_mean_ground_force_of_a_stance_from_rest_to_rest():
    # A robot 15 % heavier than its spec squats 0.1 m (minimum jerk, 0.5 s) between rests:
    # the ground force is m (g + a), whose mean over the rests is the weight.
    mass = 1.15 * SPEC.total_mass  # kg
    est = WeightEstimate(SPEC)
    t = np.arange(0.0, 1.0, DT)
    u = np.clip((t - 0.2) / 0.5, 0.0, 1.0)
    acc = -0.1 * (60 * u - 180 * u**2 + 120 * u**3) / 0.5**2 * ((t >= 0.2) & (t <= 0.7))  # m/s^2
    for a in acc:
        force = mass * (G + a)
        est.add(force, DT)
    assert abs(acc).max() > 0.5  # a real squat, not a rest
    assert est.ratio() == pytest.approx(1.15, rel=1e-3)


def test_no_standing_measured_is_the_spec_weight():
    assert WeightEstimate(SPEC).ratio() == 1.0


def test_the_push_momentum_is_the_ground_impulse_over_the_mass():
    weight, mass = 80.0, 80.0 / G  # N, kg
    est = PushMomentum(weight, G)
    force = 3.0 * weight  # N on the ground: the CoM accelerates at 2 g
    for _ in range(100):
        predicted = est.step(force, DT, lead=0.003)
    assert est.acceleration == pytest.approx(2.0 * G)
    assert est.speed == pytest.approx(2.0 * G * 100 * DT)
    assert predicted == pytest.approx(2.0 * G * (99 * DT + 0.003))  # the last step's start, 3 ms on
    assert mass == pytest.approx(est.mass)
