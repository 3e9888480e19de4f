"""The ``wheeljump`` command line: thin; parses, calls the library, prints.

Exit codes: 0 ok; 2 bad usage or input (one line on stderr); 3 the job ran
but failed (e.g. the robot fell); 130 interrupted.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import click
from rich.console import Console
from rich.table import Table

from wheeljump import robot as robot_mod
from wheeljump.errors import EXIT_INPUT, InputError

console = Console()


def _spec(path: str | None) -> robot_mod.RobotSpec:
    return robot_mod.resolve(path)


def _positive(name: str, value: float, lo: float = 0.0, hi: float = math.inf, unit: str = "") -> float:
    if not math.isfinite(value) or not (lo < value <= hi):
        rng = f"({lo:g}, {hi:g}]" if math.isfinite(hi) else f"> {lo:g}"
        raise InputError(f"{name} must be a finite number in {rng} {unit}, got {value}".strip())
    return value


def _print(data: dict, as_json: bool, title: str) -> None:
    if as_json:
        click.echo(json.dumps(data, indent=2, sort_keys=False))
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


@click.group()
@click.version_option(package_name="wheeljump")
def cli() -> None:
    """Make a wheeled-bipedal robot jump to exactly the height asked."""


# ---------------------------------------------------------------- robot
@cli.group()
def robot() -> None:
    """Show or export the robot."""


@robot.command("show")
@click.option("--robot", "robot_file", type=str, default=None, help="Robot TOML (default: built-in).")
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def robot_show(robot_file: str | None, as_json: bool) -> None:
    """Print the robot spec and its derived masses."""
    from wheeljump import wjbd

    spec = _spec(robot_file)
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
        _print(content, False, f"[{section}]")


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
    spec = _spec(robot_file)
    write_text_atomic(mjcf_file, model.mjcf(spec))
    if toml_file:
        write_text_atomic(toml_file, robot_mod.dumps(spec))
    click.echo(f"wrote {mjcf_file}")


# ---------------------------------------------------------------- stand
@cli.command()
@click.option("--height", type=float, required=True, help="Leg height, hip to axle (m).")
@click.option("--duration", type=float, default=5.0, show_default=True, help="Seconds.")
@click.option(
    "--push",
    type=float,
    default=0.0,
    show_default=True,
    help="Horizontal impulse on the body at mid-time (N·s).",
)
@click.option("--robot", "robot_file", type=str, default=None)
@click.option("--json", "as_json", is_flag=True)
def stand(height: float, duration: float, push: float, robot_file: str | None, as_json: bool) -> None:
    """Balance, squat smoothly to a leg height and hold."""
    from wheeljump import metrics, sim
    from wheeljump.controller import ControllerConfig

    spec = _spec(robot_file)
    lo, hi = spec.leg.min_length, 0.99 * spec.max_length
    if not math.isfinite(height) or not (lo <= height <= hi):
        raise InputError(
            f"--height must be a leg length in [{lo:.3f}, {hi:.3f}] m for this robot, got {height}"
        )
    cfg = ControllerConfig()
    shortest = cfg.settle_time + cfg.squat_time + metrics.SETTLE_MARGIN + 0.5
    _positive("--duration", duration, shortest, 600.0, "s")
    if not math.isfinite(push) or abs(push) > 20:
        raise InputError(f"--push must be an impulse in [-20, 20] N·s, got {push}")
    tr = sim.stand(spec, height, duration, push, cfg)
    m = metrics.stand_metrics(tr, height, spec)
    _print(m.as_dict(), as_json, f"stand at {height} m")
    if tr.diverged:
        _diverged(tr)
    if m.fell:
        sys.exit(3)


def _diverged(tr) -> None:
    """A simulation fault ends the command with its reason and exit code 3."""
    click.echo(
        f"error: the simulation diverged at t = {tr.time[-1]:.3f} s ({tr.diverged}); "
        f"the robot spec or plan is outside what it can integrate",
        err=True,
    )
    sys.exit(3)


# ---------------------------------------------------------------- jump
# The choices are plans.METHODS, wjbd.MODELS and plans.DEFAULT_STIFFNESS, written out here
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
        default=1036.34,
        show_default=True,
        help="Virtual spring K_s (N/m) for --method wjbd.",
    ),
    click.option("--plan", "plan_file", type=str, default=None, help="Plan JSON for --method botp."),
)


def _plan_options(f):
    """--method, --model, --stiffness, --plan: how a command picks its jump plan."""
    for option in reversed(_PLAN_OPTIONS):
        f = option(f)
    return f


# plans.resolve's arguments -> the options that give them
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


def _jump_plan(
    spec, height, method, model, stiffness, plan_file=None, study=None, storage=None, library_file=None
):
    """plans.resolve, its argument errors worded with this command's options."""
    from wheeljump import plans

    try:
        return plans.resolve(
            spec,
            height,
            method,
            model=model,
            stiffness=stiffness,
            plan_file=plan_file,
            study=study,
            storage=storage,
            library=library_file,
        )
    except plans.PlanChoiceError as e:
        raise InputError(e.spelled(_PLAN_FLAGS)) from None


