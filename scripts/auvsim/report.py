"""The Markdown report of the Section 4.1 reproduction (``results/report.md``).

:func:`write_report` puts together, from the :class:`~auvsim.analysis.PaperTables`
of a campaign, the figures of :mod:`auvsim.figures` and what the caller knows
about the run:

* how the results were produced (``run_info``: command, seeds, FMU GUIDs, wall time);
* Table 3 (peak |e| over the steady window, ours vs the paper, ratio) and the
  other steady statistics (mean |e|, |mean e|, RMS e);
* Table 4 (response time) and Table 5 (overshoot), ours vs the paper;
* the Fig. 9 statistics (segment steady errors, RMSE, the fusion's switches);
* the figures, as Markdown images with paths relative to the report;
* the calibration choices (``calibration``: name -> (value, why));
* a short note on how to read the numbers.

Every section is built by a small ``format_*`` function returning Markdown, so
each can be tested alone. Number formats: degrees with 3 significant digits,
seconds, percent and ratios with 2 decimals.
"""

from __future__ import annotations

import math
import os
from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path

from . import paper, strategies
from .analysis import (
    FusedRow,
    PaperTables,
    Spread,
    best_fixed_strategies,
    segment_ratios,
)
from .campaign import STEADY_START, STEP_DURATION, SWITCHING_VARIANTS

TITLE = "AUV heading control: reproduction of the paper's Section 4.1 (Tables 3-5, Fig. 7-9)"

#: Column heading of each step scenario.
CASE_NAMES: dict[str, str] = {"no_disturbance": "No disturbance", "ss1": "SS1", "ss3": "SS3", "ss4": "SS4"}
#: Row order of the Fig. 9 tables.
FUSED_STRATEGIES: tuple[str, ...] = (*paper.STRATEGIES, "fusion")
#: Caption of each known figure file (by stem); others are captioned by their stem.
FIGURE_CAPTIONS: dict[str, str] = {
    "fig7_wave_height": "Fig. 7 (in spirit): wave elevation and significant wave height per sea state, "
    "and the fused run's sea-state schedule",
    "fig8_step_responses": "Fig. 8 (a-d): 8 deg heading step, PID / ADRC / FOADRC, four cases",
    "fig8a_no_disturbance": "Fig. 8 (a): no disturbance",
    "fig8b_ss1": "Fig. 8 (b): sea state 1",
    "fig8c_ss3": "Fig. 8 (c): sea state 3",
    "fig8d_ss4": "Fig. 8 (d): sea state 4",
    "fig9_fusion": "Fig. 9: fused sea state (SS1 / SS3 / SS4), fixed strategies vs fusion",
}
DASH = "—"


# ---------------------------------------------------------------- numbers


def _finite(x: float | None) -> bool:
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


def fmt_deg(x: float | None) -> str:
    """Degrees with 3 significant digits (``0.280``, ``4.46``, ``12.3``, ``123``); 0 is ``0``."""
    if not _finite(x):
        return "n/a"
    if x == 0:
        return "0"
    if abs(x) >= 1000:
        return f"{x:.0f}"
    s = format(x, "#.3g")
    return s[:-1] if s.endswith(".") else s


def fmt_paper(x: float | None) -> str:
    """A published value as the paper prints it (``0.28``, ``0.098``, ``4.46``)."""
    if not _finite(x):
        return DASH
    return f"{x:g}"


def fmt_fixed(x: float | None, decimals: int = 2) -> str:
    """Seconds, percent or a ratio with `decimals` decimals."""
    return f"{x:.{decimals}f}" if _finite(x) else "n/a"


def fmt_ratio(ours: float | None, published: float | None) -> str:
    """``ours / published`` with 2 decimals; a dash when the paper's value is 0 or missing."""
    if not _finite(ours) or not _finite(published) or published <= 0:
        return DASH
    return f"{ours / published:.2f}"


def fmt_spread(s: Spread, fmt=fmt_deg) -> str:
    """``mean ± std`` of a per-seed quantity (a std at rounding-noise level shows as 0)."""
    std = 0.0 if _finite(s.std) and s.std <= 1e-9 * abs(s.mean) else s.std
    return f"{fmt(s.mean)} ± {fmt(std)}"


def _cell(text: object) -> str:
    """Text safe inside a Markdown table cell."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def _table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(_cell(h) for h in header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _strategies(keys: Iterable[str]) -> list[str]:
    """The paper's strategies first, then any other, in order of appearance."""
    present = list(dict.fromkeys(keys))
    order = [s for s in (*paper.STRATEGIES, "fusion") if s in present]
    return order + [s for s in present if s not in order]


