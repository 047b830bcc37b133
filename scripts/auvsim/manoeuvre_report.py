"""The manoeuvre matrix in the report: a Markdown section and one figure per family.

* :func:`format_manoeuvre_section`: the ``## Manoeuvres`` section, one table per
  manoeuvre (rows: sea-state code x code told / unknown) with the fusion's
  steady-window figures, the fixed laws' over the same window, the fusion /
  scheduled-strategy ratio and the verdict of :func:`auvsim.manoeuvres.criteria`,
  then the cases that miss a criterion;
* :func:`plot_manoeuvres`: one PNG per :attr:`~auvsim.manoeuvres.Manoeuvre.family`
  with the seed-mean heading of every strategy at one representative code,
  a zoom on the heading error over the steady windows and the fusion's active
  strategy.

Both take the :class:`~auvsim.manoeuvres.ManoeuvreRun` list returned by
:func:`auvsim.runners.run_jobs` over :func:`auvsim.manoeuvres.matrix_cases`
(any subset of cases and seeds).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import numpy as np

from . import angles, strategies
from .figures import COLORS, _save  # selects matplotlib's Agg backend
from .manoeuvres import (
    MANOEUVRES,
    MIN_DWELL,
    PEAK_RATIO,
    SEA_CHANGES,
    STEADY_LENGTH,
    SWITCH_GRACE,
    Manoeuvre,
    ManoeuvreRun,
    Verdict,
    criteria,
    group,
    sea_change_manoeuvre,
)

import matplotlib.pyplot as plt  # noqa: E402  (after auvsim.figures selected the backend)
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import SubFigure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

#: Table cell of a figure that is missing.
DASH: str = "-"
#: Sea-state code each fixed-sea panel shows.
REPRESENTATIVE_CODE: int = 3
#: Shading of the steady windows: (face colour, hatch) with the code told / unknown.
TOLD_WINDOW_STYLE: tuple[str, str] = ("0.75", "")
UNKNOWN_WINDOW_STYLE: tuple[str, str] = ("tab:purple", "///")
#: Families whose heading is drawn relative to the initial heading.
RELATIVE_FAMILIES: frozenset[str] = frozenset({"steps"})
#: Seconds of transient shown before the told window in the error zoom.
ZOOM_LEAD: float = 10.0

GroupKey = tuple[str, int, str, bool]


# ------------------------------------------------------------------ numbers


def fmt_deg(x: float | None) -> str:
    """A small angle with about two significant digits: ``0.58``, ``0.013``, ``1.5``, ``12``; 0 is ``0``."""
    if x is None or not math.isfinite(x):
        return DASH
    if x == 0:
        return "0"
    x = float(f"{x:.2g}")  # round first: 0.00997 -> 0.010, 0.9996 -> 1.0
    magnitude = abs(x)
    if magnitude >= 10:
        return f"{x:.0f}"
    if magnitude >= 1:
        return f"{x:.1f}"
    decimals = 1 - math.floor(math.log10(magnitude))
    return f"{x:.{decimals}f}"


def fmt_ratio(x: float | None) -> str:
    """A ratio with two decimals (``1.05``)."""
    return DASH if x is None or not math.isfinite(x) else f"{x:.2f}"


def fmt_range(values: Sequence[int]) -> str:
    """``"0"`` if all values are equal, else ``"min-max"``."""
    if not values:
        return DASH
    lo, hi = min(values), max(values)
    return f"{lo}" if lo == hi else f"{lo}-{hi}"


def _seed_mean(values: Sequence[float]) -> float:
    return float(np.mean(values)) if values else math.nan


# ------------------------------------------------------------ the manoeuvres


def ordered_manoeuvres(runs: Sequence[ManoeuvreRun]) -> list[Manoeuvre]:
    """The manoeuvres present in `runs`: :data:`MANOEUVRES` order, then the sea
    changes in :data:`SEA_CHANGES` order, then any other in order of appearance."""
    present: dict[str, Manoeuvre] = {}
    for r in runs:
        present.setdefault(r.case.manoeuvre.name, r.case.manoeuvre)
    order = list(MANOEUVRES) + [sea_change_manoeuvre(after).name for _, after in SEA_CHANGES]
    rank = {name: i for i, name in enumerate(order)}
    names = sorted(present, key=lambda n: (rank.get(n, len(rank)), list(present).index(n)))
    return [present[n] for n in names]


def _codes(runs: Sequence[ManoeuvreRun], manoeuvre: Manoeuvre) -> list[int]:
    return sorted({r.case.code for r in runs if r.case.manoeuvre.name == manoeuvre.name})


def _code_label(manoeuvre: Manoeuvre, code: int) -> str:
    """``3``, or ``1 -> 4`` for a sea-state change."""
    return f"{code} -> {manoeuvre.sea_change[1]}" if manoeuvre.sea_change else f"{code}"


def _window_text(start: float) -> str:
    return f"{start:g}-{start + STEADY_LENGTH:g} s"


def _codes_text(codes: Sequence[int]) -> str:
    """``0-5`` for a contiguous run of codes, else ``0, 2, 5``."""
    if len(codes) > 2 and list(codes) == list(range(codes[0], codes[-1] + 1)):
        return f"{codes[0]}-{codes[-1]}"
    return ", ".join(map(str, codes))


def _seeds_text(runs: Sequence[ManoeuvreRun]) -> str:
    groups = group(runs)
    counts = sorted({len(v) for v in groups.values()})
    seeds = sorted({r.seed for r in runs})
    count = f"{counts[0]}" if len(counts) == 1 else f"{counts[0]}-{counts[-1]}"
    listed = f"{seeds[0]}-{seeds[-1]}" if seeds == list(range(seeds[0], seeds[-1] + 1)) else ", ".join(map(str, seeds))
    return f"{count} seed{'s' if counts[-1] != 1 else ''} per case (plant seeds {listed})"


# ------------------------------------------------------------------ verdicts


def _verdicts(groups: Mapping[GroupKey, list[ManoeuvreRun]], schedule: Mapping[int, int]) -> dict[GroupKey, Verdict]:
    """The verdict of every fusion case whose scheduled law and PID ran too."""
    complete: dict[GroupKey, list[ManoeuvreRun]] = {}
    for key, fused in groups.items():
        name, code, strategy, _ = key
        if strategy != "fusion":
            continue
        final = fused[0].case.final_code
        if final not in schedule:
            continue
        scheduled = strategies.name_of(schedule[final])
        needed = [(name, code, scheduled, True), (name, code, "PID", True)]
        if all(k in groups for k in needed):
            complete[key] = fused
            complete.update({k: groups[k] for k in needed})
    return {v.case.key: v for v in criteria(complete, schedule)}


def verdict_text(verdict: Verdict | None) -> str:
    """``ok``, the failures joined by ``; ``, or a dash without a verdict."""
    if verdict is None:
        return DASH
    return "; ".join(verdict.failures) or "ok"


# --------------------------------------------------------------------- text


def _intro(runs: Sequence[ManoeuvreRun], manoeuvres: Sequence[Manoeuvre]) -> list[str]:
    windows = [
        f"{m.title}: {_window_text(m.steady_start)} told, {_window_text(m.steady_start_unknown)} unknown"
        for m in manoeuvres
    ]
    codes = sorted({r.case.code for r in runs if r.case.manoeuvre.sea_change is None})
    changes = [_code_label(m, c) for m in manoeuvres if m.sea_change is not None for c in _codes(runs, m)]
    fixed_sea = f"at sea-state codes {_codes_text(codes)}" if codes else ""
    changing = f"a 90 deg turn during which the sea-state code changes ({', '.join(changes)})" if changes else ""
    return [
        "The manoeuvre matrix runs heading steps, a turn through north and a zig-zag "
        f"{', and '.join(x for x in (fixed_sea, changing) if x)}, each with PID, ADRC and FOADRC alone and with "
        "the fusion, the sea-state code told to the controller (told) or not (unknown: the controller's "
        f"estimator decides). {_seeds_text(runs)}. The fixed laws do not read the code, so they run once per "
        "case (told) and are judged over both windows.",
        "",
        f"Every manoeuvre is judged over a {STEADY_LENGTH:g} s steady window after its transient, which opens "
        "later with the code unknown (the estimator has to settle and the fusion to switch first):",
        "",
        *[f"- {w}" for w in windows],
        "",
        "Criteria for each fusion case, over its window:",
        "",
        f"- peak: the fusion's seed-mean peak |e| at most {PEAK_RATIO:g} x that of the strategy the true "
        "sea-state code schedules, and not above PID's (when the schedule does not pick PID);",
        "- offset: per seed, |mean e| <= max(0.05 deg, 0.1 x the scheduled strategy's peak |e| of the same seed);",
        f"- switching: at most one switch from {SWITCH_GRACE:g} s after the last reference change on, no two "
        f"switches closer than {MIN_DWELL:g} s, and every switch bumpless (the rudder change at the switch no "
        "larger than the largest sample-to-sample change in the second before it).",
        "",
        "Columns: code is the sea-state code (before -> after for a sea-state change); the scheduled strategy "
        "is the one the final code selects; peak |e| and RMSE are seed means, |mean e| is the worst seed, "
        "switches counts every switch of a run (range over the seeds); the fixed laws' peak / RMSE are over the "
        "same window as the row; ratio is the fusion's peak over the scheduled strategy's. Angles in deg.",
    ]


_HEADER = (
    "code",
    "code to controller",
    "scheduled",
    "fusion peak |e|",
    "fusion |mean e| (worst seed)",
    "fusion RMSE",
    "switches per seed",
    *(f"{s} peak / RMSE" for s in strategies.FIXED),
    "fusion / scheduled",
    "verdict",
)


def _fixed_cell(groups: Mapping[GroupKey, list[ManoeuvreRun]], key: GroupKey, told: bool) -> str:
    runs = groups.get(key, [])
    if not runs:
        return DASH
    w = [r.window(told) for r in runs]
    return f"{fmt_deg(_seed_mean([x.peak for x in w]))} / {fmt_deg(_seed_mean([x.rmse for x in w]))}"


def _row(
    groups: Mapping[GroupKey, list[ManoeuvreRun]],
    verdicts: Mapping[GroupKey, Verdict],
    schedule: Mapping[int, int],
    manoeuvre: Manoeuvre,
    code: int,
    told: bool,
) -> list[str]:
    key = (manoeuvre.name, code, "fusion", told)
    fused = groups.get(key, [])
    final = manoeuvre.sea_change[1] if manoeuvre.sea_change else code
    scheduled = strategies.name_of(schedule[final]) if final in schedule else DASH
    w = [r.window(told) for r in fused]
    verdict = verdicts.get(key)
    return [
        _code_label(manoeuvre, code),
        "told" if told else "unknown",
        scheduled,
        fmt_deg(_seed_mean([x.peak for x in w])),
        fmt_deg(max((abs(x.mean) for x in w), default=math.nan)),
        fmt_deg(_seed_mean([x.rmse for x in w])),
        fmt_range([len(r.switches) for r in fused]),
        *(_fixed_cell(groups, (manoeuvre.name, code, s, True), told) for s in strategies.FIXED),
        fmt_ratio(verdict.ratio_to_scheduled if verdict else None),
        verdict_text(verdict),
    ]


def _table(rows: Sequence[Sequence[str]]) -> list[str]:
    def line(cells: Sequence[str]) -> str:
        return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"

    return [line(_HEADER), "|" + "|".join("---" for _ in _HEADER) + "|", *(line(r) for r in rows)]


def manoeuvre_table(
    groups: Mapping[GroupKey, list[ManoeuvreRun]],
    verdicts: Mapping[GroupKey, Verdict],
    schedule: Mapping[int, int],
    manoeuvre: Manoeuvre,
) -> list[str]:
    """The Markdown lines of one manoeuvre's table (heading, windows, table);
    `groups` from :func:`~auvsim.manoeuvres.group`, `verdicts` by case key."""
    codes = sorted({code for name, code, _, _ in groups if name == manoeuvre.name})
    rows = [_row(groups, verdicts, schedule, manoeuvre, code, told) for code in codes for told in (True, False)]
    windows = (
        f"steady window {_window_text(manoeuvre.steady_start)} (told), "
        f"{_window_text(manoeuvre.steady_start_unknown)} (unknown)"
    )
    return [f"### {manoeuvre.title}", "", f"{windows}.", "", *_table(rows)]


def _summary(verdicts: Mapping[GroupKey, Verdict], manoeuvres: Sequence[Manoeuvre]) -> list[str]:
    """How many fusion cases meet every criterion, and the failures of the others."""
    rank = {m.name: i for i, m in enumerate(manoeuvres)}
    ordered = sorted(
        verdicts.values(), key=lambda v: (rank.get(v.case.manoeuvre.name, len(rank)), v.case.code, not v.case.told)
    )
    failing = [v for v in ordered if v.failures]
    lines = [f"{len(ordered) - len(failing)} of {len(ordered)} fusion cases meet every criterion."]
    if failing:
        lines += ["", "Cases that do not:", ""]
        lines += [
            f"- {v.case.manoeuvre.title}, code {_code_label(v.case.manoeuvre, v.case.code)}, "
            f"{'told' if v.case.told else 'unknown'}: {verdict_text(v)}"
            for v in failing
        ]
    return lines


def format_manoeuvre_section(runs: Sequence[ManoeuvreRun], schedule: Mapping[int, int]) -> str:
    """The ``## Manoeuvres`` Markdown section of the report.

    Args:
        runs: the matrix's runs (any subset of :func:`~auvsim.manoeuvres.matrix_cases` and seeds).
        schedule: the fusion's strategy code per sea-state code
            (:func:`~auvsim.strategies.declared_schedule`).
    """
    runs = list(runs)
    if not runs:
        return "## Manoeuvres\n\nNo manoeuvre runs.\n"
    manoeuvres = ordered_manoeuvres(runs)
    groups = group(runs)
    verdicts = _verdicts(groups, schedule)
    lines = ["## Manoeuvres", "", *_intro(runs, manoeuvres)]
    for m in manoeuvres:
        lines += ["", *manoeuvre_table(groups, verdicts, schedule, m)]
    lines += ["", *_summary(verdicts, manoeuvres)]
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------ figures


def _slug(family: str) -> str:
    return re.sub(r"[^a-z0-9]+", "_", family.lower()).strip("_")


def _families(manoeuvres: Sequence[Manoeuvre]) -> dict[str, list[Manoeuvre]]:
    out: dict[str, list[Manoeuvre]] = {}
    for m in manoeuvres:
        out.setdefault(m.family, []).append(m)
    return out


def _panel_code(runs: Sequence[ManoeuvreRun], manoeuvre: Manoeuvre) -> int:
    """:data:`REPRESENTATIVE_CODE` for a fixed sea (or the nearest code that ran);
    a sea change's own code."""
    codes = _codes(runs, manoeuvre)
    if manoeuvre.sea_change is not None:
        return codes[0]
    return min(codes, key=lambda c: (abs(c - REPRESENTATIVE_CODE), c))


