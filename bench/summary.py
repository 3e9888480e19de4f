"""BENCHMARKS.md from the JSON in bench/results/ (full runs) and bench/results/quick/."""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from wheeljump.files import write_text_atomic

TARGET_EPISODES_PER_S = 50.0  # target: full jump episodes per second per core
TARGET_LOOP_RATIO = 1.5  # target: at most this episode time / raw mj_step time


def _load(path: Path) -> dict[str, Any] | None:
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None


def _pct(x: float | None, digits: int = 3) -> str:
    return "-" if x is None else f"{100 * x:.{digits}f}"


def _num(x: float | None, fmt: str = ".1f") -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, fmt)


def _table(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join(" --- " for _ in head) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _made_by(log: dict[str, Any], name: str, data: dict[str, Any] | None) -> str:
    entry = log.get(name)
    if entry:
        return (
            f"Made by `{entry['command']}` (runs `{entry['script'].strip()}`) in "
            f"{entry['seconds'] / 60:.1f} min, finished {entry['finished']}."
        )
    return f"Made by `{data.get('command', '?')}`." if data else ""


# ---------------------------------------------------------------- the four sections
def episodes(d: dict[str, Any]) -> str:
    rows = []
    for name, e in d["episodes"].items():
        rows.append(
            [
                name.replace("_0.3", ""),
                str(e["steps"]),
                f"{e['wall_ms_median']:.1f}",
                f"{e['episodes_per_s']:.1f}",
                f"{e['control_steps_per_s']:,.0f}",
                f"{e['mj_step_replay_ms']:.1f}",
                f"{e['raw_steps_per_s']:,.0f}",
                f"{e['loop_cost_ratio']:.2f}",
                f"{e['cpu_ms_median']:.1f}",
                f"{e['episodes_per_cpu_s']:.1f}",
                f"{e['loop_cost_ratio_cpu']:.2f}",
            ]
        )
    out = [
        _table(
            [
                "plan (0.3 m)",
                "1 ms steps",
                "episode ms (wall, median)",
                "episodes/s",
                "control steps/s",
                "raw mj_step ms",
                "raw steps/s",
                "episode / raw",
                "episode ms (CPU)",
                "episodes per CPU s",
                "episode / raw (CPU)",
            ],
            rows,
        )
    ]
    g, p = d["growth"], d["parallel"]
    out.append(
        f"\nGrowth, {g['episodes']} W-JBD episodes in one process: median "
        f"{g['first_ms']:.1f} ms per episode over the first {g['window']}, "
        f"{g['middle_ms']:.1f} ms in the middle, {g['last_ms']:.1f} ms over the last "
        f"{g['window']} (last / first {g['last_over_first']:.2f}); resident memory "
        f"{_num(g['rss_mb_start'])} -> {_num(g['rss_mb_end'])} MB."
    )
    out.append(
        f"\nProcesses, {p['episodes_per_worker']} W-JBD episodes each: 1 process "
        f"{p['episodes_per_s_1_process']:.1f} episodes/s, 2 processes "
        f"{p['episodes_per_s_2_processes']:.1f} episodes/s together "
        f"(x{p['speedup_2_over_1']:.2f})."
    )
    best = max(e["episodes_per_cpu_s"] for e in d["episodes"].values())
    ratio = min(e["loop_cost_ratio_cpu"] for e in d["episodes"].values())
    out.append(
        f"\nTargets: >= {TARGET_EPISODES_PER_S:.0f} episodes/s per core: "
        f"{'met' if best >= TARGET_EPISODES_PER_S else 'missed'} (best {best:.1f} per "
        f"CPU second); control-loop cost <= {TARGET_LOOP_RATIO}x raw stepping: "
        f"{'met' if ratio <= TARGET_LOOP_RATIO else 'missed'} (best {ratio:.2f}x by CPU "
        f"time). "
        f"Load average {d['load_average_start_end'][0]:.1f} -> "
        f"{d['load_average_start_end'][1]:.1f} during the run."
    )
    return "\n".join(out)


def _trials(cell: dict[str, Any], budget: int) -> str:
    def one(v):
        return f">{budget}" if v is None else f"{v:g}"

    if cell["reached"] == 0:
        return f">{budget}"
    lo = one(cell["min"])
    hi = one(cell["max"])
    spread = lo if lo == hi else f"{lo}-{hi}"
    return f"{one(cell['median'])} [{spread}]"


def optimizers(d: dict[str, Any]) -> str:
    budget, names = d["trials"], d["optimizers"]
    ordered = [r for r in d["rows"] if r["height"] is not None]
    if len(d["heights"]) > 1:  # the pooled rows, after the per-height ones
        ordered += [r for r in d["rows"] if r["height"] is None]
    rows, last = [], None
    for r in ordered:
        pooled = r["height"] is None
        label = f"{r['optimizer']} (pooled)" if pooled else names[r["optimizer"]]
        t5, t2 = r["trials_to_0.5%"], r["trials_to_0.2%"]
        rows.append(
            [
                label if label != last else "",
                "all" if pooled else f"{r['height']:.2f}",
                f"{_trials(t5, budget)} ({t5['reached']}/{r['seeds']})",
                f"{_trials(t2, budget)} ({t2['reached']}/{r['seeds']})",
                f"{_pct(r['abs_error_median'])} ({_pct(r['abs_error_max'])})",
                _num(r["energy_J_median"]),
                _num(r["wall_s_median"]),
                _num(r["overhead_ms_median"], ".0f"),
                f"{100 * r['feasible_fraction']:.0f}",
            ]
        )
        last = label
    out = (
        []
        if d.get("complete", True)
        else [
            f"**Partial**: {len(d['runs'])} of {len(d['heights']) * len(d['optimizers']) * d['seeds']} "
            "runs so far.\n"
        ]
    )
    out += [
        _table(
            [
                "optimizer",
                "h (m)",
                "trials to 0.5 % median [min-max] (runs reaching)",
                "trials to 0.2 %",
                "final abs error % median (max)",
                "energy J (median)",
                "wall s (median)",
                "overhead ms/trial",
                "feasible trials %",
            ],
            rows,
        )
    ]
    pooled = {r["optimizer"]: r for r in d["rows"] if r["height"] is None}
    ours = pooled.get("botp")
    if ours is not None and len(pooled) > 1:
        m_ours = ours["trials_to_0.5%"]["median"]
        lines = []
        for name, r in pooled.items():
            m = r["trials_to_0.5%"]["median"]
            if name == "botp" or m_ours is None:
                continue
            ratio = f">= {(budget + 1) / m_ours:.1f}x" if m is None else f"{m / m_ours:.1f}x"
            lines.append(f"{name} {f'>{budget}' if m is None else f'{m:g}'} ({ratio})")
        out.append(
            f"\nMedian trials to 0.5 % over all {len(d['heights'])} heights x "
            f"{d['seeds']} seeds of each optimizer, and peer / botp from the same run: botp "
            f"{_num(m_ours, 'g')}; " + "; ".join(lines) + "."
        )
        out.append("\n" + _targets(d))
    raised = sum(r.get("alpha_raised", 0) for r in d["runs"])
    load = d.get("load_average_start_end", [math.nan, math.nan])
    out.append(
        f"\nAdvisor's GP fit needed its jitter raised {raised} time(s) in this run "
        f"(near-duplicate points). Whole run {d['total_s'] / 60:.1f} min; load average "
        f"{load[0]:.1f} at its start, {load[1]:.1f} at its end."
    )
    return "\n".join(out)


def _targets(d: dict[str, Any]) -> str:
    """The optimizer targets (BOTP reaches 0.5 % in fewer median trials than every peer, and
    in at most half Advisor's), judged per height and pooled, from the same run."""
    inf = math.inf

    def med(name: str, h: float | None) -> float:
        r = next((r for r in d["rows"] if r["optimizer"] == name and r["height"] == h), None)
        m = None if r is None else r["trials_to_0.5%"]["median"]
        return inf if m is None else m

    peers = [n for n in d["optimizers"] if n != "botp"]
    scopes = [*d["heights"], None]
    fewer = [h for h in scopes if all(med("botp", h) < med(p, h) for p in peers)]
    twice = [h for h in scopes if med("botp", h) < inf and 2 * med("botp", h) <= med("advisor", h)]

    def where(hs: list) -> str:
        return ", ".join("pooled" if h is None else f"{h:.2f} m" for h in hs) or "nowhere"

    ok1, ok2 = len(fewer) == len(scopes), len(twice) == len(scopes)
    return (
        f"Targets: BOTP reaches 0.5 % in fewer median trials than every peer: "
        f"{'met' if ok1 else 'missed'} (holds at {where(fewer)}); at least 2x fewer than "
        f"Advisor as it ran: {'met' if ok2 else 'missed'} (holds at {where(twice)})."
    )


def accuracy(d: dict[str, Any]) -> str:
    rows = []
    for r in d["heights"]:
        b, w, v = r["botp"], r["wjbd"], r["velocity"]
        rows.append(
            [
                f"{r['height']:.2f}",
                f"{100 * w['height_error']:+.2f}",
                f"{w['energy']:.1f}",
                f"{w['max_torque_step']:.1f}",
                f"{100 * v['height_error']:+.2f}",
                f"{v['energy']:.1f}",
                f"{100 * b['height_error']:+.3f}",
                f"{b['energy']:.1f}",
                f"{b['max_torque_step']:.2f}",
                f"{r['energy_vs_wjbd']:.2f}",
                f"{r['n_trials']} (#{r['trial_of_best']})",
            ]
        )
    out = [
        _table(
            [
                "h (m)",
                "W-JBD error %",
                "W-JBD energy J",
                "W-JBD max step N·m/ms",
                "velocity error %",
                "velocity energy J",
                "BOTP error %",
                "BOTP energy J",
                "BOTP max step N·m/ms",
                "energy BOTP / W-JBD",
                "BOTP trials (best)",
            ],
            rows,
        )
    ]
    seeds = d.get("seeds_at_0.3", [])
    if seeds:
        ttt = ", ".join(str(s["trials_to_tolerance"]) for s in seeds)
        out.append(
            f"\nBOTP trials to 0.5 % at 0.30 m, seeds 0-{len(seeds) - 1}: {ttt} "
            f"(median {d.get('median_trials_to_tolerance')})."
        )
    return "\n".join(out)


def botp_time(d: dict[str, Any]) -> str:
    return _table(
        ["trials", "wall s", "simulation s (ms/trial)", "optimizer s (ms/trial)", "best error %", "energy J"],
        [
            [
                str(d["trials"]),
                f"{d['wall_time_s']:.1f}",
                f"{d['simulation_s']:.1f} ({d['simulation_per_trial_ms']:.0f})",
                f"{d['optimizer_s']:.1f} ({d['optimizer_per_trial_ms']:.0f})",
                f"{100 * d['best_height_error']:+.3f}",
                f"{d['best_energy_J']:.1f}",
            ]
        ],
    )


SECTIONS: list[tuple[str, str, str, Callable[[dict[str, Any]], str], str]] = [
    (
        "episodes",
        "episode_time.json",
        "Simulation speed",
        episodes,
        "One full jump episode (stance, squat, push, flight, landing, recovery) of the "
        "default robot, `sim.jump`, against bare `mj_step` replaying the episode's recorded "
        "actuator inputs for the same simulated time (the ratio is the cost of the Python "
        "control loop), in one process on one core.",
    ),
    (
        "optimizers",
        "optimizers.json",
        "Optimizer efficiency",
        optimizers,
        "Every optimizer minimises the identical objective "
        "(`botp.evaluate(spec, h, params).objective`, feasibility `Evaluation.feasible`), "
        "sigmoid profile, the same budget of trials (100 in the full run), the default robot. "
        "Spread is over seeds. A run counts as reaching a threshold at its first feasible trial "
        "within it; `>100` = never within the budget (censored: medians count it as infinite). "
        "The `(pooled)` rows take all heights and seeds of an optimizer together. "
        "Final error and energy are of the run's answer (the rule of "
        "`botp.best_trial`: the feasible trial of least objective among those within 0.1 %, "
        "else among all feasible). Overhead = (wall - time inside `to_params` + `evaluate`) / "
        "trials; BOTP's also holds its SQLite storage and the replay of its answer, as shipped "
        "(the peers use in-memory studies or none). Everything runs single-threaded "
        "(`OMP_NUM_THREADS=1`, one BLAS thread).\n\n"
        "The optimizers (details in bench/optimizers.py): **botp** = `botp.optimize` as shipped "
        "(Optuna GPSampler with the constraints, take-off speed searched as `speed_ratio` around "
        "the refined W-JBD model's, two model-derived warm-start trials, height polish), early "
        "stop off; **botp-raw** = `Settings(narrowed=False)`: raw `takeoff_speed` in (1, 5) m/s, "
        "4 random starts, no warm start, the polish still on; **gp-raw** = also `polish=False`: "
        "GPSampler and the constraints alone; **advisor** = the paper's optimizer as it ran "
        "(Advisor 0.1.6's BayesianOptimization, written from its description since Advisor does "
        "not install: 25 uniform random trials, then a scikit-learn GP with a Matern 5/2 kernel "
        "of unit amplitude, `alpha` 1e-10 (no noise term), no output normalisation, raw parameter "
        "units, 25 restarts of the kernel fit, scored on 100,000 uniform random candidates; next "
        "point = argmin of mean + 5 std, the sign bug that shuns uncertain regions); "
        "**advisor-lcb** = the same with argmin of mean - 5 std; **tpe**, **cmaes**, **random** "
        "= Optuna's TPESampler (given the constraints), CmaEsSampler and RandomSampler with "
        "their defaults. All but botp search the full raw space "
        "`botp.search_space(spec, 'sigmoid', narrowed=False)` with no warm start. Advisor knew "
        "no constraints (the paper folded penalties into its objective): here an infeasible "
        "trial just returns the shared objective to Advisor, CMA-ES and random search, and only "
        "feasible trials count in the table for every optimizer.",
    ),
    (
        "accuracy",
        "botp_acceptance.json",
        "Accuracy and energy: W-JBD against BOTP",
        accuracy,
        "Per height: the W-JBD (virtual spring) and velocity baselines and BOTP "
        "(`wheeljump optimize` defaults, seed 0, early stop on) replayed: height error, knee "
        "energy (J, push start to touchdown), largest knee torque step.",
    ),
    (
        "botp_time",
        "botp_time.json",
        "BOTP wall time",
        botp_time,
        "One 100-trial BOTP run at 0.30 m, early stop off, into SQLite as "
        "`wheeljump optimize` does: simulation (W-JBD speed solve + episode) against the rest.",
    ),
]


def _machine(log: dict[str, Any]) -> str:
    m = log.get("machine", {})
    libs = ", ".join(f"{k} {v}" for k, v in m.get("libraries", {}).items())
    return (
        f"{m.get('cpu', '?')}, {m.get('cores', '?')} cores, {_num(m.get('memory_gib'))} GiB "
        f"({m.get('platform', '?')}); Python {m.get('python', '?')}; {libs}."
    )


def _section(fn: Callable[[dict[str, Any]], str], d: dict[str, Any] | None, name: str) -> str:
    if d is None:
        return f"(not run yet: `python -m bench --only {name}`)"
    try:
        return fn(d)
    except (KeyError, TypeError, IndexError):
        return f"(stored JSON of an older layout: re-run `python -m bench --only {name}`)"


def _same_as_full(results: Path, quick: Path) -> str:
    """How many quick optimizer runs found exactly what the full run's same seed found."""
    full, small = _load(results / "optimizers.json"), _load(quick / "optimizers.json")
    if not full or not small:
        return ""
    keys = ("trials_to_0.5%", "trials_to_0.2%", "best_height_error", "best_energy_J")
    index = {(r["optimizer"], r["height"], r["seed"]): r for r in full["runs"]}
    pairs = [(r, index.get((r["optimizer"], r["height"], r["seed"]))) for r in small["runs"]]
    pairs = [(a, b) for a, b in pairs if b is not None]
    same = sum(all(a[k] == b[k] for k in keys) for a, b in pairs)
    return (
        f"Of its {len(pairs)} optimizer runs, {same} found exactly what the full run found "
        "with the same optimizer, height and seed (trials to 0.5 % and 0.2 %, answer's "
        "error and energy): the searches are deterministic, only the times vary."
    )


def render(results: Path, quick: Path) -> str:
    log = _load(results / "run.json") or {}
    qlog = _load(quick / "run.json") or {}
    parts = [
        "# Benchmarks",
        "",
        "Written by `python -m bench` from the JSON in `bench/results/` (full runs) and "
        "`bench/results/quick/` (`python -m bench --quick`); do not edit by hand. "
        "Re-run one part with `python -m bench --only NAME`; `--summary` only rewrites "
        "this file.",
        "",
    ]
    parts.append(f"**Machine** (full runs): {_machine(log)}")
    parts.append("")
    parts.append(
        "**Noise**: the machine's 2 cores are shared with other work (the load "
        "average is recorded in each JSON), so wall times, rates and overheads can be "
        "off by a factor of 2-3 between runs; ratios within one table come from the "
        "same run. Trial counts, errors and energies do not depend on the load "
        "(every run is seeded and deterministic)."
    )
    full = sum(log[n]["seconds"] for n, *_ in SECTIONS if n in log)
    parts.append("")
    parts.append(
        f"**Run time**: the full run (`python -m bench`, each part's time as last run) "
        f"{full / 60:.0f} min; "
        + (
            f"the quick run (`{qlog['all']['command']}`) {qlog['all']['seconds'] / 60:.1f} min."
            if "all" in qlog
            else "the quick run has not been recorded."
        )
    )
    for name, file, title, fn, intro in SECTIONS:
        d = _load(results / file)
        parts += ["", f"## {title}", "", intro, "", _made_by(log, name, d), ""]
        parts.append(_section(fn, d, name))
    parts += extras(results)
    if qlog:
        parts += [
            "",
            "## Quick run",
            "",
            f"`{qlog.get('all', {}).get('command', 'python -m bench --quick')}`: smaller "
            "versions of the same benchmarks (fewer repeats and seeds, one height for the "
            "optimizers), a smoke test of the whole suite; its timings are noisier. "
            + _same_as_full(results, quick),
            "",
        ]
        for name, file, title, fn, _ in SECTIONS:
            d = _load(quick / file)
            if d:
                parts += [f"### {title} (quick)", "", _made_by(qlog, name, d), "", _section(fn, d, name), ""]
    return "\n".join(parts).rstrip() + "\n"


def _robust_cell(r: dict[str, Any]) -> str:
    return (
        f"{_pct(r['median_abs_error'], 1)} / {_pct(r['p95_abs_error'], 1)} / "
        f"{_pct(r['worst_abs_error'], 1)} %, {_pct(1.0 - r['fall_rate'], 1)} %"
    )


def _robust_table(heights: list[dict[str, Any]]) -> str:
    rows = [[f"{h['height']:.2f}", *(_robust_cell(r) for r in h["rows"])] for h in heights]
    return _table(["H (m)", "W-JBD", "BOTP", "robust BOTP"], rows)


# The earlier real-drive runs shown under the latest one: (file in bench/results, caption)
EARLIER_ROBUSTNESS = (
    (
        "robustness_carry.json",
        "Before robust BOTP searched its tucks from the trim's floor and its landings on 24 robots, "
        "with the trims' carry grown over the re-trims and the perturbed robots started in the "
        "posture their controller holds (`{command}` of commit d164d86; nominal delay 2 ms):",
    ),
    (
        "robustness_recentre.json",
        "Before the trims' carry grew over the re-trims and the perturbed robots started in the "
        "posture their controller holds, with a robust answer moved up to the trim's floor and its "
        "robots' mean put back (`{command}` of commit 7d47e01, the recentring, which moves only "
        "such answers: 0.4 m; nominal delay 2 ms):",
    ),
    (
        "robustness_links.json",
        "Before the recentring, with the links measured in the push and robust BOTP's tracking "
        "carry (`{command}` of commit bc19e13; nominal delay 2 ms):",
    ),
    (
        "robustness_retrim.json",
        "Before the flight measured the links in the push and robust BOTP searched the tracking "
        "carry from the nominal answer (`{command}` of commit 8d594f9, the re-trims; nominal delay 2 ms):",
    ),
    (
        "robustness_reserve.json",
        "Before the flight's re-trims (`{command}` of commit ba749b6, one trim at the brake's end; "
        "nominal delay 2 ms):",
    ),
    (
        "robustness_cut.json",
        "Before the answer's tuck kept the trim's reserve (`{command}` of commit ae40dad, the "
        "momentum cut; nominal delay 2 ms):",
    ),
    (
        "robustness_trim.json",
        "Before the take-off's momentum cut (`{command}` of commit f522d97, the trimmed tuck and "
        "the soft landings; nominal delay 2 ms):",
    ),
)


def robustness(
    d: dict[str, Any], before: dict[str, Any] | None, earlier: Sequence[tuple[str, dict[str, Any]]] = ()
) -> str:
    """The real-drive robustness tables (one per nominal delay), the nominal 2 ms tables of the
    ``earlier`` runs ((caption, run), newest first) and the one before the real drives
    (``before``)."""
    parts = [
        f"`{d['command']}`: {d['samples']} perturbed robots per height and plan (masses, links, "
        f"damping, friction, torque limit, ground and sensor noise at scale {d['perturb']:g}; "
        f"the plant's command delay within {1000 * d['perturbations']['motor_delay'][1]:g} ms of "
        f"the nominal one, a torque lag of 0-{1000 * d['perturbations']['torque_time_constant'][1]:g} "
        "ms the controller does not know of). |height error| median / p95 / worst, landing "
        "success (landed upright)"
        + (
            "; the BOTP plans land soft, as `wheeljump optimize` ships them (robust BOTP's landing "
            "found on its K robots):"
            if d.get("landing") == "soft"
            else "; the BOTP plans land hard (their take-off's compliant landing):"
        ),
    ]
    for block in d["nominal_delays"]:
        parts += ["", f"Nominal delay {1000 * block['nominal_delay']:g} ms:", ""]
        parts.append(_robust_table(block["heights"]))
    for caption, run in earlier:
        block = next(b for b in run["nominal_delays"] if abs(b["nominal_delay"] - 0.002) < 1e-9)
        parts += ["", caption.format(command=run["command"]), "", _robust_table(block["heights"])]
    if before is not None:
        parts += [
            "",
            f"Before the trimmed tuck and the real-drive ranges (`{before['command']}`, 0-2 ms of "
            "delay the controller does not know of, no lag):",
            "",
            _robust_table(before["heights"]),
        ]
    return "\n".join(parts)


def robustness_sources(d: dict[str, Any]) -> str:
    """BOTP's spread over the real-drive robots, one group of model errors at a time."""
    rows = [
        [
            f"{r['height']:.2f}",
            r["group"],
            f"{_pct(r['summary']['median_abs_error'], 2)} / {_pct(r['summary']['p95_abs_error'], 2)} / "
            f"{_pct(r['summary']['worst_abs_error'], 2)} %",
            f"{100 * r['summary']['mean_error']:+.2f} %",
            f"{_pct(r['summary']['std_error'], 2)} %",
        ]
        for r in d["rows"]
    ]
    head = ["H (m)", "model errors", "abs error median / p95 / worst", "bias", "std"]
    return (
        f"`{d['command']}` ({d['wall_time'] / 60:.1f} min): BOTP's take-off for 2 ms of delay on "
        f"{d['samples']} robots with every real-drive range (all), then with one group only, "
        "the rest nominal:\n\n" + _table(head, rows)
    )


def soft_landing(d: dict[str, Any]) -> str:
    rows = []
    for r in d["rows"]:
        hard, soft = r.get("hard"), r.get("soft")
        if hard is None:
            rows.append([r["robot"], f"{r['height']:.3f}", "no feasible take-off", "-", "-"])
            continue

        def cell(m: dict[str, Any] | None) -> str:
            if m is None:
                return "no feasible landing"
            return (
                f"{_num(m['landing_peak_force_bw'], '.2f')} BW, {m['landing_bounces']} bounces, "
                f"{_num(m['landing_torque_step'], '.2f')} N·m/ms, {_num(m['settle_time'], '.2f')} s"
                + ("" if m["landed"] else ", fell")
            )

        rows.append(
            [
                r["robot"],
                f"{r['height']:.3f}",
                cell(hard),
                cell(soft),
                "met" if r["acceptance_met"] else "not met",
            ]
        )
    head = ["robot", "H (m)", "hard landing", "soft landing (BOTP)", "acceptance"]
    text = f"`{d['command']}` ({d['wall_time'] / 60:.1f} min):\n\n" + _table(head, rows)
    drives = d.get("drives", {})
    if drives.get("rows"):

        def replay(r: dict[str, Any] | None) -> str:
            if r is None:
                return "-"
            return (
                f"{_pct(r['landed'], 1)} % landed, peak {_num(r['nominal_peak_bw'], '.2f')} BW nominal, "
                f"p95 {_num(r['p95_peak_bw'], '.2f')} BW"
            )

        drive_rows = [
            [
                f"{r['height']:.2f}",
                replay(r.get("hard")),
                replay(r.get("soft")),
                "met" if r["acceptance_met"] else "not met",
            ]
            for r in drives["rows"]
        ]
        text += (
            f"\n\nOn {drives['samples']} perturbed robots with real drives (the default robot "
            "designed for 2 ms of delay, the ranges of the robustness benchmark; acceptance: "
            "soft landing success >= 99 %, p95 peak <= 1.5 x the nominal one):\n\n"
            + _table(["H (m)", "hard", "soft", "acceptance"], drive_rows)
        )
    return text


def _edge(r: dict[str, Any]) -> str:
    if "refused" in r:
        return "refused: " + r["refused"].split(" (")[0]
    hit = ", **hit**" if r["hit_obstacle"] else ""
    approach = r.get("approach_speed", r["speed"])
    faster = f" from a {approach:g} m/s approach" if approach != r["speed"] else ""
    return (
        f"on {r['landed_on']}{hit}{faster}, edge {1000 * r['edge_clearance']:.1f} mm, speed "
        f"{_num(r['speed_before'], '.3f')} -> {_num(r['speed_after'], '.3f')} m/s"
    )


def _drive_row(r: dict[str, Any]) -> list[str]:
    """One row of the rolling jumps on real drives (a refused plan: its reason)."""
    head = [f"{r['step']:.2f}", r.get("method", "wjbd")]
    if "refused" in r:
        return head + ["-", "-", "refused: " + r["refused"].split(" (")[0], "-"]
    apex = _num(r["apex"], ".3f") if "apex" in r else "-"
    nominal = f"{1000 * r['nominal_edge_clearance']:.1f}" if "nominal_edge_clearance" in r else "-"
    return head + [
        apex,
        nominal,
        f"{100 * r['on_step_share']:.0f} % of {r['samples']}",
        f"{1000 * r['edge_clearance_median']:.1f} [{1000 * r['edge_clearance_min']:.1f}, "
        f"{1000 * r['edge_clearance_max']:.1f}] mm",
    ]


def rolling(d: dict[str, Any]) -> str:
    stand = [
        [f"{r['speed']:g}", _num(r["speed_rms_error"], ".4f"), _num(r["max_pitch"], ".3f"), str(r["fell"])]
        for r in d["stand"]
    ]
    text = f"`{d['command']}` ({d['seconds']:.0f} s). Rolling balance (`stand --speed V --duration 5`):\n\n"
    text += _table(["V (m/s)", "speed RMS error after 1 s (m/s)", "max pitch (rad)", "fell"], stand)
    steps = [[f"`{r['command']}`", _edge(r)] for r in d["steps"]]
    text += "\n\nJumps while rolling (W-JBD plans, margin 0.03 m; edge = the wheels' lowest point above "
    text += "the top as they pass the edge, or the least over an obstacle):\n\n"
    text += _table(["command", "result"], steps)
    if d.get("drives"):
        rows = [_drive_row(r) for r in d["drives"]]
        k = d.get("robust_takeoff_robots", "K")
        text += (
            "\n\nOn real drives (planned for a 2 ms command delay, flown by robots whose delay is "
            "within 1 ms of it and whose torque lags up to 4 ms), `--speed 1.0 --step S@1.0`; a robust "
            f"take-off (`jump --robust-takeoff K`) is planned for {k} more robots drawn from the same "
            "ranges (other draws):\n\n"
            + _table(
                [
                    "S (m)",
                    "plan",
                    "apex planned (m)",
                    "nominal edge (mm)",
                    "on the step, no hit",
                    "edge clearance median [min, max]",
                ],
                rows,
            )
        )
    eff = d.get("speed_effect")
    if eff:
        speeds = sorted({r["speed"] for r in eff})
        heights = sorted({r["height"] for r in eff})
        cells = {(r["height"], r["speed"]): r for r in eff}
        rows = [
            [f"{h:g}"]
            + [f"{100 * cells[h, v]['height_error']:+.3f} %, {cells[h, v]['energy']:.2f} J" for v in speeds]
            for h in heights
        ]
        text += (
            "\n\nThe library's BOTP plans (made in place) jumped while rolling on flat ground: height "
            "error and energy per speed (speed moves them by a few tenths of a per cent at most, so "
            "the library keeps one plan per height and the speed in its take-off paths):\n\n"
            + _table(["H (m)"] + [f"{v:g} m/s" for v in speeds], rows)
        )
    lib = d.get("library")
    if lib:
        rows = [[f"{r['step']:.4f}@{r['distance']}", f"{r['speed']:.3f}", _edge(r)] for r in lib["rows"]]
        text += (
            f"\n\nFrom the library `{lib['library']}` (its rolling runs, no calibration simulation) at "
            f"{lib['pairs']} seeded random (step, speed) pairs: {lib['on_step']} on the step without a "
            f"hit, {lib['edge_within_1cm_of_margin']} with the edge clearance within 1 cm of the margin:\n\n"
            + _table(["step", "V (m/s)", "result"], rows)
        )
    return text


def extras(results: Path) -> list[str]:
    """Sections of the benchmarks run on their own (not by ``python -m bench``)."""
    parts: list[str] = []
    rob = _load(results / "robustness.json")
    if rob is not None and "nominal_delays" in rob:
        parts += [
            "",
            "## Robustness on real drives",
            "",
            robustness(
                rob,
                _load(results / "robustness_before.json"),
                [(caption, run) for file, caption in EARLIER_ROBUSTNESS if (run := _load(results / file))],
            ),
        ]
    sources = _load(results / "robustness_sources.json")
    if sources is not None:
        parts += ["", "### Where the spread comes from", "", robustness_sources(sources)]
    soft = _load(results / "soft_landing.json")
    if soft is not None:
        parts += ["", "## Soft landing", "", soft_landing(soft)]
    roll = _load(results / "rolling.json")
    if roll is not None:
        parts += ["", "## Jumps while rolling", "", rolling(roll)]
    return parts


def write(path: Path, results: Path, quick: Path) -> None:
    write_text_atomic(path, render(results, quick))
