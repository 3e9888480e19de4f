"""``wheeljump robot``: show or export the robot."""

from __future__ import annotations

import math
from typing import Any

import click

from wheeljump import robot as robot_mod
from wheeljump.cli._common import console, positive, print_result, robot_spec
from wheeljump.errors import InputError
from wheeljump.files import dumps_json


@click.group()
def robot() -> None:
    """Show or export the robot."""


@robot.command("show")
@click.option("--robot", "robot_file", type=str, default=None, help="Robot TOML (default: built-in).")
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def robot_show(robot_file: str | None, as_json: bool) -> None:
    """Print the robot spec and its derived masses."""
    from wheeljump import leg_range, wjbd

    spec = robot_spec(robot_file)
    data = robot_mod.to_dict(spec)
    data["derived"] = {
        "total_mass": spec.total_mass,
        "lifted_mass": spec.lifted_mass,
        "max_length": spec.max_length,
        "hash": spec.hash(),
        "max_clearance_model": wjbd.max_clearance(spec),
        **derived_quantities(spec),
    }
    if leg_range.cuts(spec):
        data["derived"]["stroke"] = list(leg_range.stroke(spec))
        data["derived"]["stroke_cut"] = leg_range.stroke_note(spec)
    data["torque_speed"] = torque_speed_curves(spec)
    if as_json:
        click.echo(dumps_json(data, indent=2, default=str))
        return
    if robot_file is None:
        console.print("[bold]default robot[/bold] (the paper's 7.8 kg robot)")
    for section, content in data.items():
        print_result(content, False, f"[{section}]")


@robot.command("check")
@click.option("--robot", "robot_file", type=str, default=None, help="Robot TOML (default: built-in).")
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def robot_check(robot_file: str | None, as_json: bool) -> None:
    """Check the robot can be controlled and can jump, or refuse it in one line
    (``reach.refusal``): its drives carry it standing, the joints' gains designed for it put
    every balance mode within the margin (the least-damped modes at the deepest squat, the
    default take-off posture and the stance), and its reachable clearance range is not empty."""
    from wheeljump import closed_loop, hip_design, joint_gains, leg_range, reach
    from wheeljump.controller import ControllerConfig

    spec = robot_spec(robot_file)
    why = reach.refusal(spec)
    if why is not None:
        raise InputError(why)
    cfg = joint_gains.designed(spec, ControllerConfig())
    final = hip_design.stabilised(spec, cfg)
    gains = {}
    for name, d in joint_gains.design(spec, ControllerConfig()).items():
        kp_name, kd_name, _ = joint_gains.PAIRS[name]
        gains[name] = {
            "kp": getattr(final, kp_name),
            "kd": getattr(final, kd_name),
            "inertia": d.inertia,
            "target_hz": d.target.frequency / (2 * math.pi),
            "target_damping": d.target.damping,
            "frequency_hz": d.frequency / (2 * math.pi),
            "bound": d.bound,
        }
    postures: list[dict[str, Any]] = []
    for pm in hip_design.posture_modes(spec, final):
        postures.append(
            {
                "posture": pm.label,
                "length": pm.length,
                "margin": closed_loop.margin(pm.modes),
                "modes": [
                    {"moves": m.moves, "frequency_hz": m.frequency, "damping": m.damping, "decay": -m.real}
                    for m in pm.modes[:MODES_SHOWN]
                ],
            }
        )
    raised = final != cfg
    shortest, longest = leg_range.stroke(spec)
    top = reach.reachable_max(spec)
    legs = {
        "stroke": [shortest, longest],
        "stance_length": leg_range.stance_length(spec),
        "reachable_clearance": [reach.LEAST_CLEARANCE, top],
        "default_height": reach.default_height(spec),
    }
    cut = leg_range.stroke_note(spec)
    if cut is not None:
        legs["stroke_cut"] = cut
    out = {"legs": legs, "gains": gains, "damping_raised": raised, "postures": postures}
    if as_json:
        click.echo(dumps_json(out, indent=2))
        return
    console.print(
        f"[bold]legs[/bold] stroke {shortest:.3f}-{longest:.3f} m, stance {legs['stance_length']:.3f} m; "
        f"reachable clearance {reach.LEAST_CLEARANCE:.2f}-{top:.3f} m "
        f"(a jump without --height asks {legs['default_height']:.3f} m)"
    )
    if cut is not None:
        console.print(f"  {cut}")
    console.print("[bold]joint gains[/bold] (per joint; designed from the inertia each moves)")
    for name, g in gains.items():
        bound = f", bounded by the drive's {g['bound']}" if g["bound"] else ""
        console.print(
            f"  {name:<19} kp {g['kp']:8.2f} N·m/rad  kd {g['kd']:6.3f} N·m·s/rad  "
            f"on {g['inertia']:.4g} kg m²: {g['frequency_hz']:.1f} Hz "
            f"at damping {g['target_damping']:.2f}{bound}"
        )
    if raised:
        console.print("  (hip and knee damping raised until every balance mode is within the margin)")
    console.print(
        f"[bold]balance modes[/bold] (margin: damping >= {closed_loop.MIN_DAMPING}, "
        f"decay >= {closed_loop.MIN_DECAY} 1/s)"
    )
    for p in postures:
        console.print(f"  {p['posture']} ({p['length']:.3f} m): margin {p['margin']:+.2f}")
        for m in p["modes"]:
            osc = f"{m['frequency_hz']:6.2f} Hz" if m["frequency_hz"] > 0 else "  real   "
            console.print(
                f"    {m['moves']:<11} {osc}  damping {m['damping']:+.2f}  decay {m['decay']:7.2f} 1/s"
            )