def _display_offset(manoeuvre: Manoeuvre) -> float:
    """Added to the unwrapped heading for display: minus the initial heading for
    the relative families, else the multiple of 360 deg that puts the initial
    heading in (-180, 180] (350 deg shows as -10 deg)."""
    initial = manoeuvre.initial_heading_deg
    return -initial if manoeuvre.family in RELATIVE_FAMILIES else float(angles.ssa_deg(initial)) - initial


def _heading(run: ManoeuvreRun, offset: float) -> np.ndarray:
    return run.trace_heading_deg + offset


def _reference(run: ManoeuvreRun, offset: float) -> np.ndarray:
    """The reference next to the displayed heading: heading + ssa(reference - heading)."""
    return _heading(run, offset) + angles.ssa_deg(run.trace_reference_deg - run.trace_heading_deg)


def _mean_trace(
    runs: Sequence[ManoeuvreRun], signal: Callable[[ManoeuvreRun], np.ndarray]
) -> tuple[np.ndarray, np.ndarray]:
    """Time and seed mean of ``signal(run)`` (runs truncated to the shortest)."""
    n = min(len(r.trace_time) for r in runs)
    return runs[0].trace_time[:n], np.mean(np.vstack([signal(r)[:n] for r in runs]), axis=0)


def _error(run: ManoeuvreRun) -> np.ndarray:
    return angles.ssa_deg(run.trace_reference_deg - run.trace_heading_deg)


