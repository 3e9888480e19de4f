"""What a bench reports of the controller's estimates: the worst of its jumps'
(:func:`wheeljump.metrics.estimation_errors`, as the jumps' metric dicts carry them)."""

from __future__ import annotations

import math

ESTIMATE_FIELDS = (
    "liftoff_detection_delay",
    "touchdown_detection_delay",
    "takeoff_speed_estimate_error",
    "weighing_error",
)


def worst_estimates(jumps: list[dict]) -> dict[str, float]:
    """The largest magnitude of each of :data:`ESTIMATE_FIELDS` over ``jumps`` (metrics as
    dicts; nan where none has it), with its sign, and how many ``jumps``: what a bench reports
    of its estimates."""
    worst = {"jumps": float(len(jumps))}
    for name in ESTIMATE_FIELDS:
        values = [float(j[name]) for j in jumps if name in j and not math.isnan(float(j[name]))]
        worst[name] = max(values, key=abs) if values else math.nan
    return worst


def describe_estimates(worst: dict[str, float]) -> str:
    """One line of :func:`worst_estimates`."""
    lift, touch = (1000 * worst[f"{event}_detection_delay"] for event in ("liftoff", "touchdown"))
    speed = 100 * worst["takeoff_speed_estimate_error"]
    weight = 100 * worst.get("weighing_error", math.nan)  # benches before it have none
    return (
        f"estimates, worst of {worst['jumps']:.0f} jumps: lift-off {lift:+.1f} ms and touchdown "
        f"{touch:+.1f} ms after the truth, vertical speed at lift-off {speed:+.2f} %"
        + ("" if math.isnan(weight) else f", weight measured standing {weight:+.2f} %")
    )


__all__ = ["ESTIMATE_FIELDS", "describe_estimates", "worst_estimates"]
