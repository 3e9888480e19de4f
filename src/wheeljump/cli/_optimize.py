"""``wheeljump optimize``: BOTP for one height, with a progress bar and a resume command."""

from __future__ import annotations

import sys
from contextlib import nullcontext

import click
from rich.console import Console

from wheeljump.cli._common import print_result, robot_spec
from wheeljump.errors import InputError


@click.command()
@click.option(
    "--height",
    type=float,
    default=None,
    help="Desired wheel clearance (m) [default: the middle of the robot's reachable range].",
)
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
    "--robust",
    is_flag=True,
    help="Robust BOTP: each trial's objective is the mean over perturbed robots; it starts from "
    "the nominal study's answer (run first) and also searches the flight's tracking carry.",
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
    "--landing",
    type=click.Choice(["hard", "soft"]),
    default="soft",
    show_default=True,
    help="soft: then optimize a velocity-matched, force-shaped landing for the best take-off "
    "(stored in the plan); hard: the compliant landing (landing length = squat length).",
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
    landing,
    out_file,
    as_json,
):
    """BOTP: Bayesian optimization of the take-off plan for one height."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from wheeljump import botp, plans, profiles, reach
    from wheeljump.files import check_writable

    if out_file:
        check_writable(out_file, "--out")
    spec = robot_spec(robot_file)
    height = reach.default_height(spec) if height is None else reach.check_height(spec, height)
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
    with (
        Console(stderr=True).status("BOTP: the nominal study first (the robust one starts from its answer)")
        if robust and not resume and not as_json
        else nullcontext()
    ):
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
    params, m, landing_out = res.params, res.metrics, None
    if landing == "soft":
        with (
            Console(stderr=True).status("BOTP of the landing", spinner="dots")
            if not as_json
            else nullcontext()
        ):
            # a robust study's landing lands on its robots too (the worst of them and the nominal)
            robots = botp.landing_robots(spec, settings)
            soft = botp.optimize_landing(spec, height, params, seed=seed, robots=robots)
        if soft.params is None or soft.metrics is None:
            click.echo(
                f"warning: no feasible soft landing in {soft.n_trials} trials; the plan lands hard", err=True
            )
        else:
            landing_out = {"trials": soft.n_trials, "hard_peak_force_bw": m.landing_peak_force_bw}
            if soft.retimed:  # every soft landing moved the height: the take-off put back on it
                landing_out["retimed_takeoff"] = soft.retimed
            params, m = soft.params, soft.metrics
    if out_file:
        extra = {"study": res.study, "storage": storage, "metrics": m.as_dict()}
        if res.robust is not None:
            extra["robust"] = res.robust
        plans.save_plan(out_file, spec, height, params, extra)
    out = {
        "method": "botp",
        **m.as_dict(),
        "params": params.as_dict(),
        "profile": profile,
        "n_trials": res.n_trials,
        "trial_of_best": res.trial_of_best,
        "trials_to_tolerance": res.trials_to_tolerance,
        "wall_time": res.wall_time,
        "study": res.study,
        "storage": storage,
    }
    if res.reserve_sims:  # the answer's tuck moved up to the trim's floor (see botp.Result)
        out["reserve_sims"] = res.reserve_sims
    if landing_out is not None:
        out["landing"] = landing_out
    if res.robust is not None:
        out["robust"] = {k: v for k, v in res.robust.items() if k != "errors"} if not as_json else res.robust
    print_result(out, as_json, f"BOTP jump to {height} m")
    if res.interrupted:
        click.echo(f"interrupted after {res.n_trials} finished trials; resume with: {resume_cmd}", err=True)
        sys.exit(130)