#: (legend label, case strategy, told, line style, width, alpha, zorder) of each curve: the fusion
#: under the fixed laws, so that a fixed law it runs shows on top of it.
_CURVES: tuple[tuple[str, str, bool, str, float, float, float], ...] = (
    ("fusion (code told)", "fusion", True, "-", 3.4, 0.4, 2.0),
    ("fusion (code unknown)", "fusion", False, "--", 2.4, 1.0, 2.5),
    *((s, s, True, "-", 1.2, 1.0, 3.0) for s in strategies.FIXED),
)


def _shade_windows(ax: Axes, manoeuvre: Manoeuvre) -> None:
    for start, (color, hatch) in (
        (manoeuvre.steady_start, TOLD_WINDOW_STYLE),
        (manoeuvre.steady_start_unknown, UNKNOWN_WINDOW_STYLE),
    ):
        if hatch:
            ax.axvspan(start, start + STEADY_LENGTH, facecolor="none", edgecolor=color, hatch=hatch, alpha=0.25, lw=0)
        else:
            ax.axvspan(start, start + STEADY_LENGTH, color=color, alpha=0.3, lw=0)
    if manoeuvre.sea_change is not None:
        ax.axvline(manoeuvre.sea_change[0], color="k", lw=0.9, ls=":")


def _plot_headings(
    ax: Axes, zoom: Axes, groups: Mapping[GroupKey, list[ManoeuvreRun]], manoeuvre: Manoeuvre, code: int
) -> None:
    offset = _display_offset(manoeuvre)
    zoom_values: list[np.ndarray] = []
    zoom_from = max(0.0, manoeuvre.steady_start - ZOOM_LEAD)
    reference_drawn = False
    for _, strategy, told, ls, lw, alpha, z in _CURVES:
        runs = groups.get((manoeuvre.name, code, strategy, told), [])
        if not runs:
            continue
        if not reference_drawn:
            ax.plot(runs[0].trace_time, _reference(runs[0], offset), color="k", ls=":", lw=1.3, zorder=6)
            reference_drawn = True
        color = COLORS[strategy]
        t, h = _mean_trace(runs, lambda r: _heading(r, offset))
        ax.plot(t, h, color=color, ls=ls, lw=lw, alpha=alpha, zorder=z)
        t, e = _mean_trace(runs, _error)
        zoom.plot(t, e, color=color, ls=ls, lw=lw * 0.8, alpha=alpha, zorder=z)
        zoom_values.append(e[t >= manoeuvre.steady_start])
    if not reference_drawn:
        ax.text(0.5, 0.5, "no runs", transform=ax.transAxes, ha="center", va="center", color="0.4")
        return
    zoom.axhline(0.0, color="k", ls=":", lw=1.0)
    worst = max((float(np.max(np.abs(v))) for v in zoom_values if v.size), default=0.1)
    zoom.set_ylim(-1.3 * worst, 1.3 * worst)
    zoom.set_xlim(zoom_from, manoeuvre.stop_time)
    ax.set_xlim(0.0, manoeuvre.stop_time)


