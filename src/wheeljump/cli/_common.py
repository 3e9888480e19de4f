"""What the commands share: the console, reading the robot, checking a number, printing a
result, and the options, plan resolution and scenario of a command that jumps."""

from __future__ import annotations

import math

import click
from rich.console import Console
from rich.table import Table

from wheeljump import robot as robot_mod
from wheeljump.errors import InputError
from wheeljump.files import dumps_json

console = Console()


def robot_spec(path: str | None) -> robot_mod.RobotSpec:
    return robot_mod.resolve(path)


def positive(name: str, value: float, lo: float = 0.0, hi: float = math.inf, unit: str = "") -> float:
    if not math.isfinite(value) or not (lo < value <= hi):
        rng = f"({lo:g}, {hi:g}]" if math.isfinite(hi) else f"> {lo:g}"
        raise InputError(f"{name} must be a finite number in {rng} {unit}, got {value}".strip())
    return value


def print_result(data: dict, as_json: bool, title: str) -> None:
    if as_json:
        click.echo(dumps_json(data, indent=2, sort_keys=False))
        return
    table = Table(title=title, show_header=True)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for k, v in data.items():
        if isinstance(v, float):
            v = f"{v:.6g}"
        elif isinstance(v, dict):
            flat = {
                **{a: b for a, b in v.items() if not isinstance(b, dict)},
                **{a: b for d in v.values() if isinstance(d, dict) for a, b in d.items()},
            }
            v = ", ".join(f"{a}={b:.4g}" if isinstance(b, float) else f"{a}={b}" for a, b in flat.items())
        table.add_row(k, str(v))
    console.print(table)


# The choices are plans.METHODS and wjbd.MODELS, written out here
# so that parsing a command line does not import the simulation stack (0.3 s).
_PLAN_OPTIONS = (
    click.option(
        "--method", type=click.Choice(["wjbd", "velocity", "botp"]), default="wjbd", show_default=True
    ),
    click.option(
        "--model",
        type=click.Choice(["refined", "paper"]),
        default="refined",
        show_default=True,
        help="W-JBD model that plans the baselines.",
    ),
    click.option(
        "--stiffness",
        type=float,
        default=None,
        help="Virtual spring K_s (N/m) for --method wjbd (default: the robot's, the original "
        "code's 1036.34 N/m scaled by its lifted weight and leg length; `robot show` prints it).",
    ),
    click.option("--plan", "plan_file", type=str, default=None, help="Plan JSON for --method botp."),
)


def _with(options, f):
    """``f`` decorated with ``options``, the first one listed first in its --help."""
    for option in reversed(options):
        f = option(f)
    return f


def plan_options(f):
    """--method, --model, --stiffness, --plan: how a command picks its jump plan."""
    return _with(_PLAN_OPTIONS, f)


_STORED_PLAN_OPTIONS = (
    click.option("--study", type=str, default=None, help="Stored study for --method botp (its best)."),
    click.option("--storage", type=str, default=None, help="Storage URL of --study."),
    click.option(
        "--library",
        "library_file",
        type=str,
        default=None,
        help="Jump parameter library (any height in its range, no new search).",
    ),
)


def stored_plan_options(f):
    """--study, --storage, --library: where a command's BOTP plan is stored."""
    return _with(_STORED_PLAN_OPTIONS, f)


# moving.DEFAULT_MARGIN, written out for the same reason (tests/test_moving.py checks it)
DEFAULT_MARGIN = 0.03  # m
_SCENE_OPTIONS = (
    click.option(
        "--speed", type=float, default=0.0, show_default=True, help="Jump while rolling at this speed (m/s)."
    ),
    click.option(
        "--step", "steps", multiple=True, metavar="S@D", help="A step S m high, its edge D m ahead."
    ),
    click.option(
        "--obstacle",
        "obstacles",
        multiple=True,
        metavar="S@D:W",
        help="A box S m high at D m ahead, W m deep.",
    ),
    click.option(
        "--margin",
        type=float,
        default=DEFAULT_MARGIN,
        show_default=True,
        help="Wheels' clearance over an edge (m).",
    ),
)


def scene_options(f):
    """--speed, --step, --obstacle, --margin: how a command jumps while rolling."""
    return _with(_SCENE_OPTIONS, f)


_TAKEOFF_OPTIONS = (
    click.option(
        "--robust-takeoff",
        "robust_takeoff",
        type=int,
        default=0,
        show_default=True,
        help="Over a --step or --obstacle: choose the take-off point and apex for this many "
        "perturbed robots too (the margin for the lowest of them; seed 0).",
    ),
    click.option(
        "--perturb",
        type=float,
        default=None,
        help="Perturbation scale of the --robust-takeoff robots (default 0.2: masses, links, "
        "friction, drives ...).",
    ),
)


def takeoff_options(f):
    """--robust-takeoff, --perturb: a jump over a feature planned for perturbed robots too."""
    return _with(_TAKEOFF_OPTIONS, f)


# planning.PlanChoice's fields -> the options that give them
_PLAN_FLAGS = {
    "method": "--method",
    "model": "--model",
    "stiffness": "--stiffness",
    "plan_file": "--plan",
    "study": "--study",
    "storage": "--storage",
    "library": "--library",
    "height": "--height",
}


def jump_plan(
    spec, height, method, model, stiffness, plan_file=None, study=None, storage=None, library_file=None
):
    """The plan of this command's plan options for ``height`` (m, checked by the command:
    :func:`wheeljump.reach.check_height`), its argument errors worded with the options."""
    from wheeljump import planning

    choice = planning.PlanChoice(method, model, stiffness, plan_file, study, storage, library_file)
    try:
        return choice.plan(spec, height)
    except planning.PlanChoiceError as e:
        raise InputError(e.spelled(_PLAN_FLAGS)) from None


# scenario.Scenario's fields -> the options that give them
_SCENARIO_FLAGS = {
    "robust_takeoff": "--robust-takeoff",
    "perturb": "--perturb",
    "feature": "a --step or an --obstacle",
}


def check_takeoff(robust_takeoff: int, perturb: float | None) -> None:
    """--robust-takeoff and --perturb checked (:func:`wheeljump.scenario.takeoff_settings`),
    before the robot is read."""
    from wheeljump import scenario

    try:
        scenario.takeoff_settings(robust_takeoff, perturb)
    except scenario.ScenarioError as e:
        raise InputError(e.spelled(_SCENARIO_FLAGS)) from None


def jump_scenario(spec, make_plan, height, speed, scene, crossing, library_file, robust_takeoff, perturb):
    """The :class:`wheeljump.scenario.Scenario` of a command's options (``height`` m, ``speed``
    m/s, the scene and crossing from :func:`wheeljump.cli._jump.rolling_target`), its errors
    worded with the options."""
    from wheeljump import scenario

    try:
        return scenario.Scenario(
            spec, make_plan, height, speed, scene, crossing, library_file, robust_takeoff, perturb
        )
    except scenario.ScenarioError as e:
        raise InputError(e.spelled(_SCENARIO_FLAGS)) from None


def library_method(method: str, library_file: str | None) -> str:
    """The --method a command jumps with: botp with a --library (it gives a BOTP plan,
    whatever --method says), else --method."""
    return "botp" if library_file is not None else method
