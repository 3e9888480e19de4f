"""The jump is a continuous function of the plan: a sweep of one BOTP plan's take-off speed.

With a re-contact after lift-off the clearance jumped by several per cent between
neighbouring plans (library plans at 0.4120 / 0.4125 / 0.4130 m cleared +5.9 / +9.3 /
+0.75 %); a clean take-off leaves the CoM ballistic from the first lift-off on.
"""

import numpy as np

from wheeljump import metrics, plans, robot, sim
from wheeljump.sequencer import JumpTiming

# A BOTP plan for 0.3 m (sigmoid; the library's optimum before the clean take-off, its take-off
# speed set to the one that clears 0.3 m)
PLAN = plans.BotpParams(
    profile="sigmoid",
    takeoff_speed=1.3224904889912357,  # m/s, at the cut
    squat_length=0.29074592699000545,
    tuck_length=0.21345483846143043,
    landing_length=0.29074592699000545,
    shape={"steepness": 17.142857142857142},
    tuck_time=0.19642415326085097,
)
STEPS = 41  # take-off speeds over +-2 %
SPAN = 0.02
MAX_STEP_RATIO = 3.0  # no clearance step larger than this times the median step
# The episode ends 0.3 s after lift-off, past the apex (~0.2 s): the clearance is all we need.
TIMING = JumpTiming(max_flight=0.3)


def test_clearance_rises_smoothly_with_the_takeoff_speed():
    spec = robot.RobotSpec()
    clearance, recontacts = [], []
    for f in np.linspace(1.0 - SPAN, 1.0 + SPAN, STEPS):
        p = plans.BotpParams(**{**PLAN.as_dict(), "takeoff_speed": PLAN.takeoff_speed * f})
        tr = sim.jump(spec, plans.botp_plan(spec, p), timing=TIMING)
        m = metrics.jump_metrics(tr, 0.3)
        clearance.append(m.wheel_clearance)
        recontacts.append(m.recontacts)
    steps = np.diff(clearance)
    assert recontacts == [0] * STEPS
    assert np.all(steps > 0.0), f"clearance not monotone: steps {steps}"
    ratio = steps.max() / np.median(steps)
    assert ratio <= MAX_STEP_RATIO, f"largest step {ratio:.2f} x the median: {steps / np.median(steps)}"
    assert 0.27 < clearance[0] < 0.3 < clearance[-1] < 0.33  # +-2 % of speed: about +-4 % of height