MODES_SHOWN = 3  # least-damped modes printed per posture


def torque_speed_curves(spec: robot_mod.RobotSpec) -> dict[str, dict[str, float]]:
    """Each joint group's torque-speed curve: continuous and peak torque (N·m), the speed
    where derating starts and the no-load speed (rad/s)."""
    act = spec.actuators
    out = {}
    for group in robot_mod.GROUPS:
        curve = act.torque_speed(group)
        out[group] = {
            "continuous_torque": getattr(act, f"{group}_torque_limit"),
            "peak_torque": curve.peak_torque,
            "derate_speed": curve.derate_speed,
            "no_load_speed": curve.no_load_speed,
        }
    return out


def derived_quantities(spec: robot_mod.RobotSpec) -> dict[str, float]:
    """Stance length (m), the CoM height above the axles there (m), the reachable
    clearance range (m) and the W-JBD spring (N/m, m): what a user checks a robot by."""
    from wheeljump import kinematics, leg_range, plans, reach, wjbd
    from wheeljump.controller import ControllerConfig

    cfg = ControllerConfig()
    stance = leg_range.stance_length(spec)
    stiffness, rest_length = plans.spring(spec)
    return {
        "stance_length": stance,
        "com_height_at_stance": kinematics.com_height(spec, stance),
        "reachable_clearance_min": reach.LEAST_CLEARANCE,
        "reachable_clearance_max": reach.reachable_max(spec),
        "model_clearance_max": wjbd.model_reach_max(spec, cfg.tuck_time),
        "wjbd_spring_stiffness": stiffness,
        "wjbd_spring_rest_length": rest_length,
    }


@robot.command("import")
@click.argument("model_file", type=str)
@click.option(
    "--out", "out_file", required=True, type=click.Path(dir_okay=False), help="Write the robot TOML here."
)
@click.option(
    "--map",
    "maps",
    multiple=True,
    metavar="ROLE_SIDE=JOINT",
    help="Name a leg joint: hip_left, knee_left, wheel_left, hip_right, knee_right, wheel_right "
    "(repeatable).",
)
@click.option(
    "--contract",
    type=click.Choice(["basic", "rich", "full"]),
    default="rich",
    show_default=True,
    help="basic: point masses only; rich: also the source's joint stops, knee direction, wheel inertia "
    "and armature; full: also the body CoM's forward offset and the thigh and calf as links (keeps "
    "each leg's inertia about the hip).",
)
@click.option("--wheel-radius", type=float, default=None, help="Wheel radius (m), for mesh wheels.")
@click.option("--wheel-width", type=float, default=None, help="Wheel width (m), with --wheel-radius.")
def robot_import(
    model_file: str,
    out_file: str,
    maps: tuple[str, ...],
    contract: str,
    wheel_radius: float | None,
    wheel_width: float | None,
) -> None:
    """Lump a URDF or MJCF (MODEL_FILE) into a robot TOML; print what was lumped, locked and dropped."""
    from wheeljump import importer, kinematics
    from wheeljump.files import check_writable, write_text_atomic

    mapping: dict[str, str] = {}
    for item in maps:
        key, sep, name = item.partition("=")
        if not sep or not key or not name:
            raise InputError(f"--map {item!r}: expected ROLE_SIDE=JOINT, e.g. hip_left=left_hip_pitch")
        mapping[key.strip()] = name.strip()
    wheel = None
    if wheel_radius is not None or wheel_width is not None:
        if wheel_radius is None or wheel_width is None:
            raise InputError("--wheel-radius and --wheel-width go together (both in m)")
        wheel = (
            positive("--wheel-radius", wheel_radius, unit="m"),
            positive("--wheel-width", wheel_width, unit="m"),
        )
    check_writable(out_file, "--out")
    imp = importer.import_model(model_file, mapping, contract, wheel)
    write_text_atomic(out_file, importer.toml_text(imp, model_file))
    for note in imp.notes:
        click.echo(note)
    spec = imp.spec
    click.echo(
        f"total mass {spec.total_mass:.4f} kg (source {imp.source_mass:.4f} kg); CoM "
        f"{kinematics.com_height(spec, spec.max_length):.4f} m above the axles with straight legs "
        f"(source {imp.source_com_height:.4f} m)"
    )
    click.echo(f"wrote {out_file}")


@robot.command("export")
@click.option(
    "--mjcf", "mjcf_file", required=True, type=click.Path(dir_okay=False), help="Write the MuJoCo model here."
)
@click.option("--robot", "robot_file", type=str, default=None)
@click.option(
    "--toml", "toml_file", type=click.Path(dir_okay=False), default=None, help="Also write the spec as TOML."
)
def robot_export(mjcf_file: str, robot_file: str | None, toml_file: str | None) -> None:
    """Write the MJCF (open it with: python -m mujoco.viewer --mjcf FILE)."""
    from wheeljump import model
    from wheeljump.files import check_writable, write_text_atomic

    check_writable(mjcf_file, "--mjcf")
    if toml_file:
        check_writable(toml_file, "--toml")
    spec = robot_spec(robot_file)
    write_text_atomic(mjcf_file, model.mjcf(spec))
    if toml_file:
        write_text_atomic(toml_file, robot_mod.dumps(spec))
    click.echo(f"wrote {mjcf_file}")
