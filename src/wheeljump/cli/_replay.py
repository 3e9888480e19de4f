"""``wheeljump reproduce`` (the paper's results) and ``wheeljump robustness`` (a plan
replayed on perturbed robots)."""

from __future__ import annotations

import sys

import click
from rich.console import Console

from wheeljump.cli._common import jump_plan, print_result, robot_spec
from wheeljump.errors import InputError
from wheeljump.files import dumps_json


@click.command()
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
@click.command()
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

    from wheeljump import planning, reach
    from wheeljump import robustness as rb

    spec = robot_spec(robot_file)
    reach.check_height(spec, height)
    pert = (rb.load(pert_file) if pert_file else rb.Perturbation()).scaled(perturb)
    if workers is None:
        workers = rb.default_workers()
    plan = jump_plan(spec, height, method, "refined", None, plan_file, study, storage, library_file)
    method = planning.pick_method(method, plan_file, study, library_file)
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
            dumps_json(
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
        "worst knee command step": f"{s.worst_torque_step:.2f} N·m/ms (landed, push to touchdown)",
    }
    if rep.open_loop_cut is not None:
        rows["open-loop cut"] = f"{1000 * rep.open_loop_cut:.2f} ms after push start"
    for reason, n in s.failures.items():
        rows[f"did not land: {reason}"] = str(n)
    loop = "open loop" if open_loop else "closed loop"
    print_result(
        rows,
        False,
        f"{method} plan for {height:g} m on {samples} robots at perturbation "
        f"{perturb:g} ({loop}, seed {seed})",
    )