@cli.command()
@click.option("--height", type=float, required=True, help="Desired wheel clearance (m).")
@_plan_options
@click.option("--study", type=str, default=None, help="Stored study for --method botp (its best).")
@click.option("--storage", type=str, default=None, help="Storage URL of --study.")
@click.option(
    "--library",
    "library_file",
    type=str,
    default=None,
    help="Jump parameter library (any height in its range, no new search).",
)
@click.option("--robot", "robot_file", type=str, default=None)
@click.option(
    "--save-trajectory",
    type=click.Path(dir_okay=False),
    default=None,
    help="Write the time series (.csv or .npz).",
)
@click.option("--json", "as_json", is_flag=True)
def jump(
    height,
    method,
    model,
    stiffness,
    plan_file,
    study,
    storage,
    library_file,
    robot_file,
    save_trajectory,
    as_json,
):
    """Jump to a wheel clearance with a baseline or an optimized plan."""
    from wheeljump import metrics, plans, sim
    from wheeljump.files import check_writable

    if save_trajectory:
        check_writable(save_trajectory, "--save-trajectory")
    spec = _spec(robot_file)
    plans.check_height(spec, height)
    _positive("--stiffness", stiffness, 0.0, 1e6, "N/m")
    if library_file is not None:  # a library gives a BOTP plan, whatever --method says
        method = "botp"
    plan = _jump_plan(spec, height, method, model, stiffness, plan_file, study, storage, library_file)
    tr = sim.jump(spec, plan)
    m = metrics.jump_metrics(tr, height)
    out = {"method": method, "model": model if method != "botp" else None, **m.as_dict()}
    if save_trajectory:
        tr.save(save_trajectory)
    _print(out, as_json, f"jump to {height} m ({method})")
    if tr.diverged:
        _diverged(tr)


# ---------------------------------------------------------------- render
RENDER_SUFFIXES = (".mp4", ".gif", ".png")


def _size(text: str | None, default: tuple[int, int]) -> tuple[int, int]:
    if text is None:
        return default
    w, sep, h = text.lower().partition("x")
    if not (sep and w.isdigit() and h.isdigit()):
        raise InputError(f"--size must be WIDTHxHEIGHT in pixels, e.g. 640x480, got {text!r}")
    return int(w), int(h)


