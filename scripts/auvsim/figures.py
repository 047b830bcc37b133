"""The paper's Section 4.1 figures (Fig. 7-9) from the campaign's runs.

Every function takes the :class:`~auvsim.campaign.RunRecord` list returned by
:func:`~auvsim.campaign.run_paper_cases` (any mix of cases and seeds) and writes
PNG files (matplotlib Agg backend, no display needed):

* :func:`fig7_wave_heights`: ``fig7_wave_height.png``, the wave elevation of
  sea states 1, 3 and 4 with the significant wave height, and the sea-state
  schedule of the fused run (in the spirit of Fig. 7 (a) and (b));
* :func:`fig8_step_responses`: ``fig8_step_responses.png`` (Fig. 8 (a-d) on a
  2x2 grid) plus one larger figure per case, ``fig8a_no_disturbance.png`` ...
  ``fig8d_ss4.png``, with a zoom on the steady window;
* :func:`fig9_fusion`: ``fig9_fusion.png``, the fused 36 s run (Fig. 9);
* :func:`all_figures`: all of the above.

A case missing from the records leaves its panel empty with a note, so the
functions also work on partial campaigns.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after selecting the backend)
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402

from . import metrics, paper, strategies  # noqa: E402
from .campaign import STEADY_START, Case, RunRecord, by_case  # noqa: E402

#: Resolution of every PNG.
DPI: int = 120
#: Line colour of each strategy (the paper's Fig. 11-12: PID green, ADRC blue, FOADRC red).
COLORS: dict[str, str] = {"PID": "tab:green", "ADRC": "tab:blue", "FOADRC": "tab:red", "fusion": "tab:purple"}
#: Colour of each sea state (Fig. 7 (a): SS1 green, SS3 blue, SS4 red).
SEA_STATE_COLORS: dict[int, str] = {1: "tab:green", 3: "tab:blue", 4: "tab:red"}
#: Panel title of each step scenario.
CASE_TITLES: dict[str, str] = {
    "no_disturbance": "no disturbance",
    "ss1": "sea state 1",
    "ss3": "sea state 3",
    "ss4": "sea state 4",
}
#: Fig. 8 sub-figure letter of each step scenario.
CASE_LETTERS: dict[str, str] = {"no_disturbance": "a", "ss1": "b", "ss3": "c", "ss4": "d"}
#: Smallest half-height of the Fig. 8 zoom around the target, deg.
ZOOM_MIN_HALF_RANGE: float = 0.1
#: Wave period of the paper-mode wave model, s (w0 = 0.8 rad/s), used to smooth |e| in Fig. 9.
WAVE_PERIOD: float = metrics.WAVE_PERIOD


# ------------------------------------------------------------------ helpers


def _pick_seed(groups: dict[Case, list[RunRecord]], cases: Iterable[Case], seed: int | None) -> int | None:
    """`seed` if given, else the smallest seed present in every one of `cases` that has runs."""
    if seed is not None:
        return seed
    seed_sets = [{r.seed for r in groups[c]} for c in cases if c in groups]
    if not seed_sets:
        return None
    common = set.intersection(*seed_sets)
    return min(common) if common else min(min(s) for s in seed_sets)


def _run(groups: dict[Case, list[RunRecord]], case: Case, seed: int | None) -> RunRecord | None:
    for r in groups.get(case, []):
        if r.seed == seed:
            return r
    runs = groups.get(case, [])
    return runs[0] if runs else None


def _seed_mean(runs: Sequence[RunRecord], attr: str) -> tuple[np.ndarray, np.ndarray]:
    """Time and mean over runs of a signal (runs truncated to the shortest)."""
    n = min(len(r.time) for r in runs)
    return runs[0].time[:n], np.mean(np.vstack([getattr(r, attr)[:n] for r in runs]), axis=0)


def _seed_mean_abs_error(runs: Sequence[RunRecord]) -> tuple[np.ndarray, np.ndarray]:
    """Time and mean over runs of |e| (deg)."""
    n = min(len(r.time) for r in runs)
    return runs[0].time[:n], np.mean(np.vstack([np.abs(r.error_deg[:n]) for r in runs]), axis=0)


def _moving_average(x: np.ndarray, time: np.ndarray, window_s: float) -> np.ndarray:
    """Centred moving average over `window_s` seconds, shrinking at the ends (no phase lag)."""
    if len(time) < 2:
        return x.copy()
    dt = float(np.median(np.diff(time)))
    half = max(0, int(round(window_s / dt / 2.0)))
    if half == 0:
        return x.copy()
    c = np.concatenate(([0.0], np.cumsum(x, dtype=np.float64)))
    i = np.arange(len(x))
    lo = np.clip(i - half, 0, len(x))
    hi = np.clip(i + half + 1, 0, len(x))
    return (c[hi] - c[lo]) / (hi - lo)


def _no_data(ax: Axes, what: str) -> None:
    ax.text(0.5, 0.5, f"no runs for {what}", transform=ax.transAxes, ha="center", va="center", color="0.4")


def _save(fig: plt.Figure, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def label_span(ax: Axes, start: float, end: float, text: str, color: str) -> None:
    """`text` centred over the time span ``[start, end]``, at the top of `ax`."""
    ax.text(
        (start + end) / 2,
        0.97,
        text,
        transform=ax.get_xaxis_transform(),
        ha="center",
        va="top",
        fontsize=9,
        color=color,
    )


def _shade_segments(ax: Axes, label: bool = False) -> None:
    """Sea-state segments of the fused run as light bands with SS labels."""
    for (start, end), (_, code) in zip(paper.FUSED_SEGMENTS, paper.FUSED_SCHEDULE):
        ax.axvspan(start, end, color=SEA_STATE_COLORS[code], alpha=0.06, lw=0)
        if start > 0:
            ax.axvline(start, color="0.5", lw=0.8, ls=":")
        if label:
            label_span(ax, start, end, f"SS{code}", SEA_STATE_COLORS[code])


# ------------------------------------------------------------------- Fig. 7


def fig7_wave_heights(
    records: Sequence[RunRecord], out: Path, *, seed: int | None = None, strategy: str = "PID"
) -> Path:
    """Fig. 7 in spirit: wave elevation (m) of SS1, SS3, SS4 with the significant wave height.

    One panel per sea state shows the elevation record of the step-case run of
    `strategy` (seed `seed`, default the smallest) with the significant wave
    height Hs and the +-Hs/2 band; a bar panel compares 4 std(elevation) of
    every seed's record with the table Hs; a last panel shows the fused run's
    sea-state code and Hs over time (Fig. 7 (b)). Writes
    ``out/fig7_wave_height.png`` and returns its path.
    """
    groups = by_case(records)
    scenarios = ("ss1", "ss3", "ss4")
    cases = [Case(s, strategy) for s in scenarios]
    seed = _pick_seed(groups, cases, seed)
    fig = plt.figure(figsize=(11, 10), constrained_layout=True)
    grid = fig.add_gridspec(4, 2, height_ratios=(1, 1, 1, 1.15))
    axes = [fig.add_subplot(grid[i, :]) for i in range(3)]
    for i, ax in enumerate(axes[1:], 1):
        ax.sharex(axes[0])
    bars_ax = fig.add_subplot(grid[3, 0])
    sched_ax = fig.add_subplot(grid[3, 1])

    hs_table: list[float] = []
    hs_measured: list[list[float]] = []
    for ax, scenario, case in zip(axes, scenarios, cases):
        code = int(scenario[2:])
        color = SEA_STATE_COLORS[code]
        run = _run(groups, case, seed)
        if run is None:
            _no_data(ax, case.label)
            hs_table.append(np.nan)
            hs_measured.append([])
            ax.set_ylabel("elevation [m]")
            continue
        hs = float(np.median(run.significant_wave_height))
        hs_table.append(hs)
        hs_measured.append([4.0 * float(np.std(r.wave_elevation)) for r in groups[case]])
        ax.fill_between(run.time, -hs / 2, hs / 2, color=color, alpha=0.12, lw=0, label="$\\pm H_s/2$ band")
        ax.plot(run.time, run.wave_elevation, color=color, lw=1.2, label="wave elevation $\\zeta(t)$")
        ax.axhline(hs, color="k", ls="--", lw=1.0, label=f"$H_s$ = {hs:.3g} m")
        ax.axhline(0.0, color="0.6", lw=0.6)
        lim = max(hs, float(np.max(np.abs(run.wave_elevation)))) * 1.15 or 1.0
        ax.set_ylim(-lim, lim)
        ax.set_ylabel("elevation [m]")
        ax.set_title(
            f"Sea state {code}: wave elevation, seed {run.seed} (4 std = {4 * np.std(run.wave_elevation):.3g} m)",
            fontsize=10,
        )
        ax.grid(True, alpha=0.4)
        ax.legend(loc="lower right", fontsize=8, ncol=3, framealpha=0.9)
    axes[-1].set_xlabel("time [s]")
    for ax in axes[:-1]:
        ax.tick_params(labelbottom=False)

    x = np.arange(len(scenarios))
    width = 0.38
    bars_ax.bar(x - width / 2, hs_table, width, color="0.6", label="table $H_s$")
    means = [float(np.mean(v)) if v else np.nan for v in hs_measured]
    stds = [float(np.std(v)) if v else 0.0 for v in hs_measured]
    n_seeds = max((len(v) for v in hs_measured), default=0)
    bars_ax.bar(
        x + width / 2,
        means,
        width,
        yerr=stds,
        capsize=4,
        color=[SEA_STATE_COLORS[int(s[2:])] for s in scenarios],
        label=f"4 std($\\zeta$), mean $\\pm$ std of {n_seeds} seed(s)",
    )
    bars_ax.set_xticks(x, [f"SS{s[2:]}" for s in scenarios])
    bars_ax.set_ylabel("wave height [m]")
    bars_ax.set_title("Significant wave height: record vs table", fontsize=10)
    bars_ax.grid(True, axis="y", alpha=0.4)
    bars_ax.legend(fontsize=8, loc="upper left")

    fused_runs = next((groups[c] for c in groups if c.scenario == "fused"), [])
    if fused_runs:
        run = fused_runs[0]
        sched_ax.step(run.time, run.sea_state, where="post", color="k", lw=1.6, label="sea-state code")
        sched_ax.set_ylabel("sea-state code [-]")
        sched_ax.set_yticks([0, 1, 2, 3, 4])
        sched_ax.set_ylim(-0.2, 4.6)
        twin = sched_ax.twinx()
        twin.plot(run.time, run.significant_wave_height, color="tab:orange", lw=1.2, ls="--", label="$H_s$")
        twin.set_ylabel("$H_s$ [m]", color="tab:orange")
        twin.set_ylim(bottom=0.0)
        _shade_segments(sched_ax)
        lines = sched_ax.get_legend_handles_labels()
        lines2 = twin.get_legend_handles_labels()
        sched_ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], fontsize=8, loc="upper left")
    else:
        _no_data(sched_ax, "the fused scenario")
    sched_ax.set_xlabel("time [s]")
    sched_ax.set_title("Fused run: sea-state code vs time (cf. Fig. 7 (b))", fontsize=10)
    sched_ax.grid(True, alpha=0.4)

    fig.suptitle(
        f"In the spirit of Fig. 7: wave height per sea state (step-case runs, {strategy}, seed {seed})", fontsize=12
    )
    return _save(fig, Path(out) / "fig7_wave_height.png")


# ------------------------------------------------------------------- Fig. 8


def _zoom_half_range(means: dict[str, tuple[np.ndarray, np.ndarray]], target: float) -> float:
    """Half-height of the zoom (deg): the seed means' largest steady-window excursion
    from the target plus a margin, at least ZOOM_MIN_HALF_RANGE, rounded up to a nice step."""
    worst = 0.0
    for t, h in means.values():
        w = t >= STEADY_START
        if np.any(w):
            worst = max(worst, float(np.max(np.abs(h[w] - target))))
    half = max(ZOOM_MIN_HALF_RANGE, 1.3 * worst)
    for nice in (0.1, 0.2, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0):
        if half <= nice:
            return nice
    return float(np.ceil(half))


def _fig8_legend(fig: plt.Figure, seed: int | None, n_seeds: int) -> None:
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=COLORS[s], lw=2.0, label=s) for s in paper.STRATEGIES]
    handles += [
        Line2D([], [], color="k", ls="--", lw=1.1, label="reference"),
        Line2D([], [], color="0.4", lw=0.8, alpha=0.6, label=f"thin: seed {seed}"),
        Line2D([], [], color="0.4", lw=2.0, label=f"thick: mean of {n_seeds} seeds"),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=9)


def _plot_step_case(ax: Axes, zoom: Axes, groups: dict[Case, list[RunRecord]], scenario: str, seed: int | None) -> int:
    """Full response on `ax`, zoom on the seed means around the target on `zoom`;
    returns the largest number of seeds of a strategy."""
    letter = CASE_LETTERS.get(scenario, "?")
    ax.set_title(f"Fig. 8 ({letter}): {CASE_TITLES.get(scenario, scenario)}", fontsize=10)
    ax.set_ylabel("heading [deg]")
    zoom.set_xlabel("time [s]")
    zoom.set_ylabel("heading [deg]")
    for a in (ax, zoom):
        a.grid(True, alpha=0.4)
    runs_by_strategy = {s: groups[Case(scenario, s)] for s in paper.STRATEGIES if Case(scenario, s) in groups}
    if not runs_by_strategy:
        _no_data(ax, scenario)
        return 0
    any_run = next(iter(runs_by_strategy.values()))[0]
    steady = any_run.time >= STEADY_START
    target = float(np.median(any_run.reference_deg[steady])) if np.any(steady) else float(any_run.reference_deg[-1])
    t_end = float(any_run.time[-1])
    means = {s: _seed_mean(runs, "heading_deg") for s, runs in runs_by_strategy.items()}
    for a in (ax, zoom):
        a.plot(any_run.time, any_run.reference_deg, "k--", lw=1.1, zorder=5)
    for strategy, runs in runs_by_strategy.items():
        color = COLORS[strategy]
        one = _run(groups, Case(scenario, strategy), seed)
        if one is not None:
            ax.plot(one.time, one.heading_deg, color=color, lw=0.8, alpha=0.55)
        t_mean, h_mean = means[strategy]
        for a in (ax, zoom):
            a.plot(t_mean, h_mean, color=color, lw=2.0 if len(runs) > 1 else 1.2)
    half = _zoom_half_range(means, target)
    zoom_start = max(0.0, min(STEADY_START, t_end) - 10.0)
    zoom.set_xlim(zoom_start, t_end)
    zoom.set_ylim(target - half, target + half)
    zoom.axvspan(min(STEADY_START, t_end), t_end, color="0.85", alpha=0.45, lw=0)
    zoom.text(
        0.99,
        0.95,
        f"seed means, {target:g} $\\pm$ {half:g} deg; grey: steady window",
        transform=zoom.transAxes,
        ha="right",
        va="top",
        fontsize=7,
        color="0.3",
    )
    ax.set_xlim(0.0, t_end)
    return max(len(r) for r in runs_by_strategy.values())


def fig8_step_responses(records: Sequence[RunRecord], out: Path, *, seed: int | None = None) -> list[Path]:
    """Fig. 8 (a-d): heading of PID, ADRC and FOADRC after the 8 deg step, four cases.

    Each case has a full-response panel (thin: the run of one seed, `seed`,
    default the smallest; thick: the mean over all seeds; dashed: the
    reference) and below it a zoom on the seed means around the target from
    10 s before the steady window (30-60 s, shaded) to the end. Writes
    ``out/fig8_step_responses.png`` (all four cases, 2x2) and
    ``out/fig8{a,b,c,d}_<case>.png`` (one case each, larger); returns the
    paths, the 2x2 figure first.
    """
    groups = by_case(records)
    seed = _pick_seed(groups, [Case(s, c) for s in paper.STEP_CASES for c in paper.STRATEGIES], seed)
    out = Path(out)
    paths: list[Path] = []

    fig = plt.figure(figsize=(13, 10.5), layout="constrained")
    outer = fig.add_gridspec(2, 2)
    n_seeds = 0
    for k, scenario in enumerate(paper.STEP_CASES):
        inner = outer[k // 2, k % 2].subgridspec(2, 1, height_ratios=(1.7, 1))
        ax = fig.add_subplot(inner[0])
        zoom = fig.add_subplot(inner[1])
        n_seeds = max(n_seeds, _plot_step_case(ax, zoom, groups, scenario, seed))
    fig.suptitle(
        f"Fig. 8 (a-d): {paper.STEP_DEG:g} deg heading step with PID, ADRC and FOADRC "
        "(top: full response, bottom: zoom around the target)",
        fontsize=12,
    )
    _fig8_legend(fig, seed, n_seeds)
    paths.append(_save(fig, out / "fig8_step_responses.png"))

    for scenario in paper.STEP_CASES:
        fig, (ax, zoom) = plt.subplots(2, 1, figsize=(9, 8), layout="constrained", height_ratios=(1.5, 1))
        n = _plot_step_case(ax, zoom, groups, scenario, seed)
        ax.set_title("full response", fontsize=10)
        fig.suptitle(
            f"Fig. 8 ({CASE_LETTERS[scenario]}): {paper.STEP_DEG:g} deg heading step, {CASE_TITLES[scenario]}",
            fontsize=12,
        )
        _fig8_legend(fig, seed, n)
        paths.append(_save(fig, out / f"fig8{CASE_LETTERS[scenario]}_{scenario}.png"))
    return paths


# ------------------------------------------------------------------- Fig. 9


def fig9_fusion(records: Sequence[RunRecord], out: Path, *, seed: int | None = None) -> Path:
    """Fig. 9: the fused 36 s run (SS1 0-12 s, SS3 12-24 s, SS4 24-36 s).

    (a) heading of PID, ADRC, FOADRC and the fusion for one seed with the
    8 deg reference; (b) the sea-state code and (c) the fusion's active
    strategy (every seed overlaid) vs time; (d) the heading error: the
    one-seed |e| (thin) and the seed-mean |e| smoothed by a centred moving
    average of half a wave period (thick). The fusion is dashed: it runs the
    scheduled strategy, so it lies on that strategy's curve for a while (PID
    in SS1). Writes ``out/fig9_fusion.png`` and returns its path.
    """
    groups = by_case(records)
    shown = (*strategies.FIXED, strategies.FUSION)
    cases = [Case("fused", s) for s in shown]
    seed = _pick_seed(groups, cases, seed)
    fig, (ax_h, ax_ss, ax_act, ax_e) = plt.subplots(
        4, 1, figsize=(11, 11), sharex=True, constrained_layout=True, height_ratios=(2.2, 0.8, 0.9, 1.8)
    )

    reference_drawn = False
    n_seeds = 0
    for strategy, case in zip(shown, cases):
        run = _run(groups, case, seed)
        if run is None:
            continue
        if not reference_drawn:
            ax_h.plot(run.time, run.reference_deg, "k--", lw=1.2, label="reference")
            reference_drawn = True
        lw = 1.8 if strategy == "fusion" else 1.1
        ls = "--" if strategy == "fusion" else "-"
        ax_h.plot(run.time, run.heading_deg, color=COLORS[strategy], lw=lw, ls=ls, label=strategy)
        runs = groups[case]
        n_seeds = max(n_seeds, len(runs))
        ax_e.plot(run.time, np.abs(run.error_deg), color=COLORS[strategy], lw=0.6, alpha=0.35)
        t_mean, abs_mean = _seed_mean_abs_error(runs)
        ax_e.plot(
            t_mean,
            _moving_average(abs_mean, t_mean, WAVE_PERIOD / 2),
            color=COLORS[strategy],
            lw=lw + 0.4,
            ls=ls,
            label=f"{strategy}: seed-mean |e|, smoothed",
        )
    if not reference_drawn:
        _no_data(ax_h, "the fused scenario")
    else:
        ax_h.legend(loc="lower left", fontsize=8, ncol=5, framealpha=0.9)
    ax_h.set_ylabel("heading [deg]")
    ax_h.set_title(
        f"(a) heading, seed {seed} (fusion dashed: it runs PID in SS1, ADRC in SS3, FOADRC in SS4)", fontsize=10
    )
    ax_h.grid(True, alpha=0.4)
    _shade_segments(ax_h, label=True)

    any_runs = next((groups[c] for c in cases if c in groups), [])
    if any_runs:
        ax_ss.step(any_runs[0].time, any_runs[0].sea_state, where="post", color="k", lw=1.6)
    ax_ss.set_yticks([1, 3, 4], ["SS1", "SS3", "SS4"])
    ax_ss.set_ylim(0.5, 4.5)
    ax_ss.set_ylabel("sea state")
    ax_ss.set_title("(b) sea-state code vs time", fontsize=10)
    ax_ss.grid(True, alpha=0.4)
    _shade_segments(ax_ss)

    fusion_runs = groups.get(Case("fused", "fusion"), [])
    for r in fusion_runs:
        one = r.seed == seed
        ax_act.step(
            r.time,
            r.active_strategy,
            where="post",
            color=COLORS["fusion"],
            lw=2.0 if one else 0.8,
            alpha=1.0 if one else 0.4,
            label=f"seed {r.seed}" if one else None,
        )
        if one:
            for i in np.nonzero(np.diff(r.active_strategy))[0]:
                ax_act.annotate(
                    f"{r.time[i + 1]:.2f} s",
                    (r.time[i + 1], r.active_strategy[i + 1]),
                    xytext=(4, 4),
                    textcoords="offset points",
                    fontsize=8,
                    color=COLORS["fusion"],
                )
    if len(fusion_runs) > 1:
        ax_act.plot([], [], color=COLORS["fusion"], lw=0.8, alpha=0.4, label=f"all {len(fusion_runs)} seeds")
    if fusion_runs:
        ax_act.legend(loc="lower right", fontsize=8)
    else:
        _no_data(ax_act, "the fusion strategy")
    ax_act.set_yticks([strategies.CODES[s] for s in strategies.FIXED], list(strategies.FIXED))
    ax_act.set_ylim(0.5, 3.5)
    ax_act.set_ylabel("active strategy")
    ax_act.set_title("(c) fusion: active strategy vs time (every seed overlaid)", fontsize=10)
    ax_act.grid(True, alpha=0.4)
    _shade_segments(ax_act)

    ax_e.set_ylabel("|heading error| [deg]")
    ax_e.set_xlabel("time [s]")
    ax_e.set_title(
        f"(d) |e|: thin seed {seed}; thick mean of {n_seeds} seed(s), "
        f"centred moving average over {WAVE_PERIOD / 2:.2f} s",
        fontsize=10,
    )
    ax_e.set_ylim(bottom=0.0)
    ax_e.grid(True, alpha=0.4)
    if reference_drawn:
        ax_e.legend(loc="upper left", fontsize=8, ncol=2)
    _shade_segments(ax_e)
    fig.suptitle(
        "Fig. 9: fused sea state (SS1 0-12 s, SS3 12-24 s, SS4 24-36 s), fixed strategies vs multi-strategy fusion",
        fontsize=12,
    )
    return _save(fig, Path(out) / "fig9_fusion.png")


def all_figures(records: Sequence[RunRecord], out_dir: Path) -> list[Path]:
    """Every figure (Fig. 7, 8 (2x2 first, then a-d), 9) into `out_dir`; returns their paths."""
    records = list(records)
    out_dir = Path(out_dir)
    return [fig7_wave_heights(records, out_dir), *fig8_step_responses(records, out_dir), fig9_fusion(records, out_dir)]


__all__ = ["all_figures", "fig7_wave_heights", "fig8_step_responses", "fig9_fusion"]