def _scenarios(keys: Iterable[str]) -> list[str]:
    present = list(dict.fromkeys(keys))
    order = [s for s in paper.STEP_CASES if s in present]
    return order + [s for s in present if s not in order]


def _seed_count(spreads: Iterable[Spread]) -> str:
    ns = sorted({s.n for s in spreads})
    return DASH if not ns else str(ns[0]) if len(ns) == 1 else f"{ns[0]}-{ns[-1]}"


def _versus_paper(
    keys: Iterable[tuple[str, str]], unit: str, cells: Callable[[str, str], list[str]]
) -> tuple[list[str], list[list[str]]]:
    """Header and rows of a strategy x case table with three columns per case
    (ours, paper, ratio) filled by ``cells(strategy, case)``."""
    keys = list(keys)
    scenarios, shown = _scenarios(sc for _, sc in keys), _strategies(st for st, _ in keys)
    header = ["Strategy"]
    for sc in scenarios:
        header += [f"{CASE_NAMES.get(sc, sc)}: ours{unit}", f"paper{unit}", "ratio"]
    rows = [[st, *(c for sc in scenarios for c in cells(st, sc))] for st in shown]
    return header, rows


# ---------------------------------------------------------------- sections


def format_run_info(run_info: Mapping[str, str], seeds: int | None = None) -> str:
    """How the results were produced: one bullet per `run_info` entry (multi-line values as code)."""
    lines = ["## How this report was produced", ""]
    if seeds:
        lines.append(f"- **seeds per case**: {seeds}")
    for key, value in run_info.items():
        value = str(value)
        if "\n" in value:
            lines += [f"- **{key}**:", "", "  ```", *[f"  {v}" for v in value.splitlines()], "  ```"]
        else:
            lines.append(f"- **{key}**: {value}")
    if len(lines) == 2:
        lines.append("(no run information given)")
    return "\n".join(lines)


def format_table3(tables: PaperTables) -> str:
    """Table 3: steady-state error (peak |e| over the steady window), ours vs the paper.

    Rows are strategies, columns cases; each case has three columns: ours
    (mean ± std over seeds, deg), the paper's value and the ratio ours / paper
    (a dash when the paper reports 0).
    """

    def cells(st: str, sc: str) -> list[str]:
        cell = tables.table3.get((st, sc))
        if cell is None:
            return [DASH, fmt_paper(paper.STEADY_STATE_ERROR.get((st, sc))), DASH]
        return [fmt_spread(cell.peak), fmt_paper(cell.paper), fmt_ratio(cell.peak.mean, cell.paper)]

    header, rows = _versus_paper(tables.table3, "", cells)
    n = _seed_count(c.peak for c in tables.table3.values())
    return "\n".join(
        [
            "## Table 3: steady-state error (deg)",
            "",
            f"Peak |e| over the steady window {STEADY_START:g}-{STEP_DURATION:g} s; ours is mean ± std "
            f"over {n} seeds (the disturbance-free runs are deterministic: every seed gives the same value), "
            "ratio = ours (mean) / paper.",
            "",
            _table(header, rows) if rows else "(no step runs)",
        ]
    )


def format_steady_statistics(tables: PaperTables) -> str:
    """The other steady-window statistics: peak |e| range, mean |e|, |mean e|, RMS e (deg)."""
    scenarios = _scenarios(sc for _, sc in tables.table3)
    shown = _strategies(st for st, _ in tables.table3)
    header = ["Strategy", "Statistic", *[CASE_NAMES.get(sc, sc) for sc in scenarios]]
    rows = []
    for st in shown:
        for label, pick in (
            ("peak |e| min-max over seeds", None),
            ("mean |e|", "mean_abs"),
            ("|mean e|", "abs_mean"),
            ("RMS e", "rms"),
        ):
            row = [st, label]
            for sc in scenarios:
                cell = tables.table3.get((st, sc))
                if cell is None:
                    row.append(DASH)
                elif pick is None:
                    row.append(f"{fmt_deg(cell.peak.min)}-{fmt_deg(cell.peak.max)}")
                else:
                    row.append(fmt_spread(getattr(cell, pick)))
            rows.append(row)
    lines = [
        "## Other steady-state statistics (deg)",
        "",
        f"Same window ({STEADY_START:g}-{STEP_DURATION:g} s); mean ± std over seeds.",
        "",
    ]
    lines.append(_table(header, rows) if rows else "(no step runs)")
    return "\n".join(lines)


