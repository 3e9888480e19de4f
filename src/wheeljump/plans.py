"""Jump plans: a method name and parameters -> a JumpPlan for the controller.

Baselines (keep their torque steps on purpose):
- ``wjbd``: the W-JBD virtual spring (K_s, rest length L_0: the original code's, scaled to
  the robot by :func:`spring`); the squat depth is
  solved from the model for the desired clearance; the flight crouch returns to
  the squat posture. Where even the deepest squat (``min_length``) cannot reach
  the height with K_s (the default spring tops out near 0.45 m), the refined
  model raises K_s just enough instead.
- ``velocity``: the torque limit until the body reaches the model's take-off speed.

``botp``: a smooth profile (:mod:`profiles`) with searched parameters, including
the flight tuck depth and the squat depth; the smooth flight law
(:class:`laws.SmoothTuckFlight`), knee commands slew-limited.

Each plan carries its controller config (``JumpPlan.config``), so
``sim.jump(spec, plan)`` flies it as made. Choosing among them for a height (a method
name, a plan file, a study's best trial, a library) is :mod:`wheeljump.planning`'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from wheeljump import leg_range, profiles, wjbd
from wheeljump.controller import ControllerConfig, JumpPlan
from wheeljump.errors import InputError
from wheeljump.files import check_header, read_json, write_json_atomic
from wheeljump.laws import CompliantLanding, SmoothTuckFlight, SoftLanding
from wheeljump.robot import RobotSpec

METHODS = ("wjbd", "velocity", "botp")
DEFAULT_STIFFNESS = 1036.34  # N/m, the original code's virtual spring (on the paper's robot)
DEFAULT_REST_LENGTH = 0.40  # m, the original code's spring rest length (on the paper's robot)
VELOCITY_SPEED_XTOL = 1e-12  # m/s, the velocity baseline's speed solve (to the float's last digits)
SMOOTH_TORQUE_RATE = 1500.0  # N·m/s: BOTP knee command slew limit (1.5 N·m per ms)


def spring(spec: RobotSpec) -> tuple[float, float]:
    """The W-JBD virtual spring (K_s N/m, L_0 m) for ``spec``: the original code's spring,
    scaled to the robot by dynamic similarity. Its rest length keeps its share of the
    straight leg (L_0 / L_max) and its stiffness the ratio of spring force to the lifted
    weight, K_s L_0 / (m_b g), that it has on the paper's robot (the default spec), so a
    heavier robot gets a stiffer spring and a longer leg a longer one. On the paper's robot
    it is the original code's spring exactly."""
    paper = RobotSpec()
    rest = DEFAULT_REST_LENGTH * spec.max_length / paper.max_length
    weight_per_length = spec.lifted_mass * spec.gravity / rest
    paper_weight_per_length = paper.lifted_mass * paper.gravity / DEFAULT_REST_LENGTH
    return DEFAULT_STIFFNESS * weight_per_length / paper_weight_per_length, rest


def wjbd_plan(
    spec: RobotSpec,
    height: float,
    model: str = "refined",
    stiffness: float | None = None,
    rest_length: float | None = None,
    cfg: ControllerConfig = ControllerConfig(),
) -> JumpPlan:
    """The W-JBD virtual-spring baseline for desired clearance ``height`` (m); the spring
    (``stiffness`` N/m, ``rest_length`` m) defaults to the robot's :func:`spring`."""
    default_stiffness, default_rest = spring(spec)
    deepest = leg_range.shortest_leg(spec)  # m, the stroke's shortest leg
    stiffness = default_stiffness if stiffness is None else stiffness
    rest_length = default_rest if rest_length is None else rest_length
    if model == "paper":
        squat = rest_length - wjbd.paper_squat_depth(spec, height, stiffness, rest_length)
    else:
        squat = wjbd.solve_spring_squat(spec, height, stiffness, rest_length, cfg.tuck_time)
        if squat <= deepest + 1e-3:  # the spring cannot reach it: stiffen it
            squat = deepest
            stiffness = max(
                stiffness, wjbd.solve_spring_stiffness(spec, height, squat, rest_length, cfg.tuck_time)
            )
    squat = max(squat, deepest)
    prof = profiles.Spring(stiffness, rest_length, spec.actuators.knee_torque_limit)
    return JumpPlan(squat, squat, squat, prof, config=cfg)


