"""Push profiles alone: the speed cut, the release ramp within the slew limit, release_end,
the open-loop twin and the protocol every profile follows."""

import math

import pytest

from wheeljump import profiles
from wheeljump.errors import InputError
from wheeljump.kinematics import MIN_JERK_PEAK

DT = 0.001  # s, control step
LIM = 35.0  # N·m
RATE = 1500.0  # N·m/s, slew limit of the smooth profiles
AZ = 20.0  # m/s^2, the body's vertical acceleration in these pushes


def push(profile, v_cut_time: float = 0.3, holding: float = 10.0, az: float = AZ):
    """Drive ``profile`` as the controller does, the body speeding up at ``az`` (m/s^2):
    [(t, torque)] over ``v_cut_time`` s."""
    profile.reset(holding)
    out = []
    for k in range(int(round(v_cut_time / DT))):
        t = k * DT
        out.append((t, profile.torque(t, az * t, az if k else 0.0, 0.2, 0.3, DT)))
    return out


def smooth_profiles(speed: float = 1.01):
    return [
        profiles.Sigmoid(8.0, speed, LIM, 0.02, RATE),
        profiles.Spline((0.6, 0.9, 1.0, 1.0), 0.08, speed, LIM, 0.02, RATE),
    ]


@pytest.mark.parametrize(
    "make",
    [
        lambda: profiles.Spring(1036.34, 0.4, LIM),
        lambda: profiles.Velocity(1.01, LIM),
        *[(lambda p=p: p) for p in smooth_profiles()],
    ],
)
def test_every_profile_follows_the_protocol_and_stays_within_the_limit(make):
    prof = make()
    for name in ("reset", "torque", "cut_time", "release_end"):
        assert callable(getattr(prof, name))
    assert prof.name in profiles.ALL_PROFILES
    assert all(0.0 <= tau <= LIM for _, tau in push(prof))


def test_cut_fraction_predicts_the_crossing_within_the_step():
    assert profiles.cut_fraction(1.0, 10.0, 1.005, DT) == pytest.approx(0.5)
    assert profiles.cut_fraction(1.0, 10.0, 1.02, DT) is None  # not in this step
    assert profiles.cut_fraction(1.1, 0.0, 1.0, DT) == 0.0  # already past
    assert profiles.cut_fraction(0.9, -1.0, 1.0, DT) is None  # slowing down


def test_velocity_pushes_the_limit_until_the_predicted_cut_then_steps_to_zero():
    prof = profiles.Velocity(1.01, LIM)
    out = push(prof)
    t_cut = 1.01 / AZ  # s: where the body reaches the take-off speed
    assert prof.cut_time() == pytest.approx(t_cut, abs=1e-12)
    assert profiles.cut_time(prof) == prof.cut_time()
    assert prof.release_end() == prof.cut_time()  # a step to zero
    k = int(t_cut / DT)
    assert all(tau == LIM for t, tau in out[:k])
    f = t_cut / DT - k  # the cut step pushes for its fraction before the cut
    assert out[k][1] == pytest.approx(f * LIM, rel=1e-9)
    assert all(tau == 0.0 for _, tau in out[k + 1 :])


@pytest.mark.parametrize("index", [0, 1])
def test_smooth_release_ramps_stay_within_the_slew_limit_and_end_at_release_end(index):
    prof = smooth_profiles()[index]
    out = push(prof)
    t_cut, end = prof.cut_time(), prof.release_end()
    assert t_cut == pytest.approx(1.01 / AZ, abs=1e-12)
    tau_cut = prof._cut.tau_cut
    # the ramp lasts the release time, or longer so that its steepest slope is the limit
    assert end - t_cut == pytest.approx(max(0.02, MIN_JERK_PEAK * tau_cut / RATE), rel=1e-12)
    assert end - t_cut > 0.02  # here the slew limit sets it (35 N·m falls 1.5 N·m/ms at most)
    after = [tau for t, tau in out if t >= t_cut - DT]
    assert max(abs(b - a) for a, b in zip(after, after[1:], strict=False)) <= RATE * DT * (1 + 1e-9)
    assert all(tau == 0.0 for t, tau in out if t + 0.5 * DT >= end)
    assert all(tau > 0.0 for t, tau in out if t + 0.5 * DT < end)


