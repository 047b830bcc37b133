"""CSV output of a campaign: one file per run and one table of per-run metrics."""

from __future__ import annotations

import csv
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from . import analysis, metrics, paper
from .campaign import RunRecord

#: Columns of every run's CSV.
RUN_COLUMNS: tuple[str, ...] = (
    "time",
    "heading_deg",
    "reference_deg",
    "error_deg",
    "rudder_deg",
    "active_strategy",
    "sea_state",
    "wave_yaw_moment",
    "significant_wave_height",
    "wave_elevation",
)


def run_file_name(run: RunRecord) -> str:
    variant = f"_{run.case.variant}" if run.case.variant else ""
    return f"{run.case.scenario}_{run.case.strategy}{variant}_seed{run.seed:03d}.csv"


def write_run(run: RunRecord, directory: Path, decimation: int) -> Path:
    """One run's signals, every `decimation`-th communication point."""
    path = directory / run_file_name(run)
    columns = {name: getattr(run, name) for name in RUN_COLUMNS}
    keep = slice(None, None, decimation)
    table = np.column_stack([np.asarray(columns[name], dtype=np.float64)[keep] for name in RUN_COLUMNS])
    np.savetxt(path, table, delimiter=",", header=",".join(RUN_COLUMNS), comments="", fmt="%.9g")
    return path


def write_metrics(runs: Iterable[RunRecord], path: Path) -> Path:
    """Per-run metrics: steady-state error statistics, response time, RMSE,
    and for the fused scenario the segments' peak errors and switch count
    (``variant``: the key of ``campaign.SWITCHING_VARIANTS``, empty for the defaults)."""
    fields = [
        "scenario",
        "strategy",
        "variant",
        "seed",
        "sse_peak_deg",
        "mean_abs_error_deg",
        "abs_mean_error_deg",
        "rms_error_deg",
        "response_time_s",
        "rmse_deg",
        "segment1_peak_deg",
        "segment2_peak_deg",
        "segment3_peak_deg",
        "switches",
    ]
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(fields)
        for run in runs:
            fused = run.case.scenario == "fused"
            steady = analysis.steady_error(run) if not fused else None
            segments = (
                [
                    e.peak_abs
                    for e in metrics.segment_steady_errors(
                        run.time, run.error_deg, paper.FUSED_SEGMENTS, paper.SEGMENT_SETTLE
                    )
                ]
                if fused
                else ["", "", ""]
            )
            switches = int(np.count_nonzero(np.diff(run.active_strategy))) if fused else ""
            writer.writerow(
                [
                    run.case.scenario,
                    run.case.strategy,
                    run.case.variant,
                    run.seed,
                    *(
                        ["", "", "", ""]
                        if steady is None
                        else [
                            f"{steady.peak_abs:.6g}",
                            f"{steady.mean_abs:.6g}",
                            f"{steady.abs_mean:.6g}",
                            f"{steady.rms:.6g}",
                        ]
                    ),
                    f"{analysis.response_time(run):.6g}" if not fused else "",
                    f"{metrics.rmse(run.heading_deg, run.reference_deg):.6g}",
                    *[s if s == "" else f"{s:.6g}" for s in segments],
                    switches,
                ]
            )
    return path