def velocity_plan(
    spec: RobotSpec,
    height: float,
    model: str = "refined",
    squat_length: float | None = None,
    cfg: ControllerConfig = ControllerConfig(),
) -> JumpPlan:
    """The original code's fallback: torque limit until the model's take-off speed, from
    ``squat_length`` (m; by default the robot's, :func:`wheeljump.leg_range.squat_length`)."""
    lim = spec.actuators.knee_torque_limit
    squat_length = leg_range.squat_length(spec) if squat_length is None else squat_length
    if model == "paper":
        v = wjbd.paper_takeoff_speed(spec, height, spring(spec)[1], squat_length)
    else:
        v = wjbd.solve_takeoff_speed(
            spec,
            lambda th: profiles.Velocity(th, lim),
            height,
            squat_length,
            squat_length,
            cfg.tuck_time,
            xtol=VELOCITY_SPEED_XTOL,
        )
    return JumpPlan(squat_length, squat_length, squat_length, profiles.Velocity(v, lim), config=cfg)


@dataclass(frozen=True)
class BotpParams:
    """Searched parameters of a smooth plan (SI). ``shape`` holds the profile's own."""

    profile: str
    takeoff_speed: float  # m/s
    squat_length: float  # m
    tuck_length: float  # m
    landing_length: float  # m
    shape: dict[str, float] = field(default_factory=dict)
    tuck_time: float = ControllerConfig.tuck_time  # s, lift-off -> tuck length
    flight_apex: float | None = None  # m, the wheels' apex on the nominal robot (JumpPlan's)
    landing: dict[str, float] = field(default_factory=dict)  # SoftLanding's (empty: hard)
    cut_share: float | None = None  # the nominal robot's push momentum per body speed (JumpPlan's)
    apex_drift: tuple[tuple[float, float], ...] | None = None  # (s, m): JumpPlan's
    tracking_carry: float = 0.0  # JumpPlan's (robust BOTP searches it; 0: none carried)
    push_rate_ratio: float | None = None  # the nominal robot's (JumpPlan's)

    def as_dict(self) -> dict[str, Any]:
        extra: dict[str, Any] = {} if self.flight_apex is None else {"flight_apex": self.flight_apex}
        if self.landing:
            extra["landing"] = dict(self.landing)
        if self.cut_share is not None:
            extra["cut_share"] = self.cut_share
        if self.apex_drift is not None:
            extra["apex_drift"] = [list(pair) for pair in self.apex_drift]
        if self.tracking_carry:
            extra["tracking_carry"] = self.tracking_carry
        if self.push_rate_ratio is not None:
            extra["push_rate_ratio"] = self.push_rate_ratio
        return {
            "profile": self.profile,
            "takeoff_speed": self.takeoff_speed,
            "squat_length": self.squat_length,
            "tuck_length": self.tuck_length,
            "landing_length": self.landing_length,
            "tuck_time": self.tuck_time,
            "shape": dict(self.shape),
            **extra,
        }

    @classmethod
    def from_dict(cls, q: dict[str, Any]) -> BotpParams:
        """Inverse of :meth:`as_dict`; raises KeyError, TypeError or ValueError if malformed."""
        if not isinstance(q.get("shape", {}), dict):
            raise TypeError("shape must be a table of the profile's parameters")
        if not isinstance(q.get("landing", {}), dict):
            raise TypeError("landing must be a table of the soft landing's parameters")
        return cls(
            str(q["profile"]),
            float(q["takeoff_speed"]),
            float(q["squat_length"]),
            float(q["tuck_length"]),
            float(q["landing_length"]),
            {k: float(v) for k, v in q.get("shape", {}).items()},
            float(q.get("tuck_time", ControllerConfig.tuck_time)),
            None if q.get("flight_apex") is None else float(q["flight_apex"]),
            {k: float(v) for k, v in q.get("landing", {}).items()},
            None if q.get("cut_share") is None else float(q["cut_share"]),
            None if q.get("apex_drift") is None else _drift(q["apex_drift"]),
            float(q.get("tracking_carry", 0.0)),
            None if q.get("push_rate_ratio") is None else float(q["push_rate_ratio"]),
        )


