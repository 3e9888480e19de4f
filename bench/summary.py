"""BENCHMARKS.md from the JSON in bench/results/ (full runs) and bench/results/quick/."""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

from wheeljump import metrics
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


def _command_of(data: dict[str, Any] | None, default: str = "") -> str:
    """The command a JSON records as having made it (without ``--out DIR``), else ``default``."""
    words = str((data or {}).get("command") or default).split()
    keep = [w for i, w in enumerate(words) if w != "--out" and (i == 0 or words[i - 1] != "--out")]
    return " ".join(keep)


def _made_by(log: dict[str, Any], name: str, data: dict[str, Any] | None, default: str = "") -> str:
    """Which command made a table: the run log's entry (``python -m bench``) while the JSON is
    the one that run wrote, else the command the JSON records (a bench script run by hand)."""
    own = _command_of(data, default)
    entry = log.get(name)
    plain = own and "(" not in own and ";" not in own  # one command line, not a description
    if entry and not (plain and own != entry["script"].strip()):
        return (
            f"Made by `{entry['command']}` (runs `{entry['script'].strip()}`) in "
            f"{entry['seconds'] / 60:.1f} min, finished {entry['finished']}."
        )
    if not own:
        return ""
    seconds = (data or {}).get("wall_time", (data or {}).get("seconds"))
    took = "" if seconds is None else f" in {seconds / 60:.1f} min"
    return f"Made by `{own}`{took}."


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
    out.extend(_estimates(d))
    return "\n".join(out)


def _estimates(d: dict[str, Any]) -> list[str]:
    """The bench's worst estimates (``worst_estimates``) as a sentence, if it has them."""
    if "worst_estimates" not in d:
        return []
    return [f"\nThe controller's {metrics.describe_estimates(d['worst_estimates'])}."]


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
        "Each section names the command that made its JSON: the first four are run by "
        "`python -m bench` (one of them: `--only NAME`), the others by their own script. "
        "`python -m bench --summary` only rewrites this file; `docs/MANIFEST.toml` lists "
        "every result file with its command.",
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


