"""What an import gives back: the lumped spec, the legs' measures and the notes, and its TOML."""

from __future__ import annotations

from dataclasses import dataclass, field

from wheeljump import robot as robot_mod
from wheeljump.robot import RobotSpec


@dataclass(frozen=True)
class LegImport:
    """What was measured on one leg of the source (SI units)."""

    joints: dict[str, str]  # role -> joint name
    thigh_length: float  # m
    calf_length: float  # m
    thigh_mass: float  # kg, at the hip
    knee_motor_mass: float  # kg
    calf_mass: float  # kg
    axle_mass: float  # kg
    wheel_mass: float  # kg
    wheel_radius: float  # m
    wheel_width: float  # m
    wheel_spin_inertia: float  # kg m^2, the wheel group about the wheel axis
    wheel_y: float  # m, lateral position of the wheel centre
    inertia_about_hip: float  # kg m^2, the thigh+calf links (no wheel) about the hip axis, straight leg
    lumped_inertia_about_hip: float  # kg m^2, the same for the lumped point masses
    hip_zero: float = 0.0  # rad, the thigh's angle from straight down in the source's zero pose
    knee_zero: float = 0.0  # rad, the knee's bend in the source's zero pose
    # With links kept (``links=True``): (mass kg, CoM m along the link, pitch inertia about
    # the CoM kg m^2) of the thigh and calf links, and the parts at the knee and axle (kg).
    thigh_link: tuple[float, float, float] = (0.0, 0.0, 0.0)
    calf_link: tuple[float, float, float] = (0.0, 0.0, 0.0)
    knee_parts: float = 0.0
    axle_parts: float = 0.0
    # The links' collision envelopes ([along, forward, radius] m, :mod:`._envelope`)
    thigh_envelope: tuple[tuple[float, float, float], ...] = ()
    calf_envelope: tuple[tuple[float, float, float], ...] = ()


@dataclass(frozen=True)
class Imported:
    """The lumped spec and the account of what was lumped, locked and dropped."""

    spec: RobotSpec
    legs: dict[str, LegImport]
    source_mass: float  # kg, every link of the robot
    source_com_height: float  # m, the whole robot's CoM above the axles, straight legs
    body_com_x: float  # m, the body group's CoM ahead of the hip axis (not in the contract)
    notes: list[str] = field(default_factory=list)


def toml_text(imp: Imported, source: str) -> str:
    """The spec's TOML with a header that says where it came from and how it was lumped."""
    lines = [f"# Imported from {source} by `wheeljump robot import`.", "#"]
    lines += [f"# {n}" for n in imp.notes]
    lines += [
        f"# Source: {imp.source_mass:.4f} kg; this spec totals {imp.spec.total_mass:.4f} kg.",
        "",
    ]
    return "\n".join(lines) + robot_mod.dumps(imp.spec)