def _drift(rows: Any) -> tuple[tuple[float, float], ...]:
    """``apex_drift`` from a file: pairs of (s after lift-off, m); TypeError if malformed."""
    pairs = isinstance(rows, list | tuple) and all(isinstance(r, list | tuple) and len(r) == 2 for r in rows)
    if not pairs:
        raise TypeError("apex_drift must be a list of [s after lift-off, m] pairs")
    return tuple((float(t), float(d)) for t, d in rows)


TRACKING_CARRY_RANGE = (0.0, 1.0)  # JumpPlan.tracking_carry: none of the error, or all of it
LANDING_KEYS = ("matching", "retract_time")  # laws.SoftLanding's plan parameters
SHAPE_KEYS = {"sigmoid": ("steepness",), "spline": ("knot1", "knot2", "knot3", "knot4", "duration")}


def check_params(spec: RobotSpec, p: BotpParams) -> BotpParams:
    """Refuse plan parameters the controller cannot fly (one-line :class:`InputError`)."""
    profiles.check_name(p.profile)
    lo, hi = leg_range.shortest_leg(spec), 0.99 * spec.max_length

    def need(name: str, v: float, a: float, b: float, unit: str) -> None:
        if not (isinstance(v, float) and math.isfinite(v) and a <= v <= b):
            raise InputError(f"plan parameter {name} must be in [{a:.4g}, {b:.4g}] {unit}, got {v!r}")

    need("takeoff_speed", p.takeoff_speed, 0.01, 20.0, "m/s")
    for name in ("squat_length", "tuck_length", "landing_length"):
        need(name, getattr(p, name), lo, hi, "m (this robot's leg range)")
    need("tuck_time", p.tuck_time, 0.0, 2.0, "s")
    if p.flight_apex is not None:
        need("flight_apex", p.flight_apex, 0.0, 100.0, "m")
    if p.apex_drift is not None:
        times = [t for t, _ in p.apex_drift]
        for t, d in p.apex_drift:
            need("apex_drift time", t, 0.0, 2.0, "s after lift-off")
            need("apex_drift", d, -1.0, 1.0, "m")
        if any(b <= a for a, b in zip(times[:-1], times[1:], strict=True)):
            raise InputError("plan parameter apex_drift must have increasing times")
    need("tracking_carry", p.tracking_carry, *TRACKING_CARRY_RANGE, "(share of the leg's tracking error)")
    if p.push_rate_ratio is not None:
        need("push_rate_ratio", p.push_rate_ratio, 0.1, 10.0, "(body speed per unit of the leg's rate)")
    if p.cut_share is not None:
        need("cut_share", p.cut_share, 0.01, 100.0, "(momentum per unit of body speed)")
    unknown = sorted(set(p.landing) - set(LANDING_KEYS))
    if unknown:
        raise InputError(f"unknown soft landing parameter {unknown[0]!r} (valid: {', '.join(LANDING_KEYS)})")
    if "matching" in p.landing:
        need("landing matching", p.landing["matching"], 0.0, 0.95, "(share of the fall speed)")
    if "retract_time" in p.landing:
        need("landing retract_time", p.landing["retract_time"], 0.005, 0.5, "s")
    keys = SHAPE_KEYS[p.profile]
    missing = [k for k in keys if k not in p.shape]
    if missing:
        raise InputError(
            f"plan shape of a {p.profile} profile needs {', '.join(keys)}; missing {', '.join(missing)}"
        )
    for k, v in p.shape.items():
        if k == "steepness":
            need(k, v, 0.01, 1000.0, "(1/s, /10)")
        elif k.startswith("knot"):
            need(k, v, 0.0, 1.0, "(fraction of the torque limit)")
        else:
            need(k, v, 0.0, 2.0, "s")
    return p


