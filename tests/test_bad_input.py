"""Bad input through the CLI, typed as a user would, and through the Python API.

Every case must: exit with the documented code (2: usage and input errors, see
``wheeljump.errors``), print exactly one line on stderr that says what is wrong and
what is valid, print nothing on stdout, show no traceback, write nothing (no
``--out`` file, no study database, no temporary file), and fail before any
simulation: a guard (a ``sitecustomize`` on the children's path) makes
``wheeljump.sim.run`` end the process with exit code 99, so a command that would
simulate or optimize before validating fails here. The one exception is the episode
:mod:`wheeljump.reach` flies to measure the robot's reachable range: it validates a
height (a few episodes per robot, flown once here before the commands start and read from
the session's cache by them).

The commands run as real processes, all launched at once on a thread pool when the
module's fixture first runs (only the selected cases); each test reads its own result.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path

import pytest

from wheeljump import botp, plans, profiles, reach, robot
from wheeljump.errors import EXIT_INPUT, InputError

CLI = [sys.executable, "-m", "wheeljump.cli"]
SLOW = 60.0  # s: a backstop; the guard below catches any simulation at once
SIMULATED = 99  # exit code of a child that reached wheeljump.sim.run

GUARD = f"""
import importlib.abc, importlib.util, os, sys


class _NoSimulation(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name != "wheeljump.sim":
            return None
        sys.meta_path.remove(self)
        spec = importlib.util.find_spec(name)
        load = spec.loader.exec_module

        def exec_module(module):
            load(module)
            real_run = module.run

            def run(*args, **kwargs):
                frame = sys._getframe(1)
                while frame is not None:  # the reachable range's one episode validates a height
                    if frame.f_globals.get("__name__") == "wheeljump.reach":
                        return real_run(*args, **kwargs)
                    frame = frame.f_back
                sys.stderr.write("GUARD: a simulation started before the input was refused\\n")
                sys.stderr.flush()
                os._exit({SIMULATED})

            module.run = run

        spec.loader.exec_module = exec_module
        return spec


sys.meta_path.insert(0, _NoSimulation())
"""


@dataclass(frozen=True)
class Case:
    """One bad command line: ``{d}`` in an argument is the fixture directory."""

    id: str
    args: tuple[str, ...]
    expect: tuple[str, ...]  # substrings of the stderr line (case-insensitive)
    absent: tuple[str, ...] = ()  # files (in {d}) the command must not create
    code: int = EXIT_INPUT


def c(id: str, args: str, *expect: str, absent: tuple[str, ...] = ()) -> Case:
    return Case(id, tuple(args.split()), expect, absent)


OPT = "optimize --height 0.3 --storage sqlite:///{d}/{id}.db --out {d}/{id}.json"
OPT_ABSENT = ("{id}.db", "{id}.json")
BOTP = "jump --height 0.3 --method botp"

CASES = [
    # ---- heights and durations
    c(
        "jump-height-abc",
        "jump --height abc",
        "--height",
        "'abc' is not a valid float",
        "desired wheel clearance",
    ),
    c("jump-height-negative", "jump --height -1", "height", "[0.05, ", "got -1.0"),
    c("jump-height-zero", "jump --height 0", "height", "[0.05, ", "got 0.0"),
    c("jump-height-nan", "jump --height nan", "height", "[0.05, ", "got nan"),
    c("jump-height-inf", "jump --height inf", "height", "[0.05, ", "got inf"),
    c("jump-height-beyond-reach", "jump --height 2.0", "height", "reachable range", "got 2.0"),
    c("jump-no-height-cannot-jump", "jump --robot {d}/weak-knees.toml", "cannot jump", "knee_torque_limit"),
    # ---- rolling jumps and scenes
    c("jump-speed-nan", "jump --height 0.3 --speed nan", "--speed", "[-3, 3] m/s", "got nan"),
    c("jump-speed-too-fast", "jump --height 0.3 --speed 9", "--speed", "[-3, 3] m/s"),
    c("jump-step-malformed", "jump --speed 1 --step abc", "--step", "S@D", "got 'abc'"),
    c("jump-step-negative-distance", "jump --speed 1 --step 0.15@-1", "--step", "must be > 0 m"),
    c("jump-step-zero-height", "jump --speed 1 --step 0@1", "--step", "must be > 0 m"),
    c("jump-step-too-tall", "jump --speed 1 --step 1.2@2", "step 1.2@2", "at most"),
    c("jump-step-standing-still", "jump --step 0.15@1.0", "--speed 0 m/s", "at least 0.2 m/s"),
    c("jump-step-too-close", "jump --speed 1.5 --step 0.15@0.5", "too close", "farther or roll slower"),
    c("jump-step-with-height", "jump --height 0.3 --speed 1 --step 0.15@1", "--height", "leave it out"),
    c("jump-obstacle-no-depth", "jump --speed 1 --obstacle 0.1@1", "--obstacle", "S@D:W"),
    c("jump-obstacle-behind", "jump --speed 1 --obstacle 0.1@-0.5:0.1", "--obstacle", "must be > 0 m"),
    c("jump-obstacle-under-robot", "jump --speed 1 --obstacle 0.1@0.05:0.1", "obstacle 0.1@0.05", "ahead"),
    c("jump-obstacle-beyond-step", "jump --speed 1 --step 0.1@1 --obstacle 0.1@2:0.1", "beyond", "step"),
    c("jump-two-features", "jump --speed 1 --step 0.2@1.2 --obstacle 0.05@0.8:0.05", "one jump", "roll into"),
    c("jump-margin-negative", "jump --speed 1 --step 0.15@1 --margin -0.1", "--margin", "[0, 0.2] m"),
    c(
        "jump-robust-takeoff-negative",
        "jump --speed 1 --step 0.15@1 --robust-takeoff -1",
        "--robust-takeoff",
        "[0, 100]",
    ),
    c(
        "jump-robust-takeoff-flat",
        "jump --speed 1 --height 0.3 --robust-takeoff 3",
        "--robust-takeoff",
        "--step",
    ),
    c("jump-perturb-alone", "jump --speed 1 --step 0.15@1 --perturb 0.3", "--perturb", "--robust-takeoff K"),
    c(
        "jump-perturb-range",
        "jump --speed 1 --step 0.15@1 --robust-takeoff 2 --perturb 2",
        "--perturb",
        "[0, 1]",
    ),
    c("stand-speed-too-fast", "stand --speed 5", "--speed", "[-3, 3] m/s", "got 5.0"),
    c("jump-stiffness-zero", "jump --height 0.3 --stiffness 0", "--stiffness", "(0, 1e+06]"),
    c("jump-stiffness-nan", "jump --height 0.3 --stiffness nan", "--stiffness", "finite"),
    c("jump-method-mistyped", "jump --height 0.3 --method wjdb", "--method", "'wjbd', 'velocity', 'botp'"),
    c("jump-plan-without-botp", "jump --height 0.3 --plan {d}/plan-height.json", "--plan", "--method botp"),
    c(
        "jump-save-under-a-file",
        "jump --height 0.3 --save-trajectory {d}/afile/tr.csv",
        "--save-trajectory",
        "not a directory",
    ),
    c("stand-duration-zero", "stand --height 0.3 --duration 0", "--duration", "(1.6, 600]"),
    c("stand-duration-negative", "stand --height 0.3 --duration -1", "--duration", "(1.6, 600]"),
    c("stand-duration-nan", "stand --height 0.3 --duration nan", "--duration", "(1.6, 600]"),
    c("stand-height-too-long", "stand --height 0.5", "--height", "[0.100, 0.436]", "got 0.5"),
    c("stand-height-too-short", "stand --height 0.05", "--height", "[0.100, 0.436]"),
    c("stand-height-nan", "stand --height nan", "--height", "[0.100, 0.436]"),
    c("stand-push-inf", "stand --height 0.3 --push inf", "--push", "[-20, 20]"),
    # ---- robot TOML
    c("robot-missing-file", "robot show --robot {d}/nope.toml", "robot file not found"),
    c("robot-is-a-directory", "robot show --robot {d}", "cannot read robot file", "directory"),
    c("robot-syntax-error", "robot show --robot {d}/syntax.toml", "not valid TOML", "line 1"),
    c("robot-not-text", "robot show --robot {d}/binary.toml", "not valid TOML", "UTF-8"),
    c(
        "robot-unknown-key",
        "robot show --robot {d}/unknown-key.toml",
        "unknown key [body] mas",
        "valid keys: mass, size",
    ),
    c(
        "robot-unknown-section",
        "robot show --robot {d}/unknown-section.toml",
        "unknown section [wheels]",
        "valid sections: body, leg, wheel",
    ),
    c(
        "robot-wrong-type",
        "robot show --robot {d}/wrong-type.toml",
        "[body] mass",
        "must be a number",
        "'heavy'",
    ),
    c("robot-bool-mass", "robot show --robot {d}/bool-mass.toml", "[body] mass", "must be a number", "True"),
    c("robot-zero-mass", "robot show --robot {d}/zero-mass.toml", "[body] mass", "> 0"),
    c("robot-negative-mass", "robot show --robot {d}/negative-mass.toml", "[wheel] mass", "> 0"),
    c("robot-nan-mass", "robot show --robot {d}/nan-mass.toml", "[body] mass", "NaN"),
    c("robot-zero-length", "robot show --robot {d}/zero-length.toml", "[leg] thigh_length", "> 0"),
    c("robot-negative-length", "robot show --robot {d}/negative-length.toml", "[leg] calf_length", "> 0"),
    c("robot-bad-size", "robot show --robot {d}/bad-size.toml", "[body] size", "[x, y, z]"),
    c(
        "robot-leg-cannot-reach",
        "robot show --robot {d}/short-leg.toml",
        "thigh_length + calf_length",
        "at least 0.05 m",
        "reach the ground",
    ),
    c("robot-leg-shorter-than-tuck", "robot show --robot {d}/tiny-leg.toml", "[leg] min_length", "(0, 0.1)"),
    c("robot-wheel-too-big", "robot show --robot {d}/big-wheel.toml", "[leg] min_length", "[wheel] radius"),
    c(
        "robot-massless-thigh",
        "robot show --robot {d}/massless-thigh.toml",
        "[leg] thigh_mass + knee_motor_mass",
        "> 0 kg",
    ),
    c(
        "robot-mujoco-refuses",
        "jump --height 0.3 --robot {d}/tiny-body.toml",
        "robot spec cannot be simulated",
        "mass and inertia",
        "'base'",
    ),
    c("robot-negative-gravity", "robot show --robot {d}/negative-gravity.toml", "[robot] gravity", "> 0"),
    c(
        "robot-weak-knees-jump",
        "jump --height 0.3 --robot {d}/weak-knees.toml",
        "cannot jump",
        "knee_torque_limit",
    ),
    c("robot-bad-for-jump", "jump --height 0.3 --robot {d}/zero-mass.toml", "[body] mass"),
    c("robot-bad-for-optimize", OPT + " --robot {d}/syntax.toml", "not valid TOML", absent=OPT_ABSENT),
    c("robot-export-under-a-file", "robot export --mjcf {d}/afile/robot.xml", "--mjcf", "not a directory"),
    # ---- profiles
    c(
        "profile-mistyped",
        OPT + " --profile sigmod",
        "unknown profile 'sigmod'",
        "valid profiles: sigmoid, spline",
        absent=OPT_ABSENT,
    ),
    c("profile-empty", OPT + " --profile=", "unknown profile ''", "sigmoid, spline", absent=OPT_ABSENT),
    # ---- plans
    c("plan-none", BOTP, "--method botp needs --plan", "--study"),
    c("plan-missing-file", BOTP + " --plan {d}/nope.json", "plan file not found"),
    c("plan-is-a-directory", BOTP + " --plan {d}", "cannot read plan file", "directory"),
    c(
        "plan-other-robot",
        BOTP + " --plan {d}/plan-other-robot.json",
        "made for robot",
        "not this robot",
        "--robot",
    ),
    c("plan-truncated", BOTP + " --plan {d}/plan-truncated.json", "not valid JSON"),
    c("plan-not-json", BOTP + " --plan {d}/plan-not-json.json", "not valid JSON"),
    c("plan-not-text", BOTP + " --plan {d}/binary.toml", "not valid JSON"),
    c("plan-json-list", BOTP + " --plan {d}/plan-list.json", "not a wheeljump plan", "'wheeljump-plan'"),
    c("plan-missing-fields", BOTP + " --plan {d}/plan-missing-fields.json", "missing", "params"),
    c("plan-shape-not-a-table", BOTP + " --plan {d}/plan-bad-shape.json", "shape", "a table"),
    c("plan-shape-missing-key", BOTP + " --plan {d}/plan-no-steepness.json", "steepness"),
    c("plan-nan-speed", BOTP + " --plan {d}/plan-nan-speed.json", "takeoff_speed", "got nan"),
    c("plan-squat-out-of-range", BOTP + " --plan {d}/plan-long-squat.json", "squat_length", "[0.1, 0.4356]"),
    c(
        "plan-unknown-profile",
        BOTP + " --plan {d}/plan-unknown-profile.json",
        "unknown profile 'bezier'",
        "sigmoid, spline",
    ),
    c("plan-other-height", BOTP + " --plan {d}/plan-height.json", "for height 0.4 m", "--height 0.4"),
    # ---- studies and storage
    c(
        "study-unknown",
        BOTP + " --study NOPE --storage sqlite:///{d}/studies.db",
        "no study 'NOPE'",
        "studies: other",
    ),
    c(
        "study-storage-missing",
        BOTP + " --study NOPE --storage sqlite:///{d}/missing.db",
        "storage file not found",
        absent=("missing.db",),
    ),
    c("resume-unknown-study", OPT + " --resume --study NOPE", "storage file not found", absent=OPT_ABSENT),
    c(
        "resume-unknown-study-existing-db",
        "optimize --height 0.3 --resume --study NOPE --storage sqlite:///{d}/studies.db",
        "no study 'NOPE' to resume",
        "studies: other",
    ),
    c(
        "storage-not-a-url",
        "optimize --height 0.3 --storage notaurl",
        "--storage",
        "sqlite:///studies.db",
        absent=("notaurl",),
    ),
    c(
        "storage-no-such-directory",
        "optimize --height 0.3 --storage sqlite:////nonexistent_dir/x.db",
        "cannot open storage",
        "/nonexistent_dir",
    ),
    c(
        "storage-in-memory",
        "optimize --height 0.3 --storage sqlite:///:memory:",
        "in-memory",
        "sqlite:///FILE.db",
    ),
    c(
        "storage-not-a-database",
        "optimize --height 0.3 --storage sqlite:///{d}/syntax.toml",
        "cannot open storage",
        "not a database",
    ),
    c(
        "storage-unknown-dialect",
        "optimize --height 0.3 --storage nosuchdb://host/db",
        "cannot open storage",
        "SQLAlchemy URL",
    ),
    # ---- optimize numbers
    c("trials-zero", OPT + " --trials 0", "--trials", "[1, 100000]", "got 0", absent=OPT_ABSENT),
    c("trials-negative", OPT + " --trials -5", "--trials", "[1, 100000]", absent=OPT_ABSENT),
    c("trials-not-integer", OPT + " --trials 1.5", "--trials", "not a valid integer", absent=OPT_ABSENT),
    c("workers-zero", OPT + " --workers 0", "--workers", "[1, 64]", absent=OPT_ABSENT),
    c("seed-negative", OPT + " --seed -1", "--seed", "non-negative", absent=OPT_ABSENT),
    c("patience-negative", OPT + " --patience -1", "--patience", ">= 0", absent=OPT_ABSENT),
    c("optimize-height-nan", OPT + " --height nan", "height", "[0.05, ", absent=OPT_ABSENT),
    c(
        "optimize-out-under-a-file",
        "optimize --height 0.3 --storage sqlite:///{d}/opt2.db --out {d}/afile/plan.json",
        "--out",
        "not a directory",
        absent=("opt2.db",),
    ),
    # ---- library build
    c(
        "library-soft-landing-rolling",
        "library build --heights 0.2,0.3 --speeds 0:1:0.5 --landing soft "
        "--storage sqlite:///{d}/{id}.db --out {d}/{id}.json",
        "--landing soft",
        "--speeds",
        "step's top",
        absent=OPT_ABSENT,
    ),
    # ---- plot and render
    c(
        "plot-missing-file",
        "plot trajectory {d}/nope.csv --out {d}/fig.png",
        "trajectory file not found",
        absent=("fig.png",),
    ),
    c(
        "plot-not-a-trajectory",
        "plot trajectory {d}/syntax.toml --out {d}/fig.png",
        "not a wheeljump trajectory",
        "--save-trajectory",
        absent=("fig.png",),
    ),
    c(
        "plot-not-a-trajectory-csv",
        "plot trajectory {d}/other.csv --out {d}/fig.png",
        "not a wheeljump trajectory",
        absent=("fig.png",),
    ),
    c(
        "plot-not-an-npz",
        "plot trajectory {d}/fake.npz --out {d}/fig.png",
        "not a wheeljump trajectory",
        absent=("fig.png",),
    ),
    c(
        "plot-empty-trajectory",
        "plot trajectory {d}/header-only.csv --out {d}/fig.png",
        "not a wheeljump trajectory",
        absent=("fig.png",),
    ),
    c(
        "plot-out-not-png",
        "plot trajectory {d}/nope.csv --out {d}/fig.svg",
        "--out",
        ".png",
        absent=("fig.svg",),
    ),
    c("render-avi", "render --height 0.3 --out {d}/x.avi", "--out", ".mp4, .gif, .png", absent=("x.avi",)),
    c(
        "render-bad-size",
        "render --height 0.3 --out {d}/x.png --size 640by480",
        "--size",
        "WIDTHxHEIGHT",
        absent=("x.png",),
    ),
    c("render-out-under-a-file", "render --height 0.3 --out {d}/afile/x.png", "--out", "not a directory"),
    # ---- click's own usage errors
    c("command-mistyped", "jup --height 0.3", "no such command 'jup'", "jump", "wheeljump --help"),
    c("option-mistyped", "jump --heigth 0.3", "no such option '--heigth'", "--height"),
    c("extra-argument", "jump --height 0.3 0.4", "unexpected extra argument (0.4)", "jump --help"),
    c("option-without-value", "jump --height", "'--height' requires an argument", "jump --help"),
    c("subcommand-mistyped", "plot trajectroy x.csv", "no such command 'trajectroy'", "'trajectory'"),
    # ---- render's rolling jumps, steps and obstacles (as jump's) and its playback rate
    c(
        "render-step-malformed",
        "render --speed 1 --step abc --out {d}/x.png",
        "--step",
        "S@D",
        "got 'abc'",
        absent=("x.png",),
    ),
    c(
        "render-no-height-cannot-jump",
        "render --robot {d}/weak-knees.toml --out {d}/x.png",
        "cannot jump",
        "knee_torque_limit",
        absent=("x.png",),
    ),
    c(
        "render-step-with-height",
        "render --height 0.3 --speed 1 --step 0.15@1 --out {d}/x.png",
        "--height",
        "leave it out",
    ),
    c("render-speed-too-fast", "render --height 0.3 --speed 9 --out {d}/x.mp4", "--speed", "[-3, 3] m/s"),
    c("render-step-standing-still", "render --step 0.15@1.0 --out {d}/x.gif", "--speed 0 m/s"),
    c("render-step-too-tall", "render --speed 1 --step 1.2@2 --out {d}/x.png", "step 1.2@2", "at most"),
    c(
        "render-step-too-close",
        "render --speed 1.5 --step 0.15@0.5 --out {d}/x.png",
        "too close",
        "farther or roll slower",
    ),
    c("render-obstacle-no-depth", "render --speed 1 --obstacle 0.1@1 --out {d}/x.png", "--obstacle", "S@D:W"),
    c(
        "render-margin-negative",
        "render --speed 1 --step 0.15@1 --margin -0.1 --out {d}/x.png",
        "--margin",
        "[0, 0.2] m",
    ),
    c(
        "render-playback-zero",
        "render --height 0.3 --playback 0 --out {d}/x.gif",
        "playback",
        "[0.01, 100]",
        absent=("x.gif",),
    ),
]


def _write_fixtures(d: Path) -> None:
    spec = robot.RobotSpec()
    tomls = {
        "syntax.toml": "[body\nmass = 5.0\n",
        "unknown-key.toml": "[body]\nmas = 5.0\n",
        "unknown-section.toml": "[wheels]\nradius = 0.05\n",
        "wrong-type.toml": '[body]\nmass = "heavy"\n',
        "bool-mass.toml": "[body]\nmass = true\n",
        "zero-mass.toml": "[body]\nmass = 0.0\n",
        "negative-mass.toml": "[wheel]\nmass = -1.0\n",
        "nan-mass.toml": "[body]\nmass = nan\n",
        "zero-length.toml": "[leg]\nthigh_length = 0.0\n",
        "negative-length.toml": "[leg]\ncalf_length = -0.22\n",
        "bad-size.toml": "[body]\nsize = [0.1, 0.2]\n",
        "short-leg.toml": "[leg]\nthigh_length = 0.06\ncalf_length = 0.06\n",
        "tiny-leg.toml": "[leg]\nthigh_length = 0.05\ncalf_length = 0.05\n",
        "big-wheel.toml": "[wheel]\nradius = 0.3\n",
        "massless-thigh.toml": "[leg]\nthigh_mass = 0.0\nknee_motor_mass = 0.0\n",
        "tiny-body.toml": "[body]\nsize = [1e-9, 1e-9, 1e-9]\n",
        "negative-gravity.toml": "[robot]\ngravity = -9.81\n",
        "weak-knees.toml": "[actuators]\nknee_torque_limit = 1.0\n",
    }
    for name, text in tomls.items():
        (d / name).write_text(text)
    (d / "binary.toml").write_bytes(b"\xff\xfe\x00\x81garbage\x00")
    (d / "afile").write_text("a regular file, not a directory\n")
    (d / "other.csv").write_text("a,b,c\n1,2,3\n4,5,6\n")
    (d / "fake.npz").write_bytes(b"PK\x03\x04 not really a zip")
    from wheeljump.trajectory import COLUMNS

    header = [
        k if n == 1 else f"{k}_{s}"
        for k, (_, n) in COLUMNS.items()
        for s in (("left", "right") if n == 2 else ("",))
    ]
    (d / "header-only.csv").write_text(",".join(header) + "\n")

    params = plans.BotpParams("sigmoid", 2.0, 0.2, 0.2, 0.2, {"steepness": 8.0}, 0.08)
    other = replace(spec, body=replace(spec.body, mass=6.0))
    plans.save_plan(d / "plan-other-robot.json", other, 0.3, params)
    plans.save_plan(d / "plan-height.json", spec, 0.4, params)
    good = (d / "plan-height.json").read_text()
    (d / "plan-truncated.json").write_text(good[: len(good) // 2])
    (d / "plan-not-json.json").write_text("this is not JSON\n")
    (d / "plan-list.json").write_text("[1, 2, 3]\n")
    doc = json.loads(good)
    doc["desired_height"] = 0.3

    def variant(name: str, **changes) -> None:
        q = json.loads(json.dumps(doc))
        q["params"].update(changes)
        (d / name).write_text(json.dumps(q))

    (d / "plan-missing-fields.json").write_text(json.dumps({k: v for k, v in doc.items() if k != "params"}))
    variant("plan-bad-shape.json", shape=5)
    variant("plan-no-steepness.json", shape={})
    variant("plan-nan-speed.json", takeoff_speed=float("nan"))
    variant("plan-long-squat.json", squat_length=0.5)
    variant("plan-unknown-profile.json", profile="bezier")

    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    optuna.create_study(study_name="other", storage=f"sqlite:///{d / 'studies.db'}")


def _run(case: Case, d: Path, guard: Path) -> tuple[subprocess.CompletedProcess, float]:
    args = [a.replace("{d}", str(d)).replace("{id}", case.id) for a in case.args]
    t0 = time.perf_counter()
    path = os.pathsep.join(p for p in (str(guard), os.environ.get("PYTHONPATH")) if p)
    env = {**os.environ, "COLUMNS": "200", "PYTHONPATH": path}
    res = subprocess.run(CLI + args, cwd=d, env=env, capture_output=True, text=True, timeout=300)
    return res, time.perf_counter() - t0


@pytest.fixture(scope="module")
def fixture_dir(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("bad-input")
    _write_fixtures(d)
    return d


@pytest.fixture(scope="module")
def results(request, fixture_dir, tmp_path_factory):
    """The selected cases, started at once; {case id: Future of (CompletedProcess, s)}."""
    guard = tmp_path_factory.mktemp("guard")
    (guard / "sitecustomize.py").write_text(GUARD)
    selected = {
        item.callspec.params["case"].id
        for item in request.session.items
        if hasattr(item, "callspec") and "case" in item.callspec.params
    }
    reach.reachable_max(robot.RobotSpec())  # the default robot's range, cached for the commands
    before = set(os.listdir(fixture_dir))
    with ThreadPoolExecutor(max_workers=2 * (os.cpu_count() or 2)) as pool:
        futures: dict[str, Future] = {
            k.id: pool.submit(_run, k, fixture_dir, guard) for k in CASES if k.id in selected
        }
        yield futures
    # SQLite's own -wal/-shm beside a database the fixture made are not the commands' output
    stray = {
        n
        for n in set(os.listdir(fixture_dir)) - before
        if not (n.endswith(("-wal", "-shm")) and n[:-4] in before)
    }
    assert not stray, f"bad commands left files behind: {sorted(stray)}"


def test_case_ids_are_unique():
    assert len({k.id for k in CASES}) == len(CASES)


@pytest.mark.parametrize("case", CASES, ids=[k.id for k in CASES])
def test_bad_input_is_one_line_and_writes_nothing(case: Case, results, fixture_dir):
    res, seconds = results[case.id].result()
    lines = res.stderr.splitlines()
    shown = f"exit {res.returncode}, {seconds:.1f} s, stderr:\n{res.stderr}\nstdout:\n{res.stdout}"
    assert "Traceback" not in res.stderr + res.stdout, shown
    assert res.returncode != SIMULATED, f"simulated before refusing the input; {shown}"
    assert res.returncode == case.code, shown
    assert len(lines) == 1 and lines[0].startswith("error: "), shown
    assert res.stdout == "", shown
    for s in case.expect:
        assert s.lower() in lines[0].lower(), f"{s!r} not in the message; {shown}"
    for name in case.absent:
        name = name.replace("{id}", case.id)
        assert not (fixture_dir / name).exists(), f"{name} was written; {shown}"
    assert seconds < SLOW, f"took {seconds:.1f} s: validate before simulating; {shown}"


@pytest.mark.parametrize(("args", "command"), [((), "jump"), (("plot",), "trajectory")])
def test_a_bare_command_prints_its_help(args, command):
    res = subprocess.run(CLI + list(args), capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    assert "Commands:" in res.stdout and command in res.stdout and res.stderr == ""


# ---------------------------------------------------------------- the Python API
SPEC = robot.RobotSpec()


@pytest.mark.parametrize("height", [float("nan"), float("inf"), -1.0, 0.0, 2.0, "0.3", None])
def test_check_height_refuses(height):
    with pytest.raises(InputError, match=r"height must be a clearance in \[0\.05, "):
        reach.check_height(SPEC, height)


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ({"body": {"mass": -1.0}}, r"\[body\] mass must be > 0"),
        ({"body": {"mass": "5"}}, r"\[body\] mass must be a number"),
        ({"leg": {"thigh_length": 0.0}}, r"\[leg\] thigh_length must be > 0"),
        ({"leg": {"calf_lenght": 0.2}}, r"unknown key \[leg\] calf_lenght; valid keys: thigh_length"),
        ({"legs": {}}, r"unknown section \[legs\]; valid sections"),
        ({"leg": {"thigh_length": 0.06, "calf_length": 0.06}}, r"reach the ground"),
        ({"body": {"size": [0.1, 0.1, "z"]}}, r"\[body\] size must be a number"),
        ({"body": {"size": [0.1, 0.1, 0.0]}}, r"\[body\] size must be > 0"),
        ([1, 2], r"robot spec must be a table"),
    ],
)
def test_robot_from_dict_refuses(data, match):
    with pytest.raises(InputError, match=match):
        robot.from_dict(data)


@pytest.mark.parametrize(
    ("settings", "match"),
    [
        (botp.Settings(trials=0), r"--trials must be an integer in \[1, 100000\], got 0"),
        (botp.Settings(trials=True), r"--trials must be an integer"),
        (botp.Settings(seed=-1), r"--seed must be a non-negative integer"),
        (botp.Settings(profile="sigmod"), r"unknown profile 'sigmod'; valid profiles: sigmoid"),
        (botp.Settings(patience=-2), r"--patience must be >= 0"),
        (botp.Settings(tolerance=float("nan")), r"tolerance must be"),
        (botp.Settings(energy_weight=-1.0), r"energy_weight must be"),
    ],
)
def test_botp_settings_refuse(settings, match):
    with pytest.raises(InputError, match=match):
        settings.check()


def test_profile_and_plan_api_refuse(tmp_path):
    with pytest.raises(InputError, match=r"unknown profile 'Sigmoid'; valid profiles"):
        profiles.check_name("Sigmoid")
    with pytest.raises(InputError, match="plan file not found"):
        plans.load_plan(tmp_path / "nope.json", SPEC)
    bad = plans.BotpParams("sigmoid", float("inf"), 0.2, 0.2, 0.2, {"steepness": 8.0})
    with pytest.raises(InputError, match=r"takeoff_speed must be"):
        plans.check_params(SPEC, bad)
    with pytest.raises(InputError, match=r"no study|storage file not found"):
        botp.load_study_plan(SPEC, f"sqlite:///{tmp_path / 'none.db'}", "x")
    assert not (tmp_path / "none.db").exists()
    with pytest.raises(InputError, match="--workers must be an integer in"):
        botp.prepare(SPEC, 0.3, botp.Settings(), f"sqlite:///{tmp_path / 'w.db'}", None, False, workers=0)
    assert not (tmp_path / "w.db").exists()