@cli.command()
@click.option("--height", type=float, required=True, help="Desired wheel clearance (m).")
@_plan_options
@click.option("--robot", "robot_file", type=str, default=None)
@click.option(
    "--out",
    required=True,
    type=click.Path(dir_okay=False),
    help="Video (.mp4, .gif) or afterimage (.png) to write.",
)
@click.option("--fps", type=int, default=30, show_default=True, help="Video frames per second.")
@click.option(
    "--speed",
    type=float,
    default=1.0,
    show_default=True,
    help="Video playback rate (0.25: four times slower than real time).",
)
@click.option(
    "--size",
    type=str,
    default=None,
    help="WIDTHxHEIGHT in pixels (default: 640x480 video, 1600x800 afterimage).",
)
@click.option("--poses", type=int, default=12, show_default=True, help="Afterimage: poses shown.")
@click.option(
    "--spread",
    type=float,
    default=None,
    help="Afterimage: horizontal offset between poses (m); 0 overlays them in place "
    "(default: half the robot's length).",
)
def render(height, method, model, stiffness, plan_file, robot_file, out, fps, speed, size, poses, spread):
    """Render a jump headless: a video (.mp4, .gif) or a stroboscopic afterimage (.png)."""
    import time

    from wheeljump import render as render_mod

    suffix = Path(out).suffix.lower()
    if suffix not in RENDER_SUFFIXES:
        raise InputError(f"--out must end in {', '.join(RENDER_SUFFIXES)} (video or afterimage), got {out!r}")
    from wheeljump.files import check_writable

    check_writable(out, "--out")
    _size(size, (0, 0))
    render_mod.gl_backend()  # no OpenGL backend (or a bad MUJOCO_GL) fails here, in one line
    from wheeljump import plans  # imports mujoco, which rejects a bad MUJOCO_GL with a traceback

    spec = _spec(robot_file)
    plans.check_height(spec, height)
    _positive("--stiffness", stiffness, 0.0, 1e6, "N/m")
    plan = _jump_plan(spec, height, method, model, stiffness, plan_file)
    t0 = time.perf_counter()
    if suffix == ".png":
        w, h = _size(size, (1600, 800))
        render_mod.render_afterimage(spec, plan, None, out, width=w, height=h, n_poses=poses, spread=spread)
    else:
        w, h = _size(size, (640, 480))
        render_mod.render_video(spec, plan, None, out, fps=fps, width=w, height=h, speed=speed)
    click.echo(f"wrote {out} ({time.perf_counter() - t0:.1f} s, {render_mod.gl_backend()})")


# ---------------------------------------------------------------- plot
@cli.group()
def plot() -> None:
    """Figures."""


@plot.command("trajectory")
@click.argument("file", type=str)
@click.option("--out", required=True, type=click.Path(dir_okay=False), help="PNG to write.")
def plot_trajectory(file: str, out: str) -> None:
    """Wheel and body height, knee torque and angle over time, phases shaded."""
    from wheeljump.files import check_writable

    if Path(out).suffix.lower() != ".png":
        raise InputError(f"--out must be a .png file, got {out!r}")
    check_writable(out, "--out")
    p = Path(file)
    if not p.is_file():
        raise InputError(f"trajectory file not found: {p}")
    from wheeljump import report
    from wheeljump.trajectory import Trajectory

    try:
        tr = Trajectory.load(p)
    except Exception:
        raise InputError(
            f"{p} is not a wheeljump trajectory (.csv or .npz from `jump --save-trajectory`)"
        ) from None
    report.plot_trajectory(tr, out)
    click.echo(f"wrote {out}")


# ---------------------------------------------------------------- library
@cli.group("library")
def library_group() -> None:
    """Jump parameter library: BOTP per height, any height in between."""


