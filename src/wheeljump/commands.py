"""What the controller sends: six drive commands a control step, and what a law gives back. No MuJoCo.

:data:`Commands` is one control step's :class:`~wheeljump.drive.DriveCommand` per joint,
ordered like :data:`ACTUATORS`: position, velocity, feed-forward torque, kp and kd for the hips
and knees (the joint drives run the PD loop, :mod:`wheeljump.drive`), a pure torque for the
wheels. :func:`pack_commands` and :func:`slewed` build them.

A push, flight or landing law (:mod:`wheeljump.laws`) returns a :class:`LawOutput`: its
commands and what it observed in the step (events, the apex it predicts, a new leg height
target), as values; the controller owns its state and applies them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

from wheeljump.drive import DriveCommand, new_command

if TYPE_CHECKING:
    from wheeljump.postures import HeightTrajectory

# The order of the six torques of a control step: the model's actuator names
ACTUATORS = ("left_hip", "left_knee", "left_wheel", "right_hip", "right_knee", "right_wheel")

# A control step's commands, ordered like ACTUATORS
Commands = tuple[DriveCommand, DriveCommand, DriveCommand, DriveCommand, DriveCommand, DriveCommand]

FREE_WHEELS = (0.0, 0.0)  # N·m, (left, right) wheel torques: no torque


def pack_commands(
    hips: list[DriveCommand], knees: list[DriveCommand], wheels: tuple[float, float]
) -> Commands:
    """Actuator-ordered commands from the (left, right) hip and knee commands; the wheels get
    pure torques (N·m)."""
    left = new_command((0.0, 0.0, wheels[0], 0.0, 0.0, math.inf, 0.0))  # torque_command, inlined
    right = new_command((0.0, 0.0, wheels[1], 0.0, 0.0, math.inf, 0.0))
    return (hips[0], knees[0], left, hips[1], knees[1], right)


def slewed(knees: list[DriveCommand], rate: float) -> list[DriveCommand]:
    """Knee commands carrying the slew limit ``rate`` (N·m/s; the drives apply it); ``inf``:
    the commands unchanged."""
    if rate == math.inf:
        return knees
    return [k._replace(torque_rate_limit=rate) for k in knees]


class Liftoff(NamedTuple):
    """The push's end, as the push law saw it: where the flight law starts from."""

    time: float  # s, the lift-off (at or before the step's time)
    length: float  # m, the leg length the flight's reference starts from
    rate: float  # m/s, the leg's extension rate then


@dataclass(frozen=True, slots=True)
class LawOutput:
    """A law's control step: its commands and what it observed (None or empty: nothing).

    The controller records the events (``events[name] = time``), keeps the predicted apex and
    the apex track, takes the new height target and, at a lift-off, starts the flight.
    """

    commands: Commands
    events: tuple[tuple[str, float], ...] = ()  # (name, s): events seen in this step
    leg_length: float | None = None  # m, the leg's reference length of a flight step
    height: HeightTrajectory | None = None  # the controller's new leg height target
    predicted_apex: float | None = None  # m, the wheels' apex the flight's trim predicted
    apex_track: tuple[float, float] | None = None  # (s after lift-off, m): a later prediction
    cut_share: float | None = None  # the push's momentum per unit of body speed, measured
    liftoff: Liftoff | None = None  # the push ended in this step


__all__ = [
    "ACTUATORS",
    "FREE_WHEELS",
    "Commands",
    "DriveCommand",
    "LawOutput",
    "Liftoff",
    "pack_commands",
    "slewed",
]
