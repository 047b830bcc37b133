"""Monte Carlo campaigns on Dask: seeds x sea states x strategies x a parameter grid.

A campaign is a list of :class:`Job` s (one co-simulation each). They run on
a Dask cluster, a :class:`distributed.LocalCluster` of worker *processes*
(one thread each) by default or any existing cluster. Every worker process
keeps one loaded :class:`~auvsim.cosim.ClosedLoop` per thread (in the
:class:`ClosedLoopCache` worker plugin) and reuses it for every job it gets,
so the FMUs are extracted, loaded and instantiated once per worker and each
run starts with ``fmi2Reset`` (FMPy's parameter-sweep pattern). The metrics
of a run are computed on the worker and only a small dict of floats comes
back (:func:`run_metrics`), never the signals.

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

import atexit
import dataclasses
import hashlib
import io
import itertools
import json
import math
import os
import shutil
import tempfile
import threading
import time
import zipfile
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from distributed.diagnostics.plugin import WorkerPlugin

from . import angles, metrics, paper
from .campaign import STEADY_START, Case, experiment
from .cosim import ClosedLoop, CoSimResult, Experiment

#: Strategy names (the controller's ``strategy`` parameter codes are in campaign).
STRATEGIES: tuple[str, ...] = ("fusion", "PID", "ADRC", "FOADRC")
#: Scenario names.
SCENARIOS: tuple[str, ...] = ("fused", "step", "hold")
#: Label of the fused scenario's sea-state axis.
FUSED_SEA_STATE = "1-3-4"
#: Time after each sea-state change before its steady window opens, s (as analysis.SEGMENT_SETTLE).
SETTLE: float = 4.0
#: The fused run's sea-state segments, s.
FUSED_SEGMENTS: tuple[tuple[float, float], ...] = ((0.0, 12.0), (12.0, 24.0), (24.0, 36.0))
#: Duration of the hold scenario, s.
HOLD_DURATION: float = 36.0
#: Grid prefixes and the FMU they address.
GRID_PREFIXES: tuple[str, ...] = ("controller.", "plant.")

#: Metrics reported in the results table, in order (all are in the CSV).
TABLE_METRICS: tuple[str, ...] = (
    "sse_peak_deg", "sse_mean_abs_deg", "sse_rms_deg", "rmse_deg", "switches", "response_time_s",
)


# ------------------------------------------------------------------------ jobs


@dataclass(frozen=True)
class Job:
    """One co-simulation of a campaign."""

    index: int
    scenario: str
    sea_state: str
    """Sea-state code as text (``"4"``), or ``"1-3-4"`` for the fused schedule."""
    strategy: str
    seed: int
    grid: tuple[tuple[str, Any], ...] = ()
    """``(prefixed name, value)`` pairs of this job's grid point."""

    def experiment(self) -> Experiment:
        """The :class:`~auvsim.cosim.Experiment` of this job."""
        return build_experiment(self.scenario, self.sea_state, self.strategy, self.seed, dict(self.grid))


def build_experiment(
    scenario: str, sea_state: str, strategy: str, seed: int, grid: Mapping[str, Any] | None = None
) -> Experiment:
    """The experiment of one run: the campaign's scenario, then the grid point's parameters."""
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r}; choose from {', '.join(STRATEGIES)}")
    if scenario == "fused":
        exp = experiment(Case("fused", strategy), seed)
    elif scenario in ("step", "hold"):
        code = int(sea_state)
        if not 0 <= code <= 9:
            raise ValueError(f"sea state {code} is outside 0..9")
        if scenario == "step":
            named = {0: "no_disturbance", 1: "ss1", 3: "ss3", 4: "ss4"}
            exp = experiment(Case(named.get(code, "ss1"), strategy), seed)
            if code not in named:
                exp = dataclasses.replace(exp, sea_state=((0.0, code),))
        else:
            exp = dataclasses.replace(experiment(Case("fused", strategy), seed), sea_state=((0.0, code),),
                                      stop_time=HOLD_DURATION)
    else:
        raise ValueError(f"unknown scenario {scenario!r}; choose from {', '.join(SCENARIOS)}")
    plant, controller = split_grid(grid or {})
    if plant or controller:
        exp = dataclasses.replace(
            exp,
            plant_parameters={**exp.plant_parameters, **plant},
            controller_parameters={**exp.controller_parameters, **controller},
        )
    return exp