def _plot_active(
    ax: Axes, groups: Mapping[GroupKey, list[ManoeuvreRun]], manoeuvre: Manoeuvre, code: int, seed: int
) -> None:
    """The fusion's active strategy of `seed` (else its first seed), code told and unknown."""
    for told, ls, lw in ((True, "-", 2.6), (False, "--", 1.5)):
        runs = groups.get((manoeuvre.name, code, "fusion", told), [])
        if runs:
            run = next((r for r in runs if r.seed == seed), runs[0])
            ax.step(
                run.trace_time,
                run.trace_active,
                where="post",
                color=COLORS["fusion"],
                ls=ls,
                lw=lw,
                alpha=0.45 if told else 1.0,
            )
    ax.set_yticks([strategies.CODES[s] for s in strategies.FIXED], list(strategies.FIXED))
    ax.set_ylim(0.5, 3.5)
    ax.set_xlim(0.0, manoeuvre.stop_time)


def _panel_title(manoeuvre: Manoeuvre, code: int) -> str:
    if manoeuvre.sea_change is not None:
        return f"{manoeuvre.title}: sea-state code {code} -> {manoeuvre.sea_change[1]}"
    return f"{manoeuvre.title}, sea-state code {code}"


def _plot_panel(
    sub: SubFigure, groups: Mapping[GroupKey, list[ManoeuvreRun]], manoeuvre: Manoeuvre, code: int, seed: int
) -> None:
    """Heading and active strategy of one manoeuvre at one code on a common
    time axis, then the error zoom on its own."""
    ax, active, zoom = sub.subplots(3, 1, height_ratios=(2.2, 0.8, 1.3))
    active.sharex(ax)
    _plot_headings(ax, zoom, groups, manoeuvre, code)
    _plot_active(active, groups, manoeuvre, code, seed)
    relative = manoeuvre.family in RELATIVE_FAMILIES
    ax.set_ylabel("heading change [deg]" if relative else "heading [deg]")
    ax.set_title(_panel_title(manoeuvre, code), fontsize=10)
    zoom.set_ylabel("e [deg]")
    zoom.set_title(
        "zoom from 10 s before the told window: heading error e = ssa(reference - heading), seed means", fontsize=8.5
    )
    zoom.set_xlabel("time [s]")
    active.set_ylabel(f"active (seed {seed})", fontsize=8.5)
    active.set_title(f"fusion's active strategy, seed {seed}", fontsize=8.5)
    active.set_xlabel("time [s]")
    ax.tick_params(labelbottom=False)
    for a in (ax, zoom, active):
        _shade_windows(a, manoeuvre)
        a.grid(True, alpha=0.4)


