"""What a Monte Carlo campaign writes: the Markdown results table, the runs
as CSV or Parquet, and the box plots."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .statistics import Interval, group_key, metric_names


def _fmt(x: float) -> str:
    if not np.isfinite(x):
        return "-"
    return f"{x:.3g}" if abs(x) < 1000 else f"{x:.0f}"


def results_table(
    summary: Mapping[tuple[Any, ...], Mapping[str, Interval]],
    grid_names: Sequence[str],
    metrics_shown: Sequence[str] | None = None,
    percentiles: bool = False,
) -> str:
    """A Markdown table: one row per group, one column per metric, cells
    ``mean [95 % CI of the mean]`` (or ``[2.5 %, 97.5 %]`` percentiles of the runs)."""
    if not summary:
        return "(no successful runs)\n"
    first = next(iter(summary.values()))
    shown = [m for m in (metrics_shown or list(first)) if any(np.isfinite(s[m].mean) for s in summary.values())]
    head = ["scenario", "sea state", "strategy", *grid_names, "n", *shown]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for key in sorted(summary, key=lambda k: tuple(str(x) for x in k)):
        stats = summary[key]
        n = max(s.n for s in stats.values())
        cells = []
        for m in shown:
            s = stats[m]
            lo, hi = (s.p025, s.p975) if percentiles else (s.low, s.high)
            cells.append(f"{_fmt(s.mean)} [{_fmt(lo)}, {_fmt(hi)}]" if s.n else "-")
        lines.append("| " + " | ".join([*(str(k) for k in key), str(n), *cells]) + " |")
    return "\n".join(lines) + "\n"


def write_csv(rows: Sequence[Mapping[str, Any]], path: Path) -> Path:
    """All rows, one per run (columns: identity, grid, metrics, error, wall_s, worker_pid)."""
    import csv

    columns: list[str] = []
    for row in rows:
        for k in row:
            if k not in columns:
                columns.append(k)
    front = ["index", "scenario", "sea_state", "strategy", "seed"]
    back = ["error", "failed_at_s", "wall_s", "worker_pid"]
    columns = front + [c for c in columns if c not in front + back] + [c for c in back if c in columns]
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (f"{v:.9g}" if isinstance(v, float) else v) for k, v in row.items()})
    return path


def write_parquet(rows: Sequence[Mapping[str, Any]], path: Path) -> Path:
    """All rows as Parquet (needs pyarrow, which requirements.txt does not pin)."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as exc:
        raise RuntimeError("Parquet output needs pyarrow; use the CSV output instead") from exc
    columns: dict[str, list[Any]] = {}
    for row in rows:
        for k in row:
            columns.setdefault(k, [])
    for row in rows:
        for k in columns:
            columns[k].append(row.get(k))
    pq.write_table(pa.table(columns), path)
    return path


def plot_boxplots(
    rows: Sequence[Mapping[str, Any]],
    grid_names: Sequence[str],
    path: Path,
    metrics_shown: Sequence[str] = ("sse_peak_deg", "sse_mean_abs_deg", "rmse_deg", "switches"),
    title: str = "",
) -> Path:
    """One PNG: a box plot per metric, one box per group (strategy, sea state, grid point)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in rows if not r.get("error")]
    groups: dict[tuple[Any, ...], list[Mapping[str, Any]]] = {}
    for row in ok:
        groups.setdefault(group_key(row, grid_names), []).append(row)
    keys = sorted(groups, key=lambda k: tuple(str(x) for x in k))
    shown = [m for m in metrics_shown if any(np.isfinite(r.get(m, math.nan)) for r in ok)]
    if not shown:
        shown = [m for m in metric_names(ok) if any(np.isfinite(r.get(m, math.nan)) for r in ok)][:4]
    cols = min(2, max(1, len(shown)))
    nrows = math.ceil(len(shown) / cols) if shown else 1
    fig, axes = plt.subplots(nrows, cols, figsize=(6.5 * cols, 3.6 * nrows), squeeze=False, constrained_layout=True)
    labels = []
    for key in keys:
        scenario, sea_state, strategy, *point = key
        text = f"{strategy}\nSS {sea_state}"
        if point:
            text += "\n" + "\n".join(f"{n.split('.', 1)[1]}={v}" for n, v in zip(grid_names, point))
        labels.append(text)
    for ax, metric in zip(axes.flat, shown):
        data = [[r[metric] for r in groups[k] if np.isfinite(r.get(metric, math.nan))] for k in keys]
        ax.boxplot(data, tick_labels=labels, showmeans=True, meanline=True)
        ax.set_title(metric)
        ax.grid(True, axis="y", alpha=0.4)
        ax.tick_params(axis="x", labelsize=8)
    for ax in list(axes.flat)[len(shown) :]:
        ax.set_visible(False)
    if title:
        fig.suptitle(title)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
