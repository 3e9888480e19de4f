"""Simulation faults: found in the step they happen, the episode ended, reported with a reason.

Faults are forced through ``sim.jump``'s ``on_step`` hook (it runs after each
``mj_step``, before the fault check), in the stance and in the flight, and by a
robot spec the integrator cannot follow. The optimizer and the CLI turn them into
failed trials and exit code 3, never an exception.
"""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys

import mujoco
import pytest

from wheeljump import botp, metrics, model, plans, reach, sim
from wheeljump.botp._objective import evaluate
from wheeljump.mujoco_plant import MUJOCO_WARNINGS
from wheeljump.robot import RobotSpec

SPEC = RobotSpec()
HEIGHT = 0.3  # m
PLAN = plans.wjbd_plan(SPEC, HEIGHT)
MODEL = model.build(SPEC)  # cached: the very MjModel sim.jump steps
WHEEL_DOF = int(MODEL.jnt_dofadr[MODEL.joint("left_wheel").id])
PITCH_DOF = 4  # the free joint's angular velocity about y


def _nan_velocity(d):
    d.qvel[0] = math.nan


def _inf_position(d):
    d.qpos[2] = math.inf


def _fast_body(d):
    d.qvel[PITCH_DOF] = 1e4  # rad/s


def _fast_wheel(d):
    d.qvel[WHEEL_DOF] = 1e5  # rad/s, beyond even a free-spinning wheel


WHEEL_BODIES = [MODEL.body(f"{side}_wheel").id for side in model.SIDES]


def _sink(d):
    lowest = min(d.xpos[b, 2] for b in WHEEL_BODIES) - SPEC.wheel.radius  # m, above the floor
    d.qpos[2] -= lowest + 0.05  # the wheels 5 cm into the floor, on the ground or in flight
    mujoco.mj_kinematics(MODEL, d)


def _huge_force(d):
    # The next mj_step's acceleration is beyond MuJoCo's limit (mjMAXVAL, 1e10): it warns of a
    # bad acceleration and resets the data. (A NaN force did that up to MuJoCo 4.1; from 4.2
    # it propagates into the state instead, which is the non-finite-state fault above.)
    d.qfrc_applied[0] = 1e20  # N


FAULTS = {  # name: (injection, reason, steps after the injection until the fault shows)
    "nan-velocity": (_nan_velocity, "non-finite state", 0),
    "inf-position": (_inf_position, "non-finite state", 0),
    "exploding-velocity": (_fast_body, "exploding velocity (1e+04 > 500)", 0),
    "exploding-wheel": (_fast_wheel, "exploding wheel speed (1e+05 > 5000 rad/s)", 0),
    "runaway-penetration": (_sink, "runaway wheel penetration", 0),
    "bad-acceleration": (_huge_force, "bad acceleration (MuJoCo warning)", 1),
}


@pytest.fixture(scope="module")
def clean():
    tr = sim.jump(SPEC, PLAN)
    assert tr.diverged is None and "landed" in tr.events
    return tr


def _jump_with(inject, at_step: int):
    """The jump with ``inject(MjData)`` after physics step ``at_step`` (1-based)."""
    steps = 0

    def on_step(d):
        nonlocal steps
        steps += 1
        if steps == at_step:
            inject(d)

    return sim.jump(SPEC, PLAN, on_step=on_step), lambda: steps


@pytest.mark.parametrize("phase", ["stance", "flight"])
@pytest.mark.parametrize("fault", list(FAULTS))
def test_a_fault_ends_the_episode_in_its_step(fault, phase, clean):
    inject, reason, lag = FAULTS[fault]
    t = 0.5 if phase == "stance" else clean.events["liftoff"] + 0.05  # s
    at = round(t / SPEC.sim.timestep)
    tr, steps = _jump_with(inject, at)
    assert tr.diverged == reason
    assert steps() == at + lag  # no step simulated after the one that showed the fault
    assert len(tr.time) == at  # a bad-acceleration reset is not recorded as the robot's state
    assert tr.time[-1] == pytest.approx(clean.time[at - 1], abs=1e-9)
    m = metrics.jump_metrics(tr, HEIGHT)
    assert m.failure == reason and not m.landed
    if phase == "stance":
        assert m.wheel_clearance == 0.0 and m.flight_time == 0.0