@library_group.command("build")
@click.option(
    "--heights",
    type=str,
    default="0.15:0.50:0.05",
    show_default=True,
    help="start:stop:step (m, stop included) or a comma list.",
)
@click.option("--trials", type=int, default=100, show_default=True, help="Budget per height.")
@click.option("--profile", type=str, default="sigmoid", show_default=True)
@click.option(
    "--workers", type=int, default=1, show_default=True, help="Heights optimized in parallel (processes)."
)
@click.option("--robot", "robot_file", type=str, default=None)
@click.option(
    "--storage",
    type=str,
    default=None,
    help="Optuna storage URL (default: sqlite:///wheeljump-studies.db here).",
)
@click.option("--seed", type=int, default=0, show_default=True)
@click.option(
    "--out",
    "out_file",
    required=True,
    type=click.Path(dir_okay=False),
    help="Library JSON to write (rewritten after every finished height).",
)
def library_build(heights, trials, profile, workers, robot_file, storage, seed, out_file):
    """Run BOTP per height (resumable; the same command resumes) and store the library."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from wheeljump import botp, library, profiles

    spec = _spec(robot_file)
    grid = library.parse_heights(heights)
    profiles.check_name(profile)
    settings = botp.Settings(profile=profile, trials=trials, seed=seed).check()
    storage = storage or botp.DEFAULT_STORAGE
    bar = Progress(
        TextColumn("[bold]library"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("trials, {task.fields[heights]} heights done"),
        TimeElapsedColumn(),
        console=Console(stderr=True),
    )
    with bar:
        task = bar.add_task("library", total=trials * len(grid), heights=f"0/{len(grid)}")

        def show(p: library.BuildProgress) -> None:
            bar.update(task, completed=p.trials_done, heights=f"{p.heights_done}/{p.heights}")

        lib, interrupted = library.build(spec, grid, settings, storage, out_file, workers, show)
    rows = [
        {
            "height": e.height,
            "height_error": e.metrics["height_error"],
            "energy": e.metrics["energy"],
            "n_trials": e.n_trials,
        }
        for e in lib.entries
    ]
    _table(rows, f"library {out_file} ({len(lib.entries)}/{len(grid)} heights)")
    if interrupted:
        click.echo(
            f"interrupted; {len(lib.entries)} heights saved in {out_file}; resume with the same command",
            err=True,
        )
        sys.exit(130)


@library_group.command("check")
@click.argument("library_file", type=str)
@click.option("--robot", "robot_file", type=str, default=None)
@click.option("--json", "as_json", is_flag=True)
def library_check(library_file, robot_file, as_json):
    """Jump at the heights between the grid points with interpolated plans."""
    from wheeljump import library

    spec = _spec(robot_file)
    lib = library.load(library_file, spec)
    if len(lib.entries) < 2:
        raise InputError(
            f"library {library_file} has {len(lib.entries)} height; checking "
            f"between grid points needs at least 2"
        )
    rows = library.check(spec, lib)
    if as_json:
        click.echo(json.dumps(rows, indent=2))
    else:
        _table(rows, f"between the grid heights of {library_file}")


def _table(rows: list[dict], title: str) -> None:
    table = Table(title=title)
    for k in rows[0] if rows else ():
        table.add_column(k, justify="right")
    for r in rows:
        table.add_row(
            *(
                f"{100 * v:+.3f} %" if k == "height_error" else f"{v:.4g}" if isinstance(v, float) else str(v)
                for k, v in r.items()
            )
        )
    console.print(table)


# ---------------------------------------------------------------- reproduce
@cli.command()
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default="reproduction",
    show_default=True,
    help="Folder for the report, figures, studies and library.",
)
@click.option("--quick", is_flag=True, help="3 heights, 60 trials each (a few minutes).")
@click.option(
    "--workers", type=int, default=1, show_default=True, help="Heights optimized in parallel (processes)."
)
def reproduce(out_dir, quick, workers):
    """Regenerate the paper's results (table, figures, report.md/.html); resumable."""
    from wheeljump import reproduce as rep

    if not isinstance(workers, int) or not 1 <= workers <= 64:
        raise InputError(f"--workers must be an integer in [1, 64], got {workers}")
    res = rep.reproduce(out_dir, quick, workers, lambda msg: click.echo(msg, err=True))
    if res.get("interrupted"):
        click.echo(f"interrupted; run the same command to resume (studies in {out_dir})", err=True)
        sys.exit(130)
    head = res["headline"]
    click.echo(
        f"wrote {out_dir}/report.md and report.html in {res['wall_time_s'] / 60:.1f} min: "
        f"height error reduction {100 * head['height_error_reduction']:.1f} % (paper "
        f"82.3 %), energy reduction {100 * head['energy_reduction']:.1f} % (paper 26.9 %), "
        f"mean trials to 0.5 % {head['mean_trials_to_tolerance']} (paper: about 40 to "
        f"converge)"
    )