def format_table4(tables: PaperTables) -> str:
    """Table 4: 95 % response time on the disturbance-free run (s), ours vs the paper."""
    rows = [
        [
            st,
            fmt_fixed(tables.table4[st]),
            fmt_fixed(paper.RESPONSE_TIME.get(st)),
            fmt_ratio(tables.table4[st], paper.RESPONSE_TIME.get(st)),
        ]
        for st in _strategies(tables.table4)
    ]
    return "\n".join(
        [
            "## Table 4: response time (s)",
            "",
            "Time from the step until the heading first reaches 95 % of the 8 deg step, disturbance-free "
            "run (the paper reports the same value at every sea state).",
            "",
            _table(["Strategy", "ours (s)", "paper (s)", "ratio"], rows) if rows else "(no disturbance-free runs)",
        ]
    )


def format_table5(tables: PaperTables) -> str:
    """Table 5: overshoot (%), ours vs the paper; ratio only where the paper's value is > 0."""

    def cells(st: str, sc: str) -> list[str]:
        ours, published = tables.table5.get((st, sc)), paper.OVERSHOOT.get((st, sc))
        return [
            fmt_fixed(ours) if ours is not None else DASH,
            fmt_fixed(published) if published is not None else DASH,
            fmt_ratio(ours, published),
        ]

    header, rows = _versus_paper(tables.table5, " (%)", cells)
    return "\n".join(
        [
            "## Table 5: overshoot (%)",
            "",
            "max(0, max psi - psi_final) / step of the seed-mean heading, over the whole run; under waves with "
            "the wave band removed first (centred moving average over one wave period), so the residual wave "
            "motion of the seed mean, which falls as 1 / sqrt(seeds), counts as well; the disturbance-free "
            "column is not filtered. Paper values from auvsim.paper.OVERSHOOT (a dash where it holds none); "
            "no ratio where the paper's value is 0.",
            "",
            _table(header, rows) if rows else "(no step runs)",
        ]
    )


def _segment_label(start: float, end: float, code: int) -> str:
    return f"SS{code} peak |e| ({start + paper.SEGMENT_SETTLE:g}-{end:g} s)"


def _switch_counts(row: FusedRow) -> str:
    if not row.switch_counts:
        return DASH
    counts = Counter(row.switch_counts)
    total = len(row.switch_counts)
    return ", ".join(f"{k} in {v}/{total} runs" for k, v in sorted(counts.items()))


def _strategy_sequences(row: FusedRow) -> str:
    if not row.strategy_sequences:
        return DASH
    counts = Counter(row.strategy_sequences)
    total = len(row.strategy_sequences)
    names = {code: name for name, code in strategies.CODES.items()}
    return ", ".join(
        " -> ".join(names.get(v, str(v)) for v in seq) + f" in {n}/{total} runs" for seq, n in counts.most_common()
    )


def _switch_times(row: FusedRow) -> str:
    times = row.switch_times
    if not times:
        return DASH
    if len({len(t) for t in times}) == 1:
        if not times[0]:
            return "no switch"
        parts = []
        for i in range(len(times[0])):
            ti = [t[i] for t in times]
            lo, hi = min(ti), max(ti)
            rng = f"{lo:.2f} s" if hi - lo < 0.005 else f"{sum(ti) / len(ti):.2f} s ({lo:.2f}-{hi:.2f})"
            parts.append(f"#{i + 1}: {rng}")
        return "; ".join(parts)
    per_run = ["[" + ", ".join(f"{x:.2f}" for x in t) + "]" for t in times[:10]]
    more = f" ... ({len(times) - 10} more runs)" if len(times) > 10 else ""
    return "per run (s): " + " ".join(per_run) + more


