"""Monte Carlo campaigns: seeds x sea states x strategies x a parameter grid.

A campaign is a list of :class:`RunSpec` s (one co-simulation each,
:mod:`.jobs`), run by the campaign API of :mod:`auvsim.runners` on a local
process pool (the default) or a Dask cluster (a
:class:`distributed.LocalCluster` of worker processes with one thread each,
or any existing cluster).
Every worker process keeps one loaded closed loop and reuses it for every
run it gets, so the FMUs are extracted, loaded and instantiated once per
worker and each run starts with ``fmi2Reset`` (FMPy's parameter-sweep
pattern). The metrics of a run are computed on the worker
(:mod:`.run_metrics`) and only a small dict of floats comes back, never the
signals; a failed run becomes a row with its error and the campaign goes on.
Statistics: :mod:`.statistics`; tables, CSV, Parquet and box plots:
:mod:`.outputs`.

Scenarios (the paper's, see docs/design.md; built by
:func:`auvsim.campaign.experiment`):

* ``fused``: heading hold at 8 deg for 36 s under SS1 (0-12 s), SS3 (12-24 s)
  and SS4 (24-36 s), starting on the reference (Fig. 9). Its sea-state axis is
  the schedule itself (label ``1-3-4``).
* ``step``: the 8 deg step at t = 0, 60 s, at each sea-state code (code 0:
  no waves, no current, no sensor noise, as the paper's no-disturbance case).
* ``hold``: heading hold at 8 deg for 36 s at one constant sea-state code.

A parameter grid (:func:`load_grid`, a JSON or TOML file) maps
``controller.<name>`` / ``plant.<name>`` to a list of values; the campaign
runs every combination (Cartesian product) for every seed, sea state and
strategy. Names are checked against the FMUs' modelDescription first.

Metrics per run (degrees and seconds; e is ``ssa(ref - psi)`` with the true
heading): the steady-state error's peak ``|e|``, mean ``|e|`` and RMS over
the steady window (step: 30-60 s; fused and hold: from 4 s after each
sea-state change to the segment's end), for ``fused`` also the peak of each
segment, the RMSE over the run, the RMS rudder, the number of strategy
switches, the minimum dwell and the time in saturation, and for ``step`` the
95 % response time and the overshoot of the run.
"""

from __future__ import annotations

import math

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from ..cosim import CoSimResult
from ..engine import MASTERS
from ..runners import Backend, CampaignResult, Job, Outcome, ProcessPool, RunFailure, run_campaign
from .jobs import (
    FUSED_SEA_STATE,
    GRID_PREFIXES,
    HOLD_DURATION,
    SCENARIOS,
    STRATEGIES,
    RunSpec,
    build_experiment,
    build_jobs,
    check_grid,
    grid_points,
    load_grid,
    split_grid,
)
from .outputs import plot_boxplots, results_table, write_csv, write_parquet
from .run_metrics import run_metrics
from .statistics import TABLE_METRICS, Interval, group_key, metric_names, summarise, t975


def _experiment(spec: RunSpec, seed: int) -> Any:
    return spec.experiment()


def _metrics(spec: RunSpec, seed: int, result: CoSimResult) -> dict[str, float]:
    return run_metrics(spec, result)


def row(spec: RunSpec, outcome: Outcome) -> dict[str, Any]:
    """A run's row: identity, grid point, metrics (NaN and the error text for
    a failed run), wall seconds and the worker's process id."""
    out: dict[str, Any] = {
        "index": spec.index,
        "scenario": spec.scenario,
        "sea_state": spec.sea_state,
        "strategy": spec.strategy,
        "seed": spec.seed,
        **dict(spec.grid),
    }
    if isinstance(outcome.value, RunFailure):
        out["error"] = outcome.value.error
        failed_at = outcome.value.time
        out["failed_at_s"] = failed_at if failed_at is not None else math.nan
    else:
        out.update(outcome.value)
        out["error"] = ""
        out["failed_at_s"] = math.nan
    out["wall_s"] = outcome.wall_s
    out["worker_pid"] = outcome.worker_pid
    return out


def run_montecarlo(
    specs: Sequence[RunSpec],
    plant_fmu: str | Path,
    controller_fmu: str | Path,
    backend: Backend | None = None,
    progress: bool = True,
    on_row: Callable[[dict[str, Any]], None] | None = None,
    master: str = MASTERS[0],
) -> tuple[list[dict[str, Any]], CampaignResult]:
    """Run `specs` on `master` (default back-end: a process pool of 2
    workers, as the command line) and return their rows in run order with the campaign's
    figures. Failed runs are rows with their error; the campaign goes on."""
    jobs = [Job(_experiment, _metrics, spec, spec.seed) for spec in specs]
    report = None if on_row is None else (lambda i, outcome: on_row(row(specs[i], outcome)))
    result = run_campaign(
        jobs,
        plant_fmu,
        controller_fmu,
        backend or ProcessPool(2),
        contain_failures=True,
        progress=progress,
        on_outcome=report,
        master=master,
    )
    rows = [row(spec, outcome) for spec, outcome in zip(specs, result.outcomes)]
    return rows, result


__all__ = [
    "FUSED_SEA_STATE",
    "GRID_PREFIXES",
    "HOLD_DURATION",
    "SCENARIOS",
    "STRATEGIES",
    "TABLE_METRICS",
    "Interval",
    "RunSpec",
    "build_experiment",
    "build_jobs",
    "check_grid",
    "grid_points",
    "group_key",
    "load_grid",
    "metric_names",
    "plot_boxplots",
    "results_table",
    "row",
    "run_metrics",
    "run_montecarlo",
    "split_grid",
    "summarise",
    "t975",
    "write_csv",
    "write_parquet",
]