def robustness(d: dict[str, Any]) -> str:
    """The real-drive robustness tables, one per nominal delay."""
    parts = [
        f"{d['samples']} perturbed robots per height and plan (masses, links, "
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
        f"BOTP's take-off for 2 ms of delay on "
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
    text = _table(head, rows)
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
    text = "Rolling balance (`stand --speed V --duration 5`):\n\n"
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


def known_delay(d: dict[str, Any]) -> str:
    """Stand, W-JBD and BOTP with the drives' delay and lag in the spec (the controller knows
    them), and W-JBD flown by a controller that does not (L = landed)."""

    def err(m: dict[str, Any] | None, digits: int = 2) -> str:
        if not m:
            return "failed"
        return f"{100 * m['height_error']:+.{digits}f}" + (" L" if m["landed"] else " not landed")

    rows = []
    for c in d["cases"]:
        stand = c["stand"]["metrics"] or {}
        wjbd = " / ".join(err(v["metrics"]) for v in c["wjbd"].values())
        b = c["botp"]["metrics"]
        botp = (
            "failed"
            if not b
            else f"{100 * b['height_error']:+.3f} %, " + ("L" if b["landed"] else "not landed")
        )
        unaware = " / ".join(f"{100 * m['height_error']:+.2f}" for m in c["unaware"].values()) + " %"
        rows.append(
            [
                f"{1000 * c['motor_delay']:g} ms",
                f"{1000 * c['torque_time_constant']:g} ms",
                "fell" if stand.get("fell", True) else _num(stand.get("steady_pitch"), ".4f"),
                wjbd,
                botp,
                unaware,
            ]
        )
    head = [
        "delay",
        "lag",
        "stand: steady pitch (rad)",
        "W-JBD 0.2 / 0.3 / 0.4 m (%)",
        f"BOTP 0.3 m ({d['trials']} trials)",
        "W-JBD, controller unaware of the delay",
    ]
    verdict = "every case accepted" if d.get("all_accepted") else "**not every case accepted**"
    return (
        f"The default robot with `motor_delay` and `torque_time_constant` in its spec: stand with a "
        f"1 N·s push, W-JBD jumps, a BOTP study ({verdict}: "
        + "; ".join(f"{k}: {v}" for k, v in d.get("accepted", {}).items())
        + "):\n\n"
        + _table(head, rows)
    )


def real_robots(d: dict[str, Any]) -> str:
    """W-JBD and BOTP at 25, 50 and 75 % of each robot's reachable range."""
    robots = {r["robot"]: r for r in d["robots"]}
    rows, last = [], None
    for j in d["jumps"]:
        name = j["robot"]
        label = "" if name == last else f"{name}, {robots[name]['total_mass']:.2f} kg"
        last = name
        w, b = j["wjbd"], j["botp"]
        wjbd = w.get("error") or (
            f"{100 * w['height_error']:+.2f} %" + ("" if w["landed"] else ", not landed")
        )
        if b is None:
            botp, ttt = "-", "-"
        elif "error" in b:
            botp, ttt = b["error"], "-"
        else:
            botp = f"{100 * b['height_error']:+.3f} %" + ("" if b["landed"] else ", not landed")
            ttt = "-" if b["trials_to_tolerance"] is None else str(b["trials_to_tolerance"])
        rows.append([label, f"{100 * j['share']:.0f} %", f"{j['height']:.3f}", wjbd, botp, ttt])
    reach = "; ".join(
        f"{n} 0.05-{r['reachable_max']:.3f} m" + (", stand fell" if r["stand"]["fell"] else "")
        for n, r in robots.items()
    )
    return (
        "The default robot, Upkie and TITA "
        "(`tests/data/*.toml`) and a 15 kg robot of another build, at 25, 50 and 75 % of each one's "
        f"reachable clearance range ({reach}; every robot also stands with a push of 1 N·s per "
        "7.8 kg):\n\n"
        + _table(["robot", "share", "H (m)", "W-JBD", "BOTP", "BOTP trials to 0.5 %"], rows)
        + "".join(_estimates(d))
    )


def sim_to_sim(d: dict[str, Any]) -> str:
    """Upkie on our MuJoCo model and on Upkie's own env (PyBullet): the stand and the jump."""
    rows = []
    for r in d["rows"]:
        if r["test"] == "stand":
            result = r["failure"] or f"no fall, max pitch {r['max_pitch']:.3f} rad"
        else:
            error = f"{100 * r['height_error']:+.1f} %"
            result = (r["failure"] + ", " if r["failure"] else "") + error
            result += ", landed" if r["landed"] else ", not landed"
        contacts = str(r.get("non_wheel_contacts", "-"))
        stops = str(r.get("joint_stop_steps", "-"))
        length = r.get("leg_length", r.get("stance_length"))
        rows.append([r["plant"], f"{r['stance']} ({length:.3f} m)", r["test"], result, contacts, stops])
    jump = (
        f"the W-JBD jump planned in MuJoCo at 50 % of its range ({d['height']:.3f} m)"
        if d.get("height") is not None
        else f"no jump ({d['jump_refused']})"
    )
    return (
        f"Upkie (`{d['spec']}`; {d.get('stroke_cut') or 'stroke uncut'}) at {d['frequency']:.0f} Hz: "
        f"a 10 s stand with a 0.7 N·s push and {jump}, flown on our MuJoCo model and on Upkie's own "
        "env (`upkie.envs.UpkieServos`, PyBullet backend, Upkie's URDF), the controller on the env's "
        "observation only. Non-wheel contacts and joint-stop steps count the control periods with a "
        "link other than a tyre on the floor and with a hip or knee at its URDF stop.\n\n"
        + _table(["plant", "stance", "test", "result", "non-wheel contacts", "joint-stop steps"], rows)
    )


FAMILY_SHARES = (  # (key of the bench's shares over the robots not refused, label)
    ("stood", "stand 5 s with the push"),
    ("reach", "reach 0.05 m or more"),
    ("wjbd_landed", "land W-JBD at 50 % of the range"),
    ("wjbd_within_tolerance", "... within 5 %"),
    ("botp_landed", "land BOTP (every fourth robot)"),
    ("botp_within_tolerance", "... within 0.1 %"),
    ("no_failure", "no failure at all"),
)


def robot_family(d: dict[str, Any]) -> str:
    """The shares of a seeded family of robots that stand, reach, land; the failures by kind."""
    sh, rows = d["shares"], d["rows"]

    def pct(x: float | None) -> str:
        return "-" if x is None else f"{100 * x:.0f} %"

    table = [["are refused up front by `robot check` (of all)", pct(sh["refused"])]]
    table += [[f"{label} (of those not refused)", pct(sh[key])] for key, label in FAMILY_SHARES]
    kinds: dict[str, int] = {}
    for r in rows:
        first = (r.get("reasons") or ["ok"])[0]
        kind = re.sub(r"[-+]?\d[\d.e+-]*", "#", first.split(";")[0]).split(" at t = ")[0]
        kind = kind.split(" (")[0].split(": its ")[0][:80].replace("|", "\\|")  # a table cell
        kinds[kind] = kinds.get(kind, 0) + 1
    top = sorted(kinds.items(), key=lambda kv: -kv[1])
    st, fam = d["settings"], d["family"]
    by_count = sorted(fam["reasons"].items(), key=lambda kv: -kv[1])
    redrawn = ", ".join(f"{n}: {reason.split(':')[0].strip()}" for reason, n in by_count)
    return (
        f"{sh['robots']} robots of `wheeljump.family.generate(n, seed={st['seed']})` (3-40 kg, ...; "
        f"{sh['checked']} not refused, BOTP on {sh['botp_robots']} of them). Draws the spec or the "
        f"robot's limits refuse are redrawn: {fam['redraws']} ({redrawn}).\n\n"
        + _table(["share of the family that", "share"], table)
        + "\n\nEach robot's first failure, by kind:\n\n"
        + _table(["first failure", "robots"], [[k, str(n)] for k, n in top])
    )


def family_cli(d: dict[str, Any]) -> str:
    """The CLI with no --height on the family: how many robots each command ran on."""
    c = d["counts"]
    kept = c["robots"] - c["refused"]
    rows = [
        [
            "`robot check` refuses (in one line)",
            f"{c['refused']} of {c['robots']} ({c['refused_in_one_line']} in one line)",
        ],
        *[
            [f"`{cmd}` ran (exit 0, or 3: it ran and failed)", f"{c[f'{cmd}_ran']} of {kept}"]
            for cmd in ("stand", "jump", "optimize")
        ],
        ["tracebacks", str(c["tracebacks"])],
    ]
    return _table(["", "robots"], rows)


def library_dense(d: dict[str, Any]) -> str:
    """The default robot's library built by continuation and by independent studies, checked
    every ``step`` m."""
    names = {
        "continuation": "continuation (default): top down, each height from the optimum above",
        "independent": "independent studies (the paper's setting)",
    }
    rows = []
    for mode, m in d["modes"].items():
        s = m["summary"]
        rows.append(
            [
                names.get(mode, mode),
                f"{m['mean_trials_per_height']:.1f}",
                str(m["simulations"]),
                f"{s['landed']} of {s['heights']}",
                str(s["recontacts"]),
                f"{_pct(s['median_abs_error'])} / {_pct(s['p95_abs_error'])} / "
                f"{_pct(s['worst_abs_error'])} % "
                f"(worst at {s['worst_height']:g} m)",
                "yes" if s["energy_monotone"] else f"no (largest fall {_pct(s['energy_drop'], 1)} %)",
            ]
        )
    heights = d["heights"]
    head = [
        "build",
        "trials per height",
        "simulations (with calibration)",
        "landed",
        "re-contacts",
        "\\|height error\\| median / p95 / worst",
        "energy monotone",
    ]
    return (
        f"Take-offs only (the plans land hard), built over {heights[0]:.2f}-{heights[-1]:.2f} m "
        f"({len(heights)} grid heights, "
        f"{d['trials']} trials each at most) and checked every {1000 * d['step']:g} mm with "
        "interpolated plans:\n\n" + _table(head, rows)
    )


def recontacts(d: dict[str, Any]) -> str:
    """Ground contacts between lift-off and landing, per kind of plan."""
    rows = [
        [
            method,
            str(s["jumps"]),
            str(s["landed"]),
            str(s["with_recontact"]),
            _num(s["max_peak_force"], ".1f"),
            f"{_pct(s['median_abs_error'])} / {_pct(s['max_abs_error'])} %",
        ]
        for method, s in d["summary"].items()
    ]
    head = [
        "plans",
        "jumps",
        "landed",
        "with a re-contact",
        "largest re-contact force (N)",
        "\\|error\\| median / max",
    ]
    return _table(head, rows)


def squat_cycle(d: dict[str, Any]) -> str:
    """The stance controller's squat from ``high`` to ``low`` leg length and back."""
    verdict = "fell" if d["fell"] else ("diverged" if d["diverged"] else "no fall")
    return (
        f"Squat from {d['high']:.2f} to {d['low']:.2f} m of leg length and back, {d['move_time_s']:g} s "
        f"each way: {verdict}, largest pitch {d['max_pitch_rad']:.4f} rad, drift "
        f"{1000 * d['drift_m']:.2f} mm."
    )


# The benchmarks run on their own (not by ``python -m bench``): (JSON in bench/results,
# heading, renderer, the command that makes it where the JSON records none, intro)
EXTRAS: list[tuple[str, str, Callable[[dict[str, Any]], str], str, str]] = [
    (
        "known_delay.json",
        "## Real drives: known delay and lag",
        known_delay,
        "python bench/known_delay.py",
        "",
    ),
    (
        "robustness.json",
        "## Robustness on real drives",
        robustness,
        "python bench/robustness.py --workers 2",
        "",
    ),
    ("robustness_sources.json", "### Where the spread comes from", robustness_sources, "", ""),
    ("soft_landing.json", "## Soft landing", soft_landing, "", ""),
    (
        "library_dense.json",
        "## Jump library, checked densely",
        library_dense,
        "python bench/library_dense.py",
        "The library is BOTP per grid height, interpolated between them (`wheeljump library build`, "
        "`library check`).",
    ),
    (
        "recontacts.json",
        "## Re-contacts",
        recontacts,
        "python bench/recontacts.py",
        "Ground contacts between lift-off and landing: the baselines and BOTP at 0.2-0.5 m, and the "
        "library of `docs/reproduction/library.json` every 2.5 mm.",
    ),
    ("real_robots.json", "## Real robots", real_robots, "python bench/real_robots.py --full", ""),
    (
        "robot_family.json",
        "## A family of robots",
        robot_family,
        "python bench/robot_family.py --robots 100 --seed 0 --workers 2",
        "",
    ),
    (
        "robot_family_seed1.json",
        "### The same with seed 1",
        robot_family,
        "python bench/robot_family.py --robots 100 --seed 1 --workers 2",
        "",
    ),
    (
        "family_cli.json",
        "### The commands with no --height on the family",
        family_cli,
        "python bench/family_cli.py --robots 100 --seed 0 --trials 3 --workers 2",
        "`stand --duration 2`, `jump --method wjbd` and `optimize --trials 3 --landing hard` on "
        "each robot of seed 0 that `robot check` passes, each with the robot's own defaults.",
    ),
    ("rolling.json", "## Jumps while rolling", rolling, "", ""),
    ("squat_cycle.json", "## Squat cycle", squat_cycle, "python bench/squat_cycle.py", ""),
    ("sim_to_sim.json", "## Upkie on its own simulator", sim_to_sim, "python bench/sim_to_sim.py", ""),
    (
        "sim_to_sim_edge.json",
        "### The same with the stroke down to the ankles' floor contact (a diagnostic)",
        sim_to_sim,
        "python bench/sim_to_sim.py --edge",
        "",
    ),
]


def extras(results: Path) -> list[str]:
    """The sections of the benchmarks run on their own, each from its JSON."""
    parts: list[str] = []
    for file, heading, fn, default, intro in EXTRAS:
        d = _load(results / file)
        if d is None:
            continue
        parts += ["", heading, "", (intro + " " if intro else "") + _made_by({}, "", d, default), "", fn(d)]
    return parts


def write(path: Path, results: Path, quick: Path) -> None:
    write_text_atomic(path, render(results, quick))