def format_fused(tables: PaperTables) -> str:
    """Fig. 9 statistics: per-segment steady error and RMSE of every strategy, and the fusion's switches."""
    segments = [(s, e, code) for (s, e), (_, code) in zip(paper.FUSED_SEGMENTS, paper.FUSED_SCHEDULE)]
    header = ["Strategy", *[_segment_label(*seg) for seg in segments], f"RMSE 0-{paper.FUSED_DURATION:g} s"]
    rows = []
    for st in _strategies(tables.fused):
        row = tables.fused[st]
        rows.append([st, *[fmt_spread(s) for s in row.segment_peak[: len(segments)]], fmt_spread(row.rmse)])
    lines = [
        "## Fig. 9: fused sea state (SS1 0-12 s, SS3 12-24 s, SS4 24-36 s)",
        "",
        f"Steady error per segment: peak |e| from {paper.SEGMENT_SETTLE:g} s after the sea state "
        "changes to the end of the segment; RMSE of e over the whole run; deg, mean ± std over "
        f"{_seed_count(r.rmse for r in tables.fused.values())} seeds.",
        "",
    ]
    lines.append(_table(header, rows) if rows else "(no fused runs)")
    fusion = tables.fused.get("fusion")
    if fusion is not None:
        jump = fmt_fixed(fusion.largest_jump_ratio) if fusion.switch_counts else DASH
        dwell = f"{fusion.min_dwell:.2f} s" if _finite(fusion.min_dwell) else DASH
        lines += [
            "",
            "Switching of the fusion strategy (paper: PID -> ADRC after 12 s, ADRC -> FOADRC "
            "after 24 s, no chattering):",
            "",
            _table(
                ["Quantity", "Value"],
                [
                    ["switches per run", _switch_counts(fusion)],
                    ["active strategies", _strategy_sequences(fusion)],
                    ["switch times", _switch_times(fusion)],
                    ["minimum dwell (all runs)", dwell],
                    ["largest rudder jump at a switch / largest step-to-step change within 1 s", jump],
                ],
            ),
        ]
    return "\n".join(lines)


def _ratios(values: Iterable[float]) -> str:
    return " / ".join(fmt_fixed(v) for v in values)


def _settings(variant: str) -> str:
    return ", ".join(f"{name} {value:g}" for name, value in SWITCHING_VARIANTS.get(variant, {}).items())


def format_fused_against_fixed(tables: PaperTables) -> str:
    """Fig. 9 per segment: the fusion against the strategy the schedule assigns
    and against the best fixed strategy, and what the costs alone choose."""
    fusion = tables.fused.get("fusion")
    if fusion is None or any(s not in tables.fused for s in paper.STRATEGIES):
        return "### Fig. 9: fusion against the fixed strategies\n\n(no fused runs)"
    best = best_fixed_strategies(tables)
    to_scheduled = segment_ratios(fusion, tables, paper.FUSED_SCHEDULED_STRATEGIES)
    to_best = segment_ratios(fusion, tables, best)
    rows = []
    for i, ((start, end), (_, code)) in enumerate(zip(paper.FUSED_SEGMENTS, paper.FUSED_SCHEDULE)):
        scheduled, winner = paper.FUSED_SCHEDULED_STRATEGIES[i], best[i]
        rows.append(
            [
                f"SS{code} ({start + paper.SEGMENT_SETTLE:g}-{end:g} s)",
                f"{scheduled} {fmt_deg(tables.fused[scheduled].segment_peak[i].mean)}",
                f"{winner} {fmt_deg(tables.fused[winner].segment_peak[i].mean)}",
                fmt_deg(fusion.segment_peak[i].mean),
                fmt_fixed(to_scheduled[i]),
                fmt_fixed(to_best[i]),
            ]
        )
    sse = paper.STEADY_STATE_ERROR
    lines = [
        "### Fig. 9: fusion against the fixed strategies",
        "",
        "Seed-mean steady error per segment (deg). The sea-state schedule (paper Section 3.4) runs "
        f"{' / '.join(paper.FUSED_SCHEDULED_STRATEGIES)} at SS1 / SS3 / SS4 because each is good enough there and the "
        f"simpler ones come first; the best fixed strategy per segment is {' / '.join(best)}. The paper's "
        f"Table 3 has gaps of the same kind (PID / FOADRC = {sse[('PID', 'ss1')] / sse[('FOADRC', 'ss1')]:.2f} at "
        f"SS1, ADRC / FOADRC = {sse[('ADRC', 'ss3')] / sse[('FOADRC', 'ss3')]:.2f} at SS3), so a fusion "
        "that follows the schedule matches the strategy it runs, not the best one.",
        "",
        _table(
            ["Segment", "scheduled strategy", "best fixed strategy", "fusion", "fusion / scheduled", "fusion / best"],
            rows,
        ),
    ]
    if tables.fusion_variants:
        variant_rows = [
            ["defaults (the schedule decides)", _switch_counts(fusion), _ratios(to_best), fmt_deg(fusion.rmse.mean)]
        ]
        within = [
            variant for variant, row in tables.fusion_variants.items() if max(segment_ratios(row, tables, best)) <= 1.25
        ]
        for variant, row in tables.fusion_variants.items():
            variant_rows.append(
                [
                    f"`{variant}`: {_settings(variant)}",
                    _switch_counts(row),
                    _ratios(segment_ratios(row, tables, best)),
                    fmt_deg(row.rmse.mean),
                ]
            )
        verdict = (
            "none of them keeps every segment within 1.25 x of the best fixed strategy"
            if not within
            else "within 1.25 x of the best fixed strategy in every segment: " + ", ".join(within)
        )
        lines += [
            "",
            "The same fused run with the Eq. 26 costs alone deciding (no schedule bias, "
            f"`campaign.SWITCHING_VARIANTS`): {verdict}.",
            "",
            _table(
                [
                    "Supervisor settings",
                    "switches per run",
                    "fusion / best per segment (SS1 / SS3 / SS4)",
                    "RMSE (deg)",
                ],
                variant_rows,
            ),
        ]
    return "\n".join(lines)


