"""What a campaign worker does, whatever the back-end: keep one loaded closed
loop per FMU pair (:class:`ClosedLoopCache`), run a :class:`Job` on it and
time it (:func:`execute`); and the types both back-ends return."""

from __future__ import annotations

import atexit
import ctypes
import hashlib
import math
import os
import shutil
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from ..cosim import ClosedLoop, CoSimulationError
from ..engine import MASTERS, EngineLoop, open_master


@dataclass(frozen=True)
class Job:
    """One co-simulation: ``keep(case, seed, ClosedLoop.run(build(case, seed)))``.
    `build` and `keep` must be picklable (module-level functions or partials)."""

    build: Callable[[Any, int], Any]
    keep: Callable[[Any, int, Any], Any]
    case: Any
    seed: int


@dataclass(frozen=True)
class RunFailure:
    """A run that failed: its case, seed, the error (type and message, with
    the FMUs' log lines when the master has them) and the communication time
    it failed at (None: before the loop, or unknown)."""

    case: Any
    seed: int
    error: str
    time: float | None = None


@dataclass(frozen=True)
class Outcome:
    """A job's record (or :class:`RunFailure`), its wall and CPU seconds on the
    worker, the worker's process id, and how many closed loops that worker
    process had loaded after it (one per thread when reuse works)."""

    value: Any
    wall_s: float
    cpu_s: float
    worker_pid: int
    loads: int

    @property
    def failed(self) -> bool:
        return isinstance(self.value, RunFailure)


@dataclass
class CampaignResult:
    """Outcomes in job order and how the campaign ran."""

    outcomes: list[Outcome]
    wall_s: float
    """Seconds from the first submission to the last result."""
    workers: int
    threads: int
    extra: dict[str, Any] = field(default_factory=dict)
    """Back-end details: ``batch`` (jobs per task), ``tasks``."""

    @property
    def loads(self) -> int:
        """Closed loops the workers loaded (the last count seen from each worker process)."""
        last: dict[int, int] = {}
        for o in self.outcomes:
            last[o.worker_pid] = max(last.get(o.worker_pid, 0), o.loads)
        return sum(last.values())

    @property
    def worker_cpu_s(self) -> float:
        """CPU seconds the runs took on the workers."""
        return sum(o.cpu_s for o in self.outcomes)

    @property
    def worker_busy(self) -> float:
        """Share of wall time x threads the workers spent on a CPU: below about
        0.9 they waited for one (another program's load)."""
        return self.worker_cpu_s / (self.wall_s * self.threads) if self.wall_s > 0 else math.nan

    @property
    def runs_per_s(self) -> float:
        return len(self.outcomes) / self.wall_s if self.wall_s > 0 else math.nan

    @property
    def failures(self) -> list[RunFailure]:
        return [o.value for o in self.outcomes if o.failed]


class Backend(Protocol):
    """Where a campaign's jobs run (:class:`~.pool.ProcessPool`, :class:`~.dask_cluster.DaskCluster`)."""

    def run(
        self,
        jobs: Sequence[Job],
        plant_fmu: str,
        controller_fmu: str,
        *,
        contain_failures: bool,
        progress: bool,
        on_outcome: Callable[[int, Outcome], None] | None,
        master: str,
    ) -> CampaignResult: ...


class ClosedLoopCache:
    """Loaded closed loops of one worker process, one per thread and FMU pair.

    On a Dask worker it is registered as a worker plugin (name :attr:`name`;
    :class:`~.dask_cluster.ClosedLoopCachePlugin`) and :meth:`teardown` frees the FMU instances and deletes their extraction
    directories when the worker closes; elsewhere (a process-pool worker, or
    before the plugin is registered) a module-level instance serves. The state
    is made in :meth:`setup`, on the worker, so the plugin pickles as an empty
    object.
    """

    name = "auvsim-closed-loop-cache"

    def __init__(self) -> None:
        self.loads = 0

    def setup(self, worker: Any = None) -> None:
        self._loops: dict[tuple[int, str, str, str], ClosedLoop | EngineLoop] = {}
        self._lock = threading.Lock()
        self.loads = 0

    def teardown(self, worker: Any = None) -> None:
        self.close()

    def get(self, plant_fmu: str, controller_fmu: str, master: str = MASTERS[0]) -> ClosedLoop | EngineLoop:
        key = (threading.get_ident(), plant_fmu, controller_fmu, master)
        loop = self._loops.get(key)
        if loop is None:
            loop = open_master(master, plant_fmu, controller_fmu)
            with self._lock:
                self._loops[key] = loop
                self.loads += 1
        return loop

    def evict(self, plant_fmu: str, controller_fmu: str, master: str = MASTERS[0]) -> None:
        """Close and forget this thread's loop (after a failed run: the next run loads afresh)."""
        with self._lock:
            loop = self._loops.pop((threading.get_ident(), plant_fmu, controller_fmu, master), None)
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


LOCAL_CACHE = ClosedLoopCache()
LOCAL_CACHE.setup()
atexit.register(LOCAL_CACHE.close)


def _cache() -> ClosedLoopCache:
    # Only a process that imported distributed can be a Dask worker; the
    # others (process-pool workers) never import it.
    distributed = sys.modules.get("distributed")
    try:
        plugin = distributed.get_worker().plugins.get(ClosedLoopCache.name) if distributed else None
    except ValueError:  # not on a worker
        plugin = None
    return plugin if isinstance(plugin, ClosedLoopCache) else LOCAL_CACHE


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


def fmu_path(fmu: str | FmuRef, data: bytes | None = None) -> str:
    """The local path of an FMU given by path or sent as bytes."""
    return fmu.local_path(data) if isinstance(fmu, FmuRef) else str(fmu)


def execute(
    job: Job,
    plant_fmu: str,
    controller_fmu: str,
    contain_failures: bool,
    master: str = MASTERS[0],
    progress: ctypes.c_double | None = None,
) -> Outcome:
    """Run `job` on this worker thread's loaded master (`master`: one of
    :data:`~auvsim.engine.MASTERS`) for the FMU pair. The engine writes the
    communication time it reaches into `progress` (if given).

    A failure raises, or with `contain_failures` becomes the outcome's
    :class:`RunFailure` and the master is loaded afresh for the next run.
    """
    cache = _cache()
    wall, cpu = time.perf_counter(), time.process_time()
    try:
        loop = cache.get(plant_fmu, controller_fmu, master)
        experiment = job.build(job.case, job.seed)
        result = loop.run(experiment, progress) if isinstance(loop, EngineLoop) else loop.run(experiment)
        value = job.keep(job.case, job.seed, result)
    except Exception as exc:  # noqa: BLE001 - reported per run, the campaign goes on
        if not contain_failures:
            raise
        cache.evict(plant_fmu, controller_fmu, master)
        failed_at = exc.time if isinstance(exc, CoSimulationError) else None
        value = RunFailure(job.case, job.seed, f"{type(exc).__name__}: {exc}", failed_at)
    return Outcome(value, time.perf_counter() - wall, time.process_time() - cpu, os.getpid(), cache.loads)