def _legend_handles(sea_change: bool) -> list:
    handles: list = [
        Line2D([], [], color=COLORS[s], ls=ls, lw=min(lw, 2.4), alpha=alpha, label=label)
        for label, s, _, ls, lw, alpha, _z in _CURVES
    ]
    handles += [
        Line2D([], [], color="k", ls=":", lw=1.3, label="reference"),
        Patch(color=TOLD_WINDOW_STYLE[0], alpha=0.3, lw=0, label="steady window (told)"),
        Patch(
            facecolor="none",
            edgecolor=UNKNOWN_WINDOW_STYLE[0],
            hatch=UNKNOWN_WINDOW_STYLE[1],
            alpha=0.5,
            label="steady window (unknown)",
        ),
    ]
    if sea_change:
        handles.append(Line2D([], [], color="k", ls=":", lw=0.9, label="sea-state change"))
    return handles


def plot_family(runs: Sequence[ManoeuvreRun], family: str, manoeuvres: Sequence[Manoeuvre], out_dir: Path) -> Path:
    """One family's figure, ``out_dir/manoeuvres_<family>.png`` (panels on two
    columns), from `runs` of the `manoeuvres` of that family."""
    groups = group(runs)
    ncols = 1 if len(manoeuvres) == 1 else 2
    nrows = math.ceil(len(manoeuvres) / ncols)
    fig = plt.figure(figsize=(8.5 * ncols if ncols > 1 else 11, 7.2 * nrows + 0.9), layout="constrained")
    subs = np.atleast_1d(fig.subfigures(nrows, ncols, squeeze=False)).ravel()
    seed = min(r.seed for r in runs)
    for sub, m in zip(subs, manoeuvres):
        _plot_panel(sub, groups, m, _panel_code(runs, m), seed)
    for sub in subs[len(manoeuvres) :]:
        sub.set_visible(False)
    n_seeds = max((len(v) for v in groups.values()), default=0)
    fig.suptitle(
        f"Manoeuvres, {family}: heading and error as seed means of {n_seeds} seed(s), "
        f"fusion's active strategy of seed {seed}",
        fontsize=12,
    )
    fig.legend(
        handles=_legend_handles(any(m.sea_change for m in manoeuvres)), loc="outside lower center", ncol=5, fontsize=9
    )
    return _save(fig, Path(out_dir) / f"manoeuvres_{_slug(family)}.png")


def plot_manoeuvres(runs: Sequence[ManoeuvreRun], out_dir: Path) -> list[Path]:
    """One PNG per manoeuvre family present in `runs` ("steps", "turn through
    north", "zig-zag", "sea-state change in a turn"), each panel at one code
    (:data:`REPRESENTATIVE_CODE` in a fixed sea, a sea change's own code):
    the seed-mean heading of PID, ADRC, FOADRC and the fusion with the code
    told and unknown (dashed) with the reference and the steady windows, a zoom
    on the heading error, and the fusion's active strategy (smallest seed).
    Returns the paths."""
    runs = list(runs)
    families = _families(ordered_manoeuvres(runs))
    return [plot_family(runs, family, members, Path(out_dir)) for family, members in families.items()]


__all__ = [
    "fmt_deg",
    "format_manoeuvre_section",
    "manoeuvre_table",
    "ordered_manoeuvres",
    "plot_family",
    "plot_manoeuvres",
    "verdict_text",
]