def _cell_ratio(tables: PaperTables, a: tuple[str, str], b: tuple[str, str]) -> tuple[float, float] | None:
    """(ours, paper) of cell a over cell b of Table 3, if both are there."""
    if a not in tables.table3 or b not in tables.table3:
        return None
    sse = paper.STEADY_STATE_ERROR
    return tables.table3[a].peak.mean / tables.table3[b].peak.mean, sse[a] / sse[b]


def format_differences(tables: PaperTables) -> str:
    """Where the reproduction departs from the paper, beyond the tables' ratios."""
    lines = ["## Where this reproduction differs from the paper", ""]
    comparisons = [
        ('ADRC / FOADRC at SS4 (paper: "three times")', ("ADRC", "ss4"), ("FOADRC", "ss4")),
        ('ADRC / PID at SS3 (paper: "less than half")', ("ADRC", "ss3"), ("PID", "ss3")),
        ("FOADRC / ADRC at SS1", ("FOADRC", "ss1"), ("ADRC", "ss1")),
        ("PID SS4 / SS3", ("PID", "ss4"), ("PID", "ss3")),
    ]
    rows = []
    for label, a, b in comparisons:
        pair = _cell_ratio(tables, a, b)
        if pair is not None:
            rows.append([label, fmt_fixed(pair[0]), fmt_fixed(pair[1])])
    if rows:
        lines += ["Ratios between Table 3 cells (seed means):", "", _table(["Ratio", "ours", "paper"], rows), ""]
    calm = {
        st: tables.table3[(st, "no_disturbance")] for st in paper.STRATEGIES if (st, "no_disturbance") in tables.table3
    }
    ss1 = {st: tables.table3[(st, "ss1")] for st in paper.STRATEGIES if (st, "ss1") in tables.table3}
    if ss1:
        lines.append(
            "- At SS1 ours are "
            + " / ".join(fmt_fixed(c.peak.mean / c.paper) for c in ss1.values())
            + f" x the paper's ({' / '.join(ss1)}; "
            + " / ".join(fmt_deg(c.peak.mean) for c in ss1.values())
            + " deg): the wave gain is calibrated on SS3 and SS4."
        )
    lines += [
        "- The SS3 and SS4 columns share one wave realisation per seed: the paper-mode wave model draws "
        "its noise from a per-seed stream and the sea-state code sets the gain (so that a code change "
        "mid-run does not change the realisation). SS4 is SS3 scaled by the wave height ratio, with a "
        "stronger current; their ratios to the paper are nearly equal, and the six SS3/SS4 checks are "
        "about three independent ones.",
    ]
    if calm:
        lines.append(
            "- With no disturbance the paper's steady-state errors are exactly 0; ours (peak |e| over "
            f"{STEADY_START:g}-{STEP_DURATION:g} s) are "
            + ", ".join(f"{st} {fmt_deg(cell.peak.mean)} deg" for st, cell in calm.items())
            + ". ADRC's residual is an overshoot of the step that decays slowly (a time constant of about "
            "2 minutes), not an offset the ESO leaves."
        )
    lines += [
        "- The paper gives no controller gains and no disturbance model; the Calibration section lists "
        "what we chose and why.",
    ]
    return "\n".join(lines)


