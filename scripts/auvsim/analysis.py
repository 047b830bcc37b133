"""From the campaign's runs to the paper's tables (docs/design.md, Scenarios and metrics).

* Table 3, steady-state error: per run the peak |e| over the steady window
  (30-60 s), plus mean |e|, |mean e| and RMS e; mean and spread over seeds.
* Table 4, response time: first reach of 95 % of the step on the
  disturbance-free run.
* Table 5, overshoot: on the seed-mean heading with the wave band removed by
  a centred moving average of one wave period (2 pi / w0).
* Fig. 9: per sea-state segment the steady error (peak |e| from 4 s after the
  segment starts to its end), the RMSE over the run, and the fusion's
  switches; each segment's ratio of the fusion to the strategy the schedule
  assigns and to the best fixed strategy.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from . import metrics, paper
from .campaign import STEADY_START, RunRecord, by_case

#: Wave period of the paper-mode wave model, s (w0 = 0.8 rad/s).
WAVE_PERIOD: float = metrics.WAVE_PERIOD


@dataclass(frozen=True)
class Spread:
    """Mean, standard deviation, min and max of a per-seed quantity."""

    mean: float
    std: float
    min: float
    max: float
    n: int

    @staticmethod
    def of(values: Iterable[float]) -> "Spread":
        v = np.asarray(list(values), dtype=np.float64)
        return Spread(float(v.mean()), float(v.std()), float(v.min()), float(v.max()), int(v.size))


@dataclass(frozen=True)
class SteadyCell:
    """Table 3 cell: steady-state error statistics over seeds, deg."""

    peak: Spread
    mean_abs: Spread
    abs_mean: Spread
    rms: Spread
    paper: float


@dataclass(frozen=True)
class FusedRow:
    """Fig. 9 statistics of one strategy in the fused scenario."""

    segment_peak: tuple[Spread, ...]
    rmse: Spread
    switch_counts: tuple[int, ...] = ()
    switch_times: tuple[tuple[float, ...], ...] = ()
    #: Per run, the strategy at t = 0 followed by the strategy after each switch.
    strategy_sequences: tuple[tuple[int, ...], ...] = ()
    min_dwell: float = math.inf
    largest_jump_ratio: float = 0.0
    """Largest rudder jump at a switch over the largest step-to-step change within 1 s of it."""


@dataclass
class PaperTables:
    table3: dict[tuple[str, str], SteadyCell] = field(default_factory=dict)
    table4: dict[str, float] = field(default_factory=dict)
    table5: dict[tuple[str, str], float] = field(default_factory=dict)
    fused: dict[str, FusedRow] = field(default_factory=dict)
    #: The fusion's row per key of ``campaign.SWITCHING_VARIANTS``.
    fusion_variants: dict[str, FusedRow] = field(default_factory=dict)
    seeds: int = 0


def steady_error(run: RunRecord, window: tuple[float, float | None] = (STEADY_START, None)) -> metrics.SteadyStateError:
    return metrics.steady_state_error(run.time, run.error_deg, window)


def response_time(run: RunRecord) -> float:
    """95 % response time of a step run (heading relative to its start)."""
    return metrics.response_time(run.time, run.heading_deg - run.heading_deg[0], paper.STEP_DEG)


def overshoot(runs: Sequence[RunRecord]) -> float:
    """Table 5 overshoot (%) of a case: on the seed-mean heading, with the wave
    band removed by a centred moving average of one wave period under waves
    (a disturbance-free run has no wave band and is not filtered). The final
    value is the mean over the steady window, which stops half a wave period
    before the end, where the centred average would turn one-sided."""
    time = runs[0].time
    headings = np.vstack([r.heading_deg - r.heading_deg[0] for r in runs])
    waves = runs[0].case.scenario != "no_disturbance"
    final_window = (STEADY_START, float(time[-1]) - WAVE_PERIOD / 2.0)
    return metrics.low_frequency_overshoot_percent(
        time, headings, paper.STEP_DEG, wave_period=WAVE_PERIOD if waves else 0.0, final_window=final_window
    )


def fused_row(runs: Sequence[RunRecord]) -> FusedRow:
    per_run = [
        metrics.segment_steady_errors(r.time, r.error_deg, paper.FUSED_SEGMENTS, paper.SEGMENT_SETTLE) for r in runs
    ]
    segment_peak = tuple(Spread.of(errors[i].peak_abs for errors in per_run) for i in range(len(paper.FUSED_SEGMENTS)))
    rmse = Spread.of(metrics.rmse(r.heading_deg, r.reference_deg) for r in runs)
    if runs[0].case.strategy != "fusion":
        return FusedRow(segment_peak, rmse)
    stats = [metrics.switch_statistics(r.time, r.active_strategy, r.rudder_deg) for r in runs]
    jumps = [
        e.rudder_jump_deg / e.max_neighbour_change_deg
        for s in stats
        for e in s.events
        if e.max_neighbour_change_deg > 0
    ]
    return FusedRow(
        segment_peak,
        rmse,
        switch_counts=tuple(s.count for s in stats),
        switch_times=tuple(tuple(e.time for e in s.events) for s in stats),
        strategy_sequences=tuple(
            (int(r.active_strategy[0]), *(e.to_strategy for e in s.events)) for r, s in zip(runs, stats)
        ),
        min_dwell=min(s.min_dwell_s for s in stats),
        largest_jump_ratio=max(jumps, default=0.0),
    )


def best_fixed_strategies(tables: PaperTables) -> tuple[str, ...]:
    """Per segment, the fixed strategy with the lowest seed-mean steady error."""
    return tuple(
        min(paper.STRATEGIES, key=lambda s: tables.fused[s].segment_peak[i].mean)
        for i in range(len(paper.FUSED_SEGMENTS))
    )


def segment_ratios(row: FusedRow, tables: PaperTables, reference: Sequence[str]) -> tuple[float, ...]:
    """Per segment, the seed-mean steady error of `row` over that of the fixed
    strategy `reference[i]`."""
    return tuple(row.segment_peak[i].mean / tables.fused[s].segment_peak[i].mean for i, s in enumerate(reference))


def analyse(records: Iterable[RunRecord]) -> PaperTables:
    """Every table and the Fig. 9 statistics from the campaign's runs."""
    grouped = by_case(records)
    tables = PaperTables(seeds=max((len(v) for v in grouped.values()), default=0))
    for case, runs in grouped.items():
        key = (case.strategy, case.scenario)
        if case.scenario == "fused":
            row = fused_row(runs)
            if case.variant:
                tables.fusion_variants[case.variant] = row
            else:
                tables.fused[case.strategy] = row
            continue
        errors = [steady_error(r) for r in runs]
        tables.table3[key] = SteadyCell(
            peak=Spread.of(e.peak_abs for e in errors),
            mean_abs=Spread.of(e.mean_abs for e in errors),
            abs_mean=Spread.of(e.abs_mean for e in errors),
            rms=Spread.of(e.rms for e in errors),
            paper=paper.STEADY_STATE_ERROR[key],
        )
        tables.table5[key] = overshoot(runs)
        if case.scenario == "no_disturbance":
            tables.table4[case.strategy] = response_time(runs[0])
    return tables


__all__ = [
    "FusedRow",
    "PaperTables",
    "Spread",
    "SteadyCell",
    "analyse",
    "best_fixed_strategies",
    "overshoot",
    "response_time",
    "segment_ratios",
]