def make_profile(spec: RobotSpec, p: BotpParams) -> profiles.PushProfile:
    """The push profile of plan parameters ``p`` (release ramps within the slew limit)."""
    lim = spec.actuators.knee_torque_limit
    if p.profile == "sigmoid":
        return profiles.Sigmoid(
            p.shape["steepness"], p.takeoff_speed, lim, p.shape.get("release_time", 0.02), SMOOTH_TORQUE_RATE
        )
    if p.profile == "spline":
        knots = tuple(p.shape[f"knot{i}"] for i in range(1, 5))
        return profiles.Spline(
            knots,
            p.shape["duration"],
            p.takeoff_speed,
            lim,
            p.shape.get("release_time", 0.02),
            SMOOTH_TORQUE_RATE,
        )
    raise InputError(f"unknown profile {p.profile!r}; valid profiles: {', '.join(profiles.PROFILES)}")


def botp_plan(spec: RobotSpec, p: BotpParams, cfg: ControllerConfig = ControllerConfig()) -> JumpPlan:
    """The smooth plan of parameters ``p``: its profile, the smooth flight law and ``cfg``
    with the knee commands slew-limited to :data:`SMOOTH_TORQUE_RATE`."""
    return JumpPlan(
        p.squat_length,
        p.tuck_length,
        p.landing_length,
        make_profile(spec, p),
        flight=SmoothTuckFlight(),
        landing=SoftLanding(**p.landing) if p.landing else CompliantLanding(),
        tuck_time=p.tuck_time,
        config=smooth_config(cfg),
        flight_apex=p.flight_apex,
        apex_drift=p.apex_drift,
        cut_share=p.cut_share,
        tracking_carry=p.tracking_carry,
        push_rate_ratio=p.push_rate_ratio,
    )


def smooth_config(cfg: ControllerConfig = ControllerConfig()) -> ControllerConfig:
    """``cfg`` with the knee commands slew-limited (the config :func:`botp_plan` gives)."""
    return replace(cfg, knee_torque_rate_limit=SMOOTH_TORQUE_RATE)


# ---------------------------------------------------------------- plan files
PLAN_KIND = "wheeljump-plan"
PLAN_VERSION = 1  # the plan file's format


def save_plan(
    path: str | Path, spec: RobotSpec, height: float, p: BotpParams, extra: dict[str, Any] | None = None
) -> None:
    doc = {
        "kind": PLAN_KIND,
        "version": PLAN_VERSION,
        "robot_hash": spec.hash(),
        "desired_height": height,
        "params": p.as_dict(),
    }
    if extra:
        doc.update(extra)
    write_json_atomic(path, doc)


def load_plan(path: str | Path, spec: RobotSpec) -> tuple[float, BotpParams]:
    """Read a plan file; refuse one made for another robot."""
    p = Path(path)
    raw = read_json(p, "plan file", "write one with `wheeljump optimize --out PLAN.json`")
    doc = check_header(raw, p, PLAN_KIND, PLAN_VERSION, spec.hash(), "optimize again for this robot")
    try:
        params = BotpParams.from_dict(doc["params"])
        height = float(doc["desired_height"])
    except KeyError as e:
        raise InputError(
            f"plan {p} is missing the field {e}; a plan has kind, robot_hash, "
            f"desired_height and params (profile, takeoff_speed, squat_length, "
            f"tuck_length, landing_length, tuck_time, shape)"
        ) from None
    except (TypeError, ValueError, AttributeError) as e:
        raise InputError(f"plan {p} has a malformed field: {e}") from None
    check_params(spec, params)
    return height, params