@pytest.mark.parametrize("fault", ["nan-velocity", "bad-acceleration"])
def test_a_fault_in_the_first_steps_still_gives_metrics(fault):
    inject, reason, lag = FAULTS[fault]
    tr, steps = _jump_with(inject, 1)
    assert tr.diverged == reason and steps() == 1 + lag and len(tr.time) == 1
    m = metrics.jump_metrics(tr, HEIGHT)
    assert m.failure == reason and m.energy == 0.0 and not m.landed


def test_mujoco_warnings_go_to_the_fault_not_the_terminal(tmp_path, monkeypatch, capfd):
    monkeypatch.chdir(tmp_path)
    tr, _ = _jump_with(_huge_force, 300)
    assert tr.diverged == "bad acceleration (MuJoCo warning)"
    out, err = capfd.readouterr()
    assert "QACC" not in out + err
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    assert "QACC" in MUJOCO_WARNINGS[-1]


def test_a_spec_the_integrator_cannot_follow_diverges_and_is_reported():
    # 1 g wheels under the balance's torques: an acceleration no 1 ms step can follow (a 1 g
    # body no longer is one: the joints' gains follow its inertia, within the drive's period)
    feather = dataclasses.replace(SPEC, wheel=dataclasses.replace(SPEC.wheel, mass=1e-3, axle_mass=1e-3))
    tr = sim.jump(feather, plans.wjbd_plan(feather, 0.2))
    assert tr.diverged is not None and tr.diverged.startswith("exploding")
    assert len(tr.time) < 50  # caught within a few ms, not at the end of the horizon
    assert metrics.jump_metrics(tr, 0.2).failure == tr.diverged
    st = sim.stand(feather, 0.3, 2.5)
    assert st.diverged is not None and metrics.stand_metrics(st, 0.3, feather).fell


# ---------------------------------------------------------------- the optimizer
PARAMS = plans.BotpParams("sigmoid", 2.2, 0.2, 0.2, 0.2, {"steepness": 8.0}, 0.1)


def _diverging_jump(spec, plan, cfg=None, *args, on_step=None, **kwargs):
    """sim.jump with the state poisoned in the push-off or the flight (same signature)."""
    steps = 0

    def poison(d):
        nonlocal steps
        steps += 1
        if steps == 850:  # in the push-off or the flight
            d.qvel[0] = math.nan

    return _real_jump(spec, plan, cfg, *args, on_step=poison, **kwargs)


_real_jump = sim.jump


def test_evaluate_turns_a_divergence_into_an_infeasible_trial(monkeypatch):
    monkeypatch.setattr(sim, "jump", _diverging_jump)
    ev = evaluate(SPEC, HEIGHT, PARAMS)
    assert ev.metrics.failure == "non-finite state" and not ev.metrics.landed
    assert not ev.feasible and max(ev.constraints) > 0
    assert math.isfinite(ev.objective) and ev.objective > 0


@pytest.mark.parametrize(
    "exc", [RuntimeError("boom"), FloatingPointError("overflow"), ValueError("mjData is not finite")]
)
def test_evaluate_turns_an_exception_into_an_infeasible_trial(monkeypatch, exc):
    def raising(*args, **kwargs):
        raise exc

    monkeypatch.setattr(sim, "jump", raising)
    ev = evaluate(SPEC, HEIGHT, PARAMS)
    assert not ev.feasible and ev.metrics.failure == f"simulation error: {exc}"
    assert math.isfinite(ev.objective)


def test_a_study_of_diverging_trials_finishes_without_an_answer(monkeypatch, tmp_path):
    reach.reachable_max(SPEC)  # the robot's range, measured before its trials diverge
    monkeypatch.setattr(sim, "jump", _diverging_jump)
    res = botp.optimize(SPEC, HEIGHT, botp.Settings(trials=3, patience=0), f"sqlite:///{tmp_path / 's.db'}")
    assert res.n_trials == 3 and res.params is None and res.metrics is None
    assert [h["feasible"] for h in res.history] == [False] * 3


# ---------------------------------------------------------------- the CLI
def test_the_cli_reports_a_diverged_jump_in_one_line_and_exit_3(tmp_path):
    (tmp_path / "feather.toml").write_text("[wheel]\nmass = 0.001\naxle_mass = 0.001\n")  # 1 g wheels
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "wheeljump.cli",
            "jump",
            "--height",
            "0.2",
            "--robot",
            "feather.toml",
            "--json",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 3, res.stderr
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and "Traceback" not in res.stderr
    assert lines[0].startswith("error: the simulation diverged at t = ")
    assert "exploding" in lines[0]
    import json

    assert json.loads(res.stdout)["failure"].startswith("exploding")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["feather.toml"]  # no MUJOCO_LOG.TXT