def test_sigmoid_starts_at_the_holding_torque_and_spline_goes_through_its_knots():
    sig = profiles.Sigmoid(8.0, 10.0, LIM)  # never cut here
    sig.reset(12.0)
    assert sig.torque(-0.5 * DT, 0.0, 0.0, 0.2, 0.3, DT) == pytest.approx(12.0, rel=1e-12)
    assert sig.peak_rate() == LIM * 10.0 * 8.0 / 4.0
    spl = profiles.Spline((0.6, 0.9, 1.0, 0.95), 0.08, 10.0, LIM)
    spl.reset(12.0)
    for i, knot in enumerate((0.6, 0.9, 1.0, 0.95), start=1):
        t = 0.08 * i / 4 - 0.5 * DT  # the profile samples mid-step
        assert spl.torque(t, 0.0, 0.0, 0.2, 0.3, DT) == pytest.approx(knot * LIM, rel=1e-12)


def test_spring_is_the_virtual_spring_clipped_and_never_cut():
    spring = profiles.Spring(1000.0, 0.4, LIM)
    spring.reset(5.0)
    assert spring.torque(0.0, 0.0, 0.0, 0.3, 0.2, DT) == pytest.approx(0.5 * 1000.0 * 0.1 * 0.2)
    assert spring.torque(0.0, 0.0, 0.0, 0.0, 1.0, DT) == LIM
    assert spring.torque(0.0, 0.0, 0.0, 0.45, 0.2, DT) == 0.0  # past the rest length
    assert spring.cut_time() is None and spring.release_end() is None


def test_reset_forgets_the_last_cut():
    prof = smooth_profiles()[0]
    push(prof)
    assert prof.cut_time() is not None
    prof.reset(10.0)
    assert prof.cut_time() is None and prof.release_end() is None


def test_open_loop_twin_cuts_at_its_time_whatever_the_speed():
    closed = smooth_profiles()[0]
    push(closed)
    t_cut = closed.cut_time()
    twin = profiles.open_loop(closed, t_cut)
    assert twin is not closed and closed.cut_time() == t_cut  # a copy
    assert push(twin) == push(closed)  # the same body: the same push
    assert twin.cut_time() == pytest.approx(t_cut, abs=1e-12)
    push(twin, az=0.5 * AZ)  # a slower body: the closed loop would push on
    assert twin.cut_time() == pytest.approx(t_cut, abs=1e-12)
    with pytest.raises(InputError, match="no take-off cut"):
        profiles.open_loop(profiles.Spring(1000.0, 0.4, LIM), 0.05)
    with pytest.raises(InputError, match="finite time >= 0"):
        profiles.open_loop(closed, -1.0)
    with pytest.raises(InputError, match="finite time"):
        profiles.open_loop(closed, math.nan)


def test_profile_names_are_checked():
    assert profiles.check_name("spline") == "spline"
    with pytest.raises(InputError, match="valid profiles: sigmoid, spline"):
        profiles.check_name("bezier")


def test_the_release_duration_is_the_cut_ramps_own():
    from wheeljump.kinematics import MIN_JERK_PEAK

    sig = profiles.Sigmoid(8.0, 1.5, 100.0, release_time=0.02, max_rate=1500.0)
    assert profiles.release_duration(sig, 10.0) == pytest.approx(0.02)  # the shortest ramp
    assert profiles.release_duration(sig, 60.0) == pytest.approx(MIN_JERK_PEAK * 60.0 / 1500.0)
    assert profiles.release_duration(profiles.Velocity(1.5, 100.0), 60.0) == 0.0  # a step
    assert profiles.release_duration(profiles.Spring(1000.0, 0.4, 100.0), 60.0) == 0.0  # no cut


def test_the_cut_threshold_is_the_profiles_take_off_speed():
    assert profiles.cut_threshold(profiles.Sigmoid(8.0, 1.5, 100.0)) == 1.5
    assert profiles.cut_threshold(profiles.Velocity(2.1, 100.0)) == 2.1
    assert profiles.cut_threshold(profiles.Spring(1000.0, 0.4, 100.0)) is None  # no cut