# ---------------------------------------------------------------- robustness
@cli.command()
@click.option("--height", type=float, required=True, help="Desired wheel clearance (m).")
@click.option(
    "--method",
    type=click.Choice(["wjbd", "velocity", "botp"]),
    default=None,
    help="Plan to replay (default: botp with --plan/--library/--study, else wjbd).",
)
@click.option("--plan", "plan_file", type=str, default=None, help="Plan JSON (BOTP).")
@click.option("--library", "library_file", type=str, default=None, help="Jump parameter library.")
@click.option("--study", type=str, default=None, help="Stored study (its best plan).")
@click.option("--storage", type=str, default=None, help="Storage URL of --study.")
@click.option(
    "--perturb",
    type=float,
    default=0.2,
    show_default=True,
    help="Perturbation scale (0.2: masses +-20 %, links +-2 %, ...; 0: nominal).",
)
@click.option(
    "--perturbations",
    "pert_file",
    type=str,
    default=None,
    help="TOML of perturbation ranges (field = [low, high]) at scale 0.2.",
)
@click.option("--samples", type=int, default=100, show_default=True, help="Perturbed robots.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the robots.")
@click.option("--workers", type=int, default=None, help="Processes for the episodes (default: every core).")
@click.option(
    "--open-loop",
    is_flag=True,
    help="Cut the push at the nominal robot's cut time, not on the measured speed.",
)
@click.option("--robot", "robot_file", type=str, default=None)
@click.option("--json", "as_json", is_flag=True)
def robustness(
    height,
    method,
    plan_file,
    library_file,
    study,
    storage,
    perturb,
    pert_file,
    samples,
    seed,
    workers,
    open_loop,
    robot_file,
    as_json,
):
    """Replay a plan on randomly perturbed robots: the spread of its height error."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from wheeljump import plans
    from wheeljump import robustness as rb

    spec = _spec(robot_file)
    plans.check_height(spec, height)
    pert = (rb.load(pert_file) if pert_file else rb.Perturbation()).scaled(perturb)
    if workers is None:
        workers = rb.default_workers()
    plan = _jump_plan(
        spec, height, method, "refined", plans.DEFAULT_STIFFNESS, plan_file, study, storage, library_file
    )
    method = plans.pick_method(method, plan_file, study, library_file)
    cfg = plan.config
    bar = Progress(
        TextColumn(f"[bold]robustness {height:g} m {method}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=Console(stderr=True),
        transient=as_json,
    )
    with bar:
        task = bar.add_task("episodes", total=samples)
        rep = rb.evaluate(
            spec,
            plan,
            cfg,
            height,
            pert,
            samples,
            seed,
            workers,
            open_loop,
            lambda n: bar.update(task, completed=n),
        )
    s = rep.summary
    if as_json:
        click.echo(
            json.dumps(
                {
                    "height": height,
                    "method": method,
                    "perturb": perturb,
                    "perturbations": pert.as_dict(),
                    "samples": samples,
                    "seed": seed,
                    "open_loop": open_loop,
                    **rep.as_dict(),
                },
                indent=2,
            )
        )
        return
    pct = lambda v: f"{100 * v:.2f} %"  # noqa: E731
    rows = {
        "nominal height_error": f"{100 * rep.nominal.height_error:+.3f} %",
        "median |height_error|": pct(s.median_abs_error),
        "p95 |height_error|": pct(s.p95_abs_error),
        "worst |height_error|": pct(s.worst_abs_error),
        "mean height_error (bias)": f"{100 * s.mean_error:+.2f} %",
        "std height_error (spread)": pct(s.std_error),
        "fall rate": f"{100 * s.fall_rate:.0f} % ({round(s.fall_rate * s.n)}/{s.n})",
        "energy": f"{s.energy_mean:.1f} J +- {s.energy_std:.1f} J (landed)",
    }
    if rep.open_loop_cut is not None:
        rows["open-loop cut"] = f"{1000 * rep.open_loop_cut:.2f} ms after push start"
    for reason, n in s.failures.items():
        rows[f"did not land: {reason}"] = str(n)
    loop = "open loop" if open_loop else "closed loop"
    _print(
        rows,
        False,
        f"{method} plan for {height:g} m on {samples} robots at perturbation "
        f"{perturb:g} ({loop}, seed {seed})",
    )


# ---------------------------------------------------------------- optimize
@cli.command()
@click.option("--height", type=float, required=True, help="Desired wheel clearance (m).")
@click.option(
    "--trials",
    type=int,
    default=100,
    show_default=True,
    help="Budget: finished trials in the study (a resumed study counts its own).",
)
@click.option(
    "--profile",
    type=str,
    default="sigmoid",
    show_default=True,
    help="Torque profile family: sigmoid or spline.",
)
@click.option("--robot", "robot_file", type=str, default=None)
@click.option(
    "--storage",
    type=str,
    default=None,
    help="Optuna storage URL (default: sqlite:///wheeljump-studies.db here).",
)
@click.option(
    "--study",
    "study",
    type=str,
    default=None,
    help="Study name (default: from the robot hash, profile and height).",
)
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--workers", type=int, default=1, show_default=True, help="Worker processes sharing the study.")
@click.option("--resume", is_flag=True, help="Continue the stored study.")
@click.option(
    "--join",
    is_flag=True,
    help="Create the study, or continue it if another process made it: the same "
    "command on many machines shares one study (see the README).",
)
@click.option(
    "--patience",
    type=int,
    default=None,
    help="Early stop after this many trials without improvement (0: never).",
)
@click.option(
    "--robust", is_flag=True, help="Robust BOTP: each trial's objective is the mean over perturbed robots."
)
@click.option(
    "--robust-samples",
    type=int,
    default=None,
    help="Perturbed robots per trial with --robust (default 6; the same for every trial, from --seed).",
)
@click.option(
    "--perturb", type=float, default=None, help="Perturbation scale of the --robust robots (default 0.2)."
)
@click.option(
    "--out", "out_file", type=click.Path(dir_okay=False), default=None, help="Write the best plan as JSON."
)
@click.option("--json", "as_json", is_flag=True)
def optimize(
    height,
    trials,
    profile,
    robot_file,
    storage,
    study,
    seed,
    workers,
    resume,
    join,
    patience,
    robust,
    robust_samples,
    perturb,
    out_file,
    as_json,
):
    """BOTP: Bayesian optimization of the take-off plan for one height."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from wheeljump import botp, plans, profiles
    from wheeljump.files import check_writable

    if out_file:
        check_writable(out_file, "--out")
    spec = _spec(robot_file)
    plans.check_height(spec, height)
    profiles.check_name(profile)
    settings = botp.Settings(profile=profile, trials=trials, seed=seed)
    if patience is not None:
        if patience < 0:
            raise InputError(f"--patience must be >= 0 trials, got {patience}")
        settings = botp.Settings(profile=profile, trials=trials, seed=seed, patience=patience)
    if not robust and (robust_samples is not None or perturb is not None):
        raise InputError("--robust-samples and --perturb set up a robust study; add --robust")
    if robust:
        k = botp.DEFAULT_ROBUST_SAMPLES if robust_samples is None else robust_samples
        if k < 1:
            raise InputError(f"--robust-samples must be an integer in [1, 1000], got {k}")
        settings = botp.Settings(
            profile=profile,
            trials=trials,
            seed=seed,
            patience=settings.patience,
            robust_samples=k,
            perturb=settings.perturb if perturb is None else perturb,
        )
    settings.check()
    storage = storage or botp.DEFAULT_STORAGE
    name = botp.prepare(spec, height, settings, storage, study, resume, workers, join)
    bar = Progress(
        TextColumn("[bold]BOTP {task.fields[h]} m"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("best error {task.fields[err]}  energy {task.fields[energy]}"),
        TimeElapsedColumn(),
        console=Console(stderr=True),
        transient=as_json,
    )
    with bar:
        task = bar.add_task("botp", total=trials, h=f"{height:g}", err="-", energy="-")

        def show(p: botp.Progress) -> None:
            err = "-" if p.best_error is None else f"{100 * p.best_error:+.3f} %"
            energy = "-" if p.best_energy is None else f"{p.best_energy:.1f} J"
            bar.update(task, completed=min(p.done, trials), err=err, energy=energy)

        res = botp.run(spec, height, settings, storage, name, workers, show)
    resume_cmd = (
        f"wheeljump optimize --height {height:g} --trials {trials} --profile {profile} "
        f"--storage {storage} --study {res.study} --resume"
        + (f" --robot {robot_file}" if robot_file else "")
        + (
            f" --seed {seed} --robust --robust-samples {settings.robust_samples} "
            f"--perturb {settings.perturb:g}"
            if robust
            else ""
        )
    )
    if res.params is None or res.metrics is None:
        click.echo(
            f"error: no feasible trial in {res.n_trials} finished trials; continue with: {resume_cmd}",
            err=True,
        )
        sys.exit(130 if res.interrupted else 3)
    if out_file:
        extra = {"study": res.study, "storage": storage, "metrics": res.metrics.as_dict()}
        if res.robust is not None:
            extra["robust"] = res.robust
        plans.save_plan(out_file, spec, height, res.params, extra)
    out = {
        "method": "botp",
        **res.metrics.as_dict(),
        "params": res.params.as_dict(),
        "profile": profile,
        "n_trials": res.n_trials,
        "trial_of_best": res.trial_of_best,
        "trials_to_tolerance": res.trials_to_tolerance,
        "wall_time": res.wall_time,
        "study": res.study,
        "storage": storage,
    }
    if res.robust is not None:
        out["robust"] = {k: v for k, v in res.robust.items() if k != "errors"} if not as_json else res.robust
    _print(out, as_json, f"BOTP jump to {height} m")
    if res.interrupted:
        click.echo(f"interrupted after {res.n_trials} finished trials; resume with: {resume_cmd}", err=True)
        sys.exit(130)


def _usage_line(e: click.ClickException) -> str:
    """Click's message in one line, with the option's help and where to read more."""
    msg = " ".join(e.format_message().split())
    param = getattr(e, "param", None)
    if param is not None and getattr(param, "help", None) and param.opts:
        text = " ".join(param.help.split())
        msg = f"{msg.rstrip('.')}; {param.opts[0]}: {text[0].lower()}{text[1:]}"
    ctx = getattr(e, "ctx", None)
    if ctx is not None:
        path = ctx.command_path
    else:  # click's parser raises some errors without a context: follow the words typed
        cmd: click.Command = cli
        words = ["wheeljump"]
        for word in sys.argv[1:]:
            if not isinstance(cmd, click.Group) or word not in cmd.commands:
                break
            cmd = cmd.commands[word]
            words.append(word)
        path = " ".join(words)
    return f"{msg.rstrip('.')} (see '{path} --help')"


_NO_ARGS = getattr(click.exceptions, "NoArgsIsHelpError", ())  # click >= 8.2


def main() -> None:
    """Entry point: every user error becomes one line on stderr and a non-zero exit."""
    try:
        cli.main(prog_name="wheeljump", standalone_mode=False)
    except InputError as e:
        click.echo(f"error: {e}", err=True)
        sys.exit(e.exit_code)
    except click.exceptions.Abort:
        click.echo("interrupted", err=True)
        sys.exit(130)
    except _NO_ARGS as e:  # `wheeljump` or `wheeljump robot` alone: the help, as asked
        click.echo(e.ctx.get_help())
        sys.exit(0)
    except click.ClickException as e:
        click.echo(f"error: {_usage_line(e)}", err=True)
        sys.exit(EXIT_INPUT)
    except KeyboardInterrupt:
        click.echo("interrupted", err=True)
        sys.exit(130)


if __name__ == "__main__":
    main()
