"""``wheeljump library``: build a jump parameter library (BOTP per height, continued from
height to height) and check it densely between its grid heights."""

from __future__ import annotations

import math
import sys

import click
from rich.console import Console
from rich.table import Table

from wheeljump.cli._common import console, robot_spec
from wheeljump.errors import InputError
from wheeljump.files import dumps_json


@click.group("library")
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
    "--speeds",
    type=str,
    default=None,
    help="Rolling speeds (m/s, start:stop:step or a comma list): store the take-off paths of "
    "moving jumps at every height and speed (then the landing is hard: see --landing).",
)
@click.option(
    "--landing",
    type=click.Choice(["hard", "soft"]),
    default=None,
    help="soft (the default): then BOTP of a soft landing (laws.SoftLanding, botp.optimize_landing) "
    "per height, interpolated between them; hard: the compliant "
    "landing. With --speeds only hard (the default there): a soft landing plans its "
    "touchdown on flat ground, and a rolling jump lands on a step's top.",
)
@click.option(
    "--out",
    "out_file",
    required=True,
    type=click.Path(dir_okay=False),
    help="Library JSON to write (rewritten after every finished height).",
)
def library_build(heights, trials, profile, workers, robot_file, storage, seed, speeds, landing, out_file):
    """Run BOTP per height (resumable; the same command resumes) and store the library;
    then, with a soft landing (the default without --speeds), BOTP of each height's landing."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from wheeljump import botp, library, motion, profiles

    spec = robot_spec(robot_file)
    grid = library.parse_heights(heights)
    speed_grid = None
    if speeds is not None:
        speed_grid = library.parse_heights(speeds, "--speeds", "speeds in m/s", lowest=0.0)
        for v in speed_grid:
            motion.check_speed(v, "--speeds")
        if landing == "soft":
            raise InputError(
                "--landing soft cannot go with --speeds: a soft landing plans its touchdown on "
                "flat ground and a rolling jump lands on a step's top; leave out --landing (hard)"
            )
    landing = landing or ("hard" if speed_grid is not None else "soft")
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

        previous = library.load_previous(out_file, spec) if landing == "soft" else None
        lib, interrupted = library.build(spec, grid, settings, storage, out_file, workers, show)
    if landing == "soft" and not interrupted and len(lib.entries) == len(grid):
        with Console(stderr=True).status("BOTP of the landings", spinner="dots"):
            lib, rep = library.build_landings(spec, lib, seed=seed, previous=previous, out=out_file)
        library.save(out_file, lib)
        click.echo(
            f"soft landings: {rep.soft}/{len(grid)} heights ({rep.simulations} simulations, "
            f"{rep.kept} heights kept from {out_file}); {rep.hard} land hard (no feasible soft landing)"
        )
    if speed_grid is not None and not interrupted and len(lib.entries) == len(grid):
        lib, n = library.build_runs(spec, lib, speed_grid)
        library.save(out_file, lib)
        click.echo(f"rolling runs: {len(grid)} heights x {len(speed_grid)} speeds ({n} simulations)")
    rows = [
        {
            "height": e.height,
            "height_error": e.metrics["height_error"],
            "energy": e.metrics["energy"],
            "landing_peak_force_bw": e.metrics.get("landing_peak_force_bw", math.nan),
            "n_trials": e.n_trials,
        }
        for e in lib.entries
    ]
    _table(rows, f"library {out_file} ({len(lib.entries)}/{len(grid)} heights)")
    if lib.simulations:
        click.echo(f"simulations: {lib.simulations} (trials, replays, calibration and landing trials)")
    if interrupted:
        click.echo(
            f"interrupted; {len(lib.entries)} heights saved in {out_file}; resume with the same command",
            err=True,
        )
        sys.exit(130)


@library_group.command("check")
@click.argument("library_file", type=str)
@click.option(
    "--heights",
    type=str,
    default=None,
    help="start:stop:step (m) or a comma list [default: every 2.5 mm over the library's range].",
)
@click.option("--robot", "robot_file", type=str, default=None)
@click.option("--json", "as_json", is_flag=True)
def library_check(library_file, heights, robot_file, as_json):
    """Jump at heights between the grid points with interpolated plans: per-height errors,
    then median, p95 and worst |height error|, the energy's monotonicity in height and the
    landings' worst peak ground force and bounces."""
    from wheeljump import library

    spec = robot_spec(robot_file)
    lib = library.load(library_file, spec)
    if len(lib.entries) < 2:
        raise InputError(
            f"library {library_file} has {len(lib.entries)} height; checking "
            f"between grid points needs at least 2"
        )
    grid = library.dense_heights(lib) if heights is None else library.parse_heights(heights)
    for h in grid:
        lib.check_height(h)
    rows = library.check(spec, lib, grid)
    s = library.summary(rows)
    if as_json:
        click.echo(dumps_json({"rows": rows, "summary": s}, indent=2))
        return
    _table(rows, f"interpolated jumps of {library_file}")
    click.echo(
        f"{s['heights']} heights, {s['landed']} landed, {s['recontacts']} re-contacts; "
        f"|height error| median {100 * s['median_abs_error']:.3f} %, "
        f"p95 {100 * s['p95_abs_error']:.3f} %, worst {100 * s['worst_abs_error']:.3f} % "
        f"(at {s['worst_height']:.4f} m); energy's largest fall with height "
        f"{100 * s['energy_drop']:.2f} % ({'' if s['energy_monotone'] else 'not '}monotone "
        f"within {100 * library.ENERGY_DROP_TOLERANCE:g} %); landings: worst peak ground force "
        f"{s['worst_landing_peak_force_bw']:.2f} body weights, {s['landing_bounces']} bounces"
    )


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