def format_figures(figures: Sequence[Path], out: Path) -> str:
    """The figures as Markdown images, paths relative to the report `out`."""
    lines = ["## Figures"]
    base = Path(out).resolve().parent
    for fig in figures:
        fig = Path(fig)
        caption = FIGURE_CAPTIONS.get(fig.stem, fig.stem.replace("_", " "))
        rel = Path(os.path.relpath(fig.resolve(), base)).as_posix()
        lines += ["", f"### {caption}", "", f"![{caption}]({rel})"]
    if not figures:
        lines += ["", "(no figures)"]
    return "\n".join(lines)


def _fmt_value(value: object) -> str:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    return f"{value:.4g}"


def format_calibration(calibration: Mapping[str, tuple[float, str]]) -> str:
    """Every calibration entry: name, value, why."""
    lines = ["## Calibration", "", "Values chosen for this reproduction where the paper is silent or ambiguous:", ""]
    if not calibration:
        lines.append("(none)")
    else:
        lines.append(
            _table(
                ["Name", "Value", "Why"],
                [[f"`{name}`", _fmt_value(value), why] for name, (value, why) in calibration.items()],
            )
        )
    return "\n".join(lines)


HOW_TO_READ = f"""## How to read

- Heading error e = ssa(psi_ref - psi) in degrees with the **true** heading (not the sensor's).
- **Steady-state error** (Table 3) is the **peak |e|** over the steady window {STEADY_START:g}-{STEP_DURATION:g} s
  of each step run (the paper's numbers behave like a peak, not a mean); mean |e|,
  |mean e| (the bias) and RMS e over the same window are in the second table. Peaks vary by 20-30 %
  from seed to seed (the std columns), hence mean ± std over seeds.
- **Response time** (Table 4): from the step until the heading first reaches 95 % of the 8 deg step,
  on the disturbance-free run.
- **Overshoot** (Table 5) is judged on the **seed-mean, low-frequency heading**: the headings are averaged
  over the seeds, then the wave band is removed with a centred moving average over one wave period
  (2 pi / w0); a single run's wave-induced swings are not overshoot.
- **Ratio** = ours / paper: 1 is a match, a dash means the paper's value is 0 or missing.
- **Fig. 9**: each segment's steady error is the peak |e| from {paper.SEGMENT_SETTLE:g} s after the sea state changes
  to the end of the segment (the sample at the end belongs to the next segment); the fusion should switch PID -> ADRC at 12 s and ADRC -> FOADRC at 24 s,
  once each (no chattering), and beat PID and ADRC over the run."""


def render_report(
    tables: PaperTables,
    figures: Sequence[Path],
    out: Path,
    calibration: Mapping[str, tuple[float, str]],
    run_info: Mapping[str, str],
    extra_sections: Sequence[str] = (),
) -> str:
    """The report's Markdown text (what :func:`write_report` writes to `out`);
    `extra_sections` (Markdown) come after the paper's Section 4.1."""
    sections = [
        f"# {TITLE}",
        "Paper: *Multi-strategy fusion based on sea state codes for AUV motion control*, Section 4.1. "
        "All numbers below are ours unless a column says *paper*.",
        format_run_info(run_info, tables.seeds),
        format_table3(tables),
        format_steady_statistics(tables),
        format_table4(tables),
        format_table5(tables),
        format_fused(tables),
        format_fused_against_fixed(tables),
        format_differences(tables),
        format_figures(figures, out),
        *extra_sections,
        format_calibration(calibration),
        HOW_TO_READ,
    ]
    return "\n\n".join(sections) + "\n"


def write_report(
    tables: PaperTables,
    figures: list[Path],
    out: Path,
    calibration: Mapping[str, tuple[float, str]],
    run_info: Mapping[str, str],
    extra_sections: Sequence[str] = (),
) -> Path:
    """Write the Markdown report to `out` (e.g. ``results/report.md``); returns `out`."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(render_report(tables, figures, out, calibration, run_info, extra_sections), encoding="utf-8")
    return out


__all__ = [
    "HOW_TO_READ",
    "fmt_deg",
    "fmt_fixed",
    "fmt_paper",
    "fmt_ratio",
    "fmt_spread",
    "format_calibration",
    "format_differences",
    "format_figures",
    "format_fused",
    "format_fused_against_fixed",
    "format_run_info",
    "format_steady_statistics",
    "format_table3",
    "format_table4",
    "format_table5",
    "render_report",
    "write_report",
]
