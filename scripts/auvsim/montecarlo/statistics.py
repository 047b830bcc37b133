"""Seed statistics of a Monte Carlo campaign: per group (scenario, sea
state, strategy, grid point), each metric's mean with its 95 % confidence
interval and the 2.5 / 97.5 % percentiles of the runs."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

#: Metrics reported in the results table, in order (all are in the CSV).
TABLE_METRICS: tuple[str, ...] = (
    "sse_peak_deg",
    "sse_mean_abs_deg",
    "sse_rms_deg",
    "rmse_deg",
    "switches",
    "response_time_s",
)


#: Two-sided 95 % Student t quantiles t_{0.975, df} for df = 1..30.
_T975 = (
    12.706,
    4.303,
    3.182,
    2.776,
    2.571,
    2.447,
    2.365,
    2.306,
    2.262,
    2.228,
    2.201,
    2.179,
    2.160,
    2.145,
    2.131,
    2.120,
    2.110,
    2.101,
    2.093,
    2.086,
    2.080,
    2.074,
    2.069,
    2.064,
    2.060,
    2.056,
    2.052,
    2.048,
    2.045,
    2.042,
)


def t975(df: int) -> float:
    """Two-sided 95 % Student t quantile (normal 1.96 beyond the table, with a 1/df correction)."""
    if df < 1:
        return math.nan
    if df <= len(_T975):
        return _T975[df - 1]
    return 1.959964 + 2.37 / df


@dataclass(frozen=True)
class Interval:
    """Mean of a metric over runs with its 95 % confidence interval and the
    2.5 / 97.5 % percentiles of the runs."""

    n: int
    mean: float
    low: float
    high: float
    p025: float
    p975: float

    @staticmethod
    def of(values: Iterable[float]) -> "Interval":
        v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=np.float64)
        if v.size == 0:
            return Interval(0, math.nan, math.nan, math.nan, math.nan, math.nan)
        mean = float(v.mean())
        half = t975(v.size - 1) * float(v.std(ddof=1)) / math.sqrt(v.size) if v.size > 1 else math.nan
        p025, p975 = (float(x) for x in np.percentile(v, [2.5, 97.5]))
        return Interval(int(v.size), mean, mean - half, mean + half, p025, p975)


def group_key(row: Mapping[str, Any], grid_names: Sequence[str]) -> tuple[Any, ...]:
    return (row["scenario"], row["sea_state"], row["strategy"], *(row.get(n) for n in grid_names))


def metric_names(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """Every metric column present, table metrics first."""
    identity = {"index", "scenario", "sea_state", "strategy", "seed", "error", "failed_at_s", "wall_s", "worker_pid"}
    seen: list[str] = []
    for row in rows:
        for k in row:
            if k not in identity and "." not in k and k not in seen:
                seen.append(k)
    ordered = [m for m in TABLE_METRICS if m in seen]
    return ordered + [m for m in seen if m not in ordered]


def summarise(
    rows: Sequence[Mapping[str, Any]], grid_names: Sequence[str]
) -> dict[tuple[Any, ...], dict[str, Interval]]:
    """Per group (scenario, sea state, strategy, grid point): an :class:`Interval` per metric."""
    names = metric_names(rows)
    groups: dict[tuple[Any, ...], list[Mapping[str, Any]]] = {}
    for row in rows:
        if not row.get("error"):
            groups.setdefault(group_key(row, grid_names), []).append(row)
    return {
        key: {m: Interval.of(r.get(m, math.nan) for r in members) for m in names} for key, members in groups.items()
    }
