"""The report: markdown (``report.md``) and a self-contained page (``report.html``)."""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Sequence
from pathlib import Path

from ._landing import LANDING_SEED, Landing, landing_table
from ._results import PAPER, Row


def _pct(x: float | None) -> str:
    if x is None or not math.isfinite(x):
        return "-"
    return f"{100 * x:.1f} %" if abs(x) >= 0.01 else f"{100 * x:.3f} %"


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.1f}"


def _markdown(
    rows: list[Row],
    head: dict,
    figures: dict[str, str],
    quick: bool,
    trials: int,
    wall: float,
    landings: Sequence[Landing] = (),
) -> str:
    lines = [
        "# wheeljump: the paper's results on our simulator",
        "",
        f"{'Quick' if quick else 'Full'} run ({trials} trials per height), "
        f"{wall / 60:.1f} min, default robot. Command: "
        f"`wheeljump reproduce{' --quick' if quick else ''}`.",
        "",
        "| height (m) | method | achieved (m) | error | energy (J) | push-off (J) | "
        "peak torque (N·m) | max step (N·m/ms) | landed | trials | best at | to 0.5 % |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        m = r.m
        lines.append(
            f"| {r.height:.2f} | {'W-JBD' if r.method == 'wjbd' else 'BOTP'} | "
            f"{m.wheel_clearance:.4f} | {100 * m.height_error:+.3f} % | {m.energy:.1f} | "
            f"{m.pushoff_energy:.1f} | {m.peak_knee_torque:.1f} | {m.max_torque_step:.2f} | "
            f"{m.landed} | {r.trials or '-'} | {r.trial_of_best or '-'} | "
            f"{r.trials_to_tolerance or '-'} |"
        )
    lines += [
        "",
        "| headline | ours | paper |",
        "|---|---|---|",
        f"| height error reduction (W-JBD -> BOTP) | "
        f"{_pct(head.get('height_error_reduction'))} | "
        f"{_pct(PAPER['height_error_reduction'])} |",
        f"| energy reduction (push-off and flight) | {_pct(head.get('energy_reduction'))} | "
        f"{_pct(PAPER['energy_reduction'])} |",
        f"| energy reduction (push-off only) | {_pct(head.get('pushoff_energy_reduction'))} | - |",
        f"| mean BOTP height error | {_pct(head.get('mean_abs_height_error_botp'))} | "
        f"{_pct(PAPER['botp_height_error'])} |",
        f"| trials to converge (mean first trial within 0.5 %) | "
        f"{_num(head.get('mean_trials_to_tolerance'))} | about {PAPER['trials_to_converge']} |",
        f"| trial that found the answer (mean) | {_num(head.get('mean_trial_of_best'))} | - |",
        "",
        "Energies are the knee motors' positive work from push-off start to "
        "touchdown. W-JBD keeps the original's flight law (stiff knee PD) and its torque "
        "step; BOTP plans are smooth (knee commands within 1.5 N·m/ms) and search the "
        "flight tuck too: the push-off-only row shows how much of the saving is in the "
        "push-off and how much in the flight.",
        "",
    ]
    if landings:
        lines += [
            "The landing of each BOTP plan, hard (the compliant landing the plan flies) "
            "against soft (laws.SoftLanding, found by botp.optimize_landing for its take-off, "
            f"{landings[0].trials} trials, seed {LANDING_SEED}); the bound is the constant leg "
            "force that stops the body fallen h within D, the plan's landing leg length minus "
            "spec.leg.min_length. The stroke used is the leg's compression after touchdown "
            "(metrics.landing_stroke): where the compliant knees compress the leg further than "
            "D, past min_length, a hard peak can lie below its bound.",
            "",
            *landing_table(landings),
            "",
        ]
    for name, caption in figures.items():
        lines += [f"## {caption}", "", f"![{caption}]({name})", ""]
    return "\n".join(lines)


def _html(md: str, out: Path, figures: dict[str, str]) -> str:
    """A self-contained page: the markdown's tables as HTML, the figures inlined."""
    body, in_table = [], False
    for line in md.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if set("".join(cells)) <= set("-"):
                continue
            if not in_table:
                body.append("<table>")
                in_table = True
                body.append("<tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cells) + "</tr>")
                continue
            body.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
            continue
        if in_table:
            body.append("</table>")
            in_table = False
        if line.startswith("# "):
            body.append(f"<h1>{html.escape(line[2:])}</h1>")
        elif line.startswith("## "):
            body.append(f"<h2>{html.escape(line[3:])}</h2>")
        elif line.startswith("!["):
            name = line[line.index("(") + 1 : -1]
            f = out / name
            if f.is_file():
                data = base64.b64encode(f.read_bytes()).decode()
                body.append(
                    f'<img alt="{html.escape(figures.get(name, name))}" src="data:image/png;base64,{data}">'
                )
        elif line:
            body.append(f"<p>{html.escape(line).replace('`', '')}</p>")
    if in_table:
        body.append("</table>")
    style = (
        "body{font-family:sans-serif;max-width:1000px;margin:2em auto}"
        "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #ccc;"
        "padding:3px 6px;text-align:right}img{max-width:100%}"
    )
    return (
        f"<!doctype html><html><head><meta charset='utf-8'><title>wheeljump reproduction"
        f"</title><style>{style}</style></head><body>{''.join(body)}</body></html>\n"
    )