def split_grid(point: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(plant parameters, controller parameters)`` of a grid point (prefixes removed)."""
    plant: dict[str, Any] = {}
    controller: dict[str, Any] = {}
    for name, value in point.items():
        if name.startswith("plant."):
            plant[name[len("plant."):]] = value
        elif name.startswith("controller."):
            controller[name[len("controller."):]] = value
        else:
            raise ValueError(f"grid parameter {name!r} must start with 'controller.' or 'plant.'")
    return plant, controller


def load_grid(path: str | Path) -> dict[str, list[Any]]:
    """Read a parameter grid: a JSON or TOML table of ``prefix.name -> list of values``
    (a scalar counts as a one-value list)."""
    path = Path(path)
    text = path.read_text()
    if path.suffix.lower() == ".toml":
        import tomllib

        raw = tomllib.loads(text)
        # TOML writes "controller.pid_kp" either quoted or as a nested table.
        flat: dict[str, Any] = {}
        for key, value in raw.items():
            if isinstance(value, dict):
                flat.update({f"{key}.{k}": v for k, v in value.items()})
            else:
                flat[key] = value
        raw = flat
    else:
        raw = json.loads(text)
    if not isinstance(raw, dict):
        raise ValueError(f"{path}: a grid is a table of parameter name -> list of values")
    grid: dict[str, list[Any]] = {}
    for name, values in raw.items():
        if not name.startswith(GRID_PREFIXES):
            raise ValueError(f"{path}: grid parameter {name!r} must start with 'controller.' or 'plant.'")
        values = list(values) if isinstance(values, (list, tuple)) else [values]
        if not values:
            raise ValueError(f"{path}: grid parameter {name!r} has no values")
        grid[name] = values
    return grid


def check_grid(grid: Mapping[str, Sequence[Any]], plant_fmu: str | Path, controller_fmu: str | Path) -> None:
    """Raise ``ValueError`` naming any grid parameter that the FMU does not
    declare as a parameter or input (read from the modelDescription)."""
    from fmpy import read_model_description

    declared: dict[str, set[str]] = {}
    for prefix, fmu in (("plant.", plant_fmu), ("controller.", controller_fmu)):
        md = read_model_description(str(fmu))
        declared[prefix] = {v.name for v in md.modelVariables if v.causality in ("parameter", "input")}
    for name in grid:
        prefix = next(p for p in GRID_PREFIXES if name.startswith(p))
        if name[len(prefix):] not in declared[prefix]:
            known = ", ".join(sorted(declared[prefix]))
            raise ValueError(f"grid parameter {name!r}: the {prefix[:-1]} FMU has no parameter or input "
                             f"{name[len(prefix):]!r}; known: {known}")


def grid_points(grid: Mapping[str, Sequence[Any]]) -> list[tuple[tuple[str, Any], ...]]:
    """Every combination of the grid's values (one empty point for no grid)."""
    names = list(grid)
    return [tuple(zip(names, values)) for values in itertools.product(*(grid[n] for n in names))]


def build_jobs(
    scenario: str,
    strategies: Sequence[str],
    seeds: Sequence[int],
    sea_states: Sequence[int] = (1, 3, 4),
    grid: Mapping[str, Sequence[Any]] | None = None,
) -> list[Job]:
    """All jobs: grid points x sea states x strategies x seeds (seeds innermost)."""
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; choose from {', '.join(SCENARIOS)}")
    for s in strategies:
        if s not in STRATEGIES:
            raise ValueError(f"unknown strategy {s!r}; choose from {', '.join(STRATEGIES)}")
    states = [FUSED_SEA_STATE] if scenario == "fused" else [str(int(c)) for c in sea_states]
    jobs: list[Job] = []
    for point in grid_points(grid or {}):
        for state in states:
            for strategy in strategies:
                for seed in seeds:
                    jobs.append(Job(len(jobs), scenario, state, strategy, int(seed), point))
    return jobs


# --------------------------------------------------------------------- metrics


def run_metrics(job: Job, result: CoSimResult) -> dict[str, float]:
    """The per-run metrics of the module documentation (floats; NaN where not applicable)."""
    t = result.time
    heading = np.degrees(np.unwrap(result.heading))
    reference = np.degrees(np.unwrap(result.reference))
    error = angles.ssa_deg(reference - heading)
    rudder = np.degrees(result["controller.rudder_command"])
    active = np.asarray(result["controller.active_strategy"])
    nan = math.nan
    out: dict[str, float] = {}
    if job.scenario == "step":
        steady = metrics.window_mask(t, (STEADY_START, None))
        relative = heading - heading[0]
        step = float(reference[-1] - heading[0])
        out["response_time_s"] = metrics.response_time(t, relative, step)
        out["overshoot_pct"] = metrics.overshoot_percent(relative, step)
    else:
        segments = FUSED_SEGMENTS if job.scenario == "fused" else ((0.0, float(t[-1]) + 1e-9),)
        steady = np.zeros(t.shape, dtype=bool)
        for start, end in segments:
            steady |= (t >= start + SETTLE) & (t < end)
        if job.scenario == "fused":
            per_segment = metrics.segment_steady_errors(t, error, FUSED_SEGMENTS, SETTLE)
            for (_, code), segment in zip(paper.FUSED_SCHEDULE, per_segment):
                out[f"sse_peak_ss{code}_deg"] = segment.peak_abs
        out["response_time_s"] = nan
        out["overshoot_pct"] = nan
    w = error[steady]
    out["sse_peak_deg"] = float(np.max(np.abs(w)))
    out["sse_mean_abs_deg"] = float(np.mean(np.abs(w)))
    out["sse_rms_deg"] = float(np.sqrt(np.mean(w * w)))
    out["rmse_deg"] = metrics.rms(error)
    out["rudder_rms_deg"] = metrics.rms(rudder)
    switches = metrics.switch_statistics(t, active, rudder)
    out["switches"] = float(switches.count)
    out["min_dwell_s"] = switches.min_dwell_s
    out["saturation_s"] = switches.time_in_saturation_s
    return out


# -------------------------------------------------------------- worker side


class ClosedLoopCache(WorkerPlugin):
    """Loaded closed loops of one worker process, one per thread and FMU pair.

    Registered on every worker as a distributed worker plugin (name
    :attr:`name`); :meth:`teardown` frees the FMU instances and deletes their
    extraction directories when the worker closes. Outside a Dask worker (or
    before the plugin is registered) :func:`worker_loop` uses a module-level
    instance instead. The state is made in :meth:`setup`, on the worker, so
    the plugin pickles as an empty object.
    """

    name = "auvsim-closed-loop-cache"

    def __init__(self) -> None:
        self.loads = 0

    def setup(self, worker: Any = None) -> None:
        self._loops: dict[tuple[int, str, str], ClosedLoop] = {}
        self._lock = threading.Lock()
        self.loads = 0

    def teardown(self, worker: Any = None) -> None:
        self.close()

    def get(self, plant_fmu: str, controller_fmu: str) -> ClosedLoop:
        key = (threading.get_ident(), plant_fmu, controller_fmu)
        loop = self._loops.get(key)
        if loop is None:
            loop = ClosedLoop(plant_fmu, controller_fmu)
            with self._lock:
                self._loops[key] = loop
                self.loads += 1
        return loop

    def evict(self, plant_fmu: str, controller_fmu: str) -> None:
        """Close and forget this thread's loop (after a failed run: the next run loads afresh)."""
        with self._lock:
            loop = self._loops.pop((threading.get_ident(), plant_fmu, controller_fmu), None)
        if loop is not None:
            try:
                loop.close()
            except Exception:  # noqa: BLE001 - a broken loop may fail to close
                pass

    def close(self) -> None:
        if not hasattr(self, "_lock"):
            return
        with self._lock:
            loops, self._loops = list(self._loops.values()), {}
        for loop in loops:
            try:
                loop.close()
            except Exception:  # noqa: BLE001 - closing must go on for the others
                pass
        shutil.rmtree(_sent_fmu_directory(), ignore_errors=True)


_LOCAL_CACHE = ClosedLoopCache()
_LOCAL_CACHE.setup()
atexit.register(_LOCAL_CACHE.close)


def _cache() -> ClosedLoopCache:
    try:
        from distributed import get_worker

        plugin = get_worker().plugins.get(ClosedLoopCache.name)
    except (ImportError, ValueError):
        plugin = None
    return plugin if isinstance(plugin, ClosedLoopCache) else _LOCAL_CACHE


@dataclass(frozen=True)
class FmuRef:
    """An FMU sent as bytes to workers that cannot read the client's files:
    its file name and a digest; the bytes travel as a separate task argument
    (a future scattered to every worker) and are written once per worker
    process (:meth:`local_path`)."""

    name: str
    sha256: str

    @staticmethod
    def of(path: str | Path) -> tuple["FmuRef", bytes]:
        data = Path(path).read_bytes()
        return FmuRef(Path(path).name, hashlib.sha256(data).hexdigest()[:16]), data

    def local_path(self, data: bytes | None) -> str:
        directory = _sent_fmu_directory()
        target = directory / f"{self.sha256}-{self.name}"
        if not target.is_file():
            if data is None:
                raise ValueError(f"{self.name}: no bytes sent for this FMU")
            directory.mkdir(parents=True, exist_ok=True)
            partial = target.with_suffix(".part")
            partial.write_bytes(data)
            partial.replace(target)
        return str(target)


def _sent_fmu_directory() -> Path:
    """Where this worker process keeps the FMUs sent to it as bytes."""
    return Path(tempfile.gettempdir()) / f"auvsim-fmus-{os.getpid()}"


def _path(fmu: str | FmuRef, data: bytes | None) -> str:
    return fmu.local_path(data) if isinstance(fmu, FmuRef) else str(fmu)


def worker_loop(plant: str | FmuRef, controller: str | FmuRef,
                plant_data: bytes | None = None, controller_data: bytes | None = None) -> ClosedLoop:
    """This worker thread's loaded closed loop for the FMU pair."""
    return _cache().get(_path(plant, plant_data), _path(controller, controller_data))


def run_job(job: Job, plant: str | FmuRef, controller: str | FmuRef,
            plant_data: bytes | None = None, controller_data: bytes | None = None) -> dict[str, Any]:
    """Run one job on this worker's cached loop; return its row (identity + metrics).

    A failed run returns its row with NaN metrics and the error text.
    """
    row: dict[str, Any] = {
        "index": job.index, "scenario": job.scenario, "sea_state": job.sea_state,
        "strategy": job.strategy, "seed": job.seed, **dict(job.grid),
    }
    start = time.perf_counter()
    paths = None
    try:
        paths = (_path(plant, plant_data), _path(controller, controller_data))
        result = _cache().get(*paths).run(job.experiment())
        row.update(run_metrics(job, result))
        row["error"] = ""
    except Exception as exc:  # noqa: BLE001 - reported per run, the campaign goes on
        row["error"] = f"{type(exc).__name__}: {exc}"
        if paths is not None:
            _cache().evict(*paths)
    row["wall_s"] = time.perf_counter() - start
    row["worker_pid"] = os.getpid()
    return row


def run_batch(jobs: Sequence[Job], plant: str | FmuRef, controller: str | FmuRef,
              plant_data: bytes | None = None, controller_data: bytes | None = None) -> list[dict[str, Any]]:
    """:func:`run_job` for each of ``jobs`` (one Dask task)."""
    return [run_job(job, plant, controller, plant_data, controller_data) for job in jobs]


# -------------------------------------------------------------- client side


@dataclass
class CampaignResult:
    rows: list[dict[str, Any]]
    wall_s: float
    """Seconds from the first submission to the last result."""
    workers: int
    threads: int
    loads: int = 0
    """Closed loops the workers loaded (one per worker thread when reuse works)."""
    # extra: batch size, task count, the workers' CPU seconds during the
    # campaign and their share of wall time x threads ("worker_busy": below
    # about 0.9 the workers waited for a CPU, e.g. another program's), and
    # the 1-minute load average at the end.
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def runs_per_s(self) -> float:
        return len(self.rows) / self.wall_s if self.wall_s > 0 else math.nan

    @property
    def failures(self) -> list[dict[str, Any]]:
        return [r for r in self.rows if r.get("error")]


def _package_zip() -> bytes:
    """The auvsim package as a zip (for workers that do not have this checkout)."""
    package = Path(__file__).resolve().parent
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for source in sorted(package.glob("*.py")):
            archive.write(source, f"auvsim/{source.name}")
    return buffer.getvalue()


def _default_batch(n_jobs: int, workers: int) -> int:
    """Jobs per task: enough tasks to balance the load (about 16 per worker
    thread), few enough that the scheduler's per-task cost stays small."""
    return max(1, min(8, n_jobs // max(1, 16 * workers)))


def run_campaign(
    jobs: Sequence[Job],
    plant_fmu: str | Path,
    controller_fmu: str | Path,
    workers: int = 2,
    scheduler: str | None = None,
    batch: int | None = None,
    progress: bool = True,
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> CampaignResult:
    """Run ``jobs`` on Dask and return their rows in job order.

    ``scheduler`` None starts a :class:`distributed.LocalCluster` of
    ``workers`` processes with one thread each (closed when done); otherwise
    it is the address of an existing scheduler, and the auvsim package and
    both FMUs are sent to its workers (they need Python with the pinned
    requirements, not this checkout). Progress: a tqdm bar over
    ``as_completed``.
    """
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        data: list[Any] = []
        if scheduler is None:
            plant_ref: FmuRef | str = str(Path(plant_fmu).resolve())
            controller_ref: FmuRef | str = str(Path(controller_fmu).resolve())
        else:
            with tempfile.TemporaryDirectory() as tmp:
                archive = Path(tmp) / "auvsim_package.zip"
                archive.write_bytes(_package_zip())
                client.upload_file(str(archive))
            refs = []
            for path in (plant_fmu, controller_fmu):
                ref, payload = FmuRef.of(path)
                refs.append(ref)
                data.append(client.scatter(payload, broadcast=True))
            plant_ref, controller_ref = refs
        client.register_plugin(ClosedLoopCache(), name=ClosedLoopCache.name)
        info = client.scheduler_info()
        n_workers = len(info["workers"])
        threads = sum(w.get("nthreads", 1) for w in info["workers"].values())
        size = batch or _default_batch(len(jobs), threads)
        batches = [list(jobs[i:i + size]) for i in range(0, len(jobs), size)]
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(jobs), desc="co-simulations", unit="run", smoothing=0.05)
        rows: list[dict[str, Any]] = []
        cpu_before = client.run(_process_cpu_seconds)
        start = time.perf_counter()
        futures = [client.submit(run_batch, b, plant_ref, controller_ref, *data, pure=False) for b in batches]
        for _, batch_rows in as_completed(futures, with_results=True):
            rows.extend(batch_rows)
            if on_row is not None:
                for row in batch_rows:
                    on_row(row)
            if bar is not None:
                bar.update(len(batch_rows))
        wall = time.perf_counter() - start
        if bar is not None:
            bar.close()
        cpu_after = client.run(_process_cpu_seconds)
        cpu = sum(cpu_after[w] - cpu_before.get(w, 0.0) for w in cpu_after)
        loads = sum(client.run(_loads_on_worker).values())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    rows.sort(key=lambda r: r["index"])
    return CampaignResult(rows=rows, wall_s=wall, workers=n_workers, threads=threads, loads=loads,
                          extra={"batch": size, "tasks": len(batches), "worker_cpu_s": cpu,
                                 "worker_busy": cpu / (wall * threads) if wall > 0 else math.nan,
                                 "load_average": os.getloadavg()[0]})


def _process_cpu_seconds() -> float:
    """CPU seconds this worker process has used (user + system)."""
    return time.process_time()


def _loads_on_worker(dask_worker: Any = None) -> int:
    plugin = dask_worker.plugins.get(ClosedLoopCache.name) if dask_worker is not None else None
    return plugin.loads if isinstance(plugin, ClosedLoopCache) else 0


# ---------------------------------------------------------------- reporting

#: Two-sided 95 % Student t quantiles t_{0.975, df} for df = 1..30.
_T975 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145,
         2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048,
         2.045, 2.042)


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
    identity = {"index", "scenario", "sea_state", "strategy", "seed", "error", "wall_s", "worker_pid"}
    seen: list[str] = []
    for row in rows:
        for k in row:
            if k not in identity and "." not in k and k not in seen:
                seen.append(k)
    ordered = [m for m in TABLE_METRICS if m in seen]
    return ordered + [m for m in seen if m not in ordered]


def summarise(rows: Sequence[Mapping[str, Any]], grid_names: Sequence[str]) -> dict[tuple[Any, ...], dict[str, Interval]]:
    """Per group (scenario, sea state, strategy, grid point): an :class:`Interval` per metric."""
    names = metric_names(rows)
    groups: dict[tuple[Any, ...], list[Mapping[str, Any]]] = {}
    for row in rows:
        if not row.get("error"):
            groups.setdefault(group_key(row, grid_names), []).append(row)
    return {key: {m: Interval.of(r.get(m, math.nan) for r in members) for m in names}
            for key, members in groups.items()}


def _fmt(x: float) -> str:
    if not np.isfinite(x):
        return "-"
    return f"{x:.3g}" if abs(x) < 1000 else f"{x:.0f}"


def results_table(summary: Mapping[tuple[Any, ...], Mapping[str, Interval]], grid_names: Sequence[str],
                  metrics_shown: Sequence[str] | None = None, percentiles: bool = False) -> str:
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
    back = ["error", "wall_s", "worker_pid"]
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


def plot_boxplots(rows: Sequence[Mapping[str, Any]], grid_names: Sequence[str], path: Path,
                  metrics_shown: Sequence[str] = ("sse_peak_deg", "sse_mean_abs_deg", "rmse_deg", "switches"),
                  title: str = "") -> Path:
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
    for ax in list(axes.flat)[len(shown):]:
        ax.set_visible(False)
    if title:
        fig.suptitle(title)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


__all__ = [
    "CampaignResult", "ClosedLoopCache", "FmuRef", "Interval", "Job", "build_experiment", "build_jobs",
    "check_grid", "grid_points", "load_grid", "plot_boxplots", "results_table", "run_batch", "run_campaign",
    "run_job", "run_metrics", "split_grid", "summarise", "write_csv", "write_parquet",
]
