"""``wheeljump robot``: show or export the robot."""

from __future__ import annotations

import json

import click

from wheeljump import robot as robot_mod
from wheeljump.cli._common import console, print_result, robot_spec


@click.group()
def robot() -> None:
    """Show or export the robot."""


@robot.command("show")
@click.option("--robot", "robot_file", type=str, default=None, help="Robot TOML (default: built-in).")
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def robot_show(robot_file: str | None, as_json: bool) -> None:
    """Print the robot spec and its derived masses."""
    from wheeljump import wjbd

    spec = robot_spec(robot_file)
    data = robot_mod.to_dict(spec)
    data["derived"] = {
        "total_mass": spec.total_mass,
        "lifted_mass": spec.lifted_mass,
        "max_length": spec.max_length,
        "hash": spec.hash(),
        "max_clearance_model": wjbd.max_clearance(spec),
    }
    if as_json:
        click.echo(json.dumps(data, indent=2, default=str))
        return
    if robot_file is None:
        console.print("[bold]default robot[/bold] (the paper's 7.8 kg robot)")
    for section, content in data.items():
        print_result(content, False, f"[{section}]")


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
