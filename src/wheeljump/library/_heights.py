"""A grid of heights (or speeds) as the command line gives it."""

from __future__ import annotations

import math

from wheeljump.errors import InputError


def parse_heights(
    text: str, option: str = "--heights", what: str = "clearances in m", lowest: float | None = None
) -> list[float]:
    """``"0.15:0.50:0.05"`` (start:stop:step, stop included) or ``"0.2,0.3"`` -> values
    (m, or m/s for ``--speeds``), none below ``lowest`` when given."""
    try:
        if ":" in text:
            start, stop, step = (float(v) for v in text.split(":"))
            if not (step > 0 and stop >= start and math.isfinite(start + stop + step)):
                raise ValueError
            n = int(math.floor((stop - start) / step + 1e-9)) + 1
            values = [round(start + i * step, 10) for i in range(n)]
        else:
            values = [float(v) for v in text.split(",") if v.strip()]
        if lowest is not None and any(not v >= lowest for v in values):
            raise ValueError
    except ValueError:
        floor = "" if lowest is None else f", none below {lowest:g}"
        raise InputError(
            f"{option} must be start:stop:step (e.g. 0.15:0.50:0.05) or a comma "
            f"list (e.g. 0.2,0.3,0.4) of {what}{floor}, got {text!r}"
        ) from None
    if not values or len(values) > 200:
        raise InputError(f"{option} must give 1 to 200 values, got {len(values)}")
    return sorted(set(values))
