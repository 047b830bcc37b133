"""The Dask back-end: a local cluster of worker processes, or an existing
cluster given by its scheduler's address.

With ``contain_failures`` a run that kills its worker process is reported
like the process pool reports it (:mod:`.status`): each task gets the
campaign's status directory and a token per run, the worker notes the run
it starts there and the engine writes the time it reaches and the FMUs' log
lines beside it, and the client reads them back when the task's worker
dies. That needs the workers to see the client's files: always so for the
:class:`~distributed.LocalCluster` the back-end starts; a ``scheduler``'s
workers are asked whether they see the directory (made in the client's
``TMPDIR``), and a crash on one that does not is reported without the time
and log, saying why.
"""

from __future__ import annotations

import io
import itertools
import os
import tempfile
import time
import zipfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..paths import ENGINE_LIBRARY_ENV, engine_library_path
from . import status
from .status import StatusDirectory
from distributed.diagnostics.plugin import WorkerPlugin

from .worker import CampaignResult, ClosedLoopCache, FmuRef, Job, Outcome, RunFailure, execute, fmu_path


class ClosedLoopCachePlugin(ClosedLoopCache, WorkerPlugin):
    """The :class:`~.worker.ClosedLoopCache` as a Dask worker plugin (its
    setup and teardown are the plugin's)."""


#: How many times a run whose worker died before it started is submitted again.
REQUEUES: int = 2


def run_batch(
    jobs: Sequence[Job],
    plant: str | FmuRef,
    controller: str | FmuRef,
    contain_failures: bool,
    master: str,
    plant_data: bytes | None = None,
    controller_data: bytes | None = None,
    engine: FmuRef | None = None,
    engine_data: bytes | None = None,
    *,
    status_dir: str | None = None,
    tokens: Sequence[str] = (),
) -> list[Outcome]:
    """:func:`~.worker.execute` for each of `jobs` (one Dask task). A worker
    without this checkout gets the engine library as bytes (`engine`). With
    `status_dir` (if this worker sees it) each run is noted there under its
    token (:func:`.status.begin`) before it starts."""
    plant_fmu, controller_fmu = fmu_path(plant, plant_data), fmu_path(controller, controller_data)
    if engine is not None:
        os.environ[ENGINE_LIBRARY_ENV] = fmu_path(engine, engine_data)
    attached = status.attach(status_dir)  # before the FMUs are loaded: it sets the engine's log directory
    outcomes = []
    for i, job in enumerate(jobs):
        progress = status.begin(tokens[i]) if attached and i < len(tokens) else None
        outcomes.append(execute(job, plant_fmu, controller_fmu, contain_failures, master, progress))
    return outcomes


def task_failure(
    job: Job, exc: BaseException, crashed: bool, status_dir: StatusDirectory | None, token: str, visible: bool
) -> RunFailure:
    """The failure of a task that ran `job` alone under `token`. `crashed`:
    its worker process died (:class:`~distributed.KilledWorker`); then the
    status files say the time it reached and its log lines, if the workers
    see `status_dir` (`visible`) or this run's worker noted it there."""
    if crashed and status_dir is not None and (visible or token in status_dir.tokens()):
        return status_dir.crash_failure(token, job, "the Dask worker process")
    error = f"WorkerCrash: the Dask worker running it died or failed the task ({type(exc).__name__}: {exc})"
    if crashed and status_dir is not None:
        error += (
            "; the time it reached and the FMUs' log are unavailable: the worker is remote "
            f"(it does not see this client's status directory {status_dir.path})"
        )
    return RunFailure(job.case, job.seed, error)


def package_zip() -> bytes:
    """The auvsim package as a zip (for workers that do not have this checkout)."""
    package = Path(__file__).resolve().parents[1]
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for source in sorted(package.rglob("*.py")):
            archive.write(source, f"auvsim/{source.relative_to(package).as_posix()}")
    return buffer.getvalue()


def default_batch(n_jobs: int, threads: int) -> int:
    """Jobs per task: enough tasks to balance the load (about 16 per worker
    thread), few enough that the scheduler's per-task cost stays small."""
    return max(1, min(8, n_jobs // max(1, 16 * threads)))


@dataclass(frozen=True)
class DaskCluster:
    """``scheduler`` None: a :class:`distributed.LocalCluster` of `workers`
    processes with one thread each, started for the campaign and closed after
    it. Otherwise the address of an existing scheduler: the auvsim package
    and both FMUs are sent to its workers (they need Python with the pinned
    requirements, not this checkout). `batch`: jobs per task (default
    :func:`default_batch`). With ``contain_failures`` a task that fails (its
    worker killed by a crashing FMU) has its jobs run one per task, and a job
    that fails alone is reported as a :class:`~.worker.RunFailure`; if it
    killed its worker process, with the time it reached and the FMUs' last
    log lines where the worker shares this client's file system."""

    workers: int = 2
    scheduler: str | None = None
    batch: int | None = None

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
    ) -> CampaignResult:
        import dask
        from distributed import Client, KilledWorker, LocalCluster, as_completed

        cluster = None
        if self.scheduler is None:
            # A task whose worker dies is not retried on the others: a
            # crashing FMU would take them all down in turn.
            with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
                cluster = LocalCluster(
                    n_workers=self.workers, threads_per_worker=1, processes=True, dashboard_address=None
                )
            client = Client(cluster)
        else:
            client = Client(self.scheduler)
        status_dir = StatusDirectory.create("auvsim-dask-") if contain_failures else None
        # Whether the workers see the status directory (a LocalCluster's do).
        visible = status_dir is not None
        try:
            data: list[Any] = []
            engine: list[Any] = []
            if self.scheduler is None:
                plant: FmuRef | str = str(Path(plant_fmu).resolve())
                controller: FmuRef | str = str(Path(controller_fmu).resolve())
            else:
                with tempfile.TemporaryDirectory() as tmp:
                    archive = Path(tmp) / "auvsim_package.zip"
                    archive.write_bytes(package_zip())
                    client.upload_file(str(archive))
                refs = []
                for path in (plant_fmu, controller_fmu):
                    ref, payload = FmuRef.of(path)
                    refs.append(ref)
                    data.append(client.scatter(payload, broadcast=True))
                plant, controller = refs
                if master == "engine":
                    ref, payload = FmuRef.of(engine_library_path())
                    engine = [ref, client.scatter(payload, broadcast=True)]
            client.register_plugin(ClosedLoopCachePlugin(), name=ClosedLoopCache.name)
            if status_dir is not None and self.scheduler is not None:
                seen = client.run(status.sees, str(status_dir.path)).values()
                visible = bool(seen) and all(seen)
            info = client.scheduler_info()
            n_workers = len(info["workers"])
            threads = sum(w.get("nthreads", 1) for w in info["workers"].values())
            size = self.batch or default_batch(len(jobs), threads)
            starts = range(0, len(jobs), size)
            bar = None
            if progress:
                from tqdm import tqdm

                bar = tqdm(total=len(jobs), desc="co-simulations", unit="run", smoothing=0.05)
            outcomes: list[Outcome | None] = [None] * len(jobs)
            start = time.perf_counter()

            def submit(first: int, count: int) -> Any:
                batch = jobs[first : first + count]
                serial = next(serials)
                marks = {}
                if status_dir is not None:
                    # One token per run and submission: a run retried alone is told from its first attempt.
                    marks = {"status_dir": str(status_dir.path), "tokens": [f"{j}:{serial}" for j in range(count)]}
                future = client.submit(
                    run_batch, batch, plant, controller, contain_failures, master, *data, *engine, **marks, pure=False
                )
                futures[future] = (first, count, serial)
                return future

            serials = itertools.count()
            requeued: dict[int, int] = {}
            futures: dict[Any, tuple[int, int, int]] = {}
            for i in starts:
                submit(i, min(size, len(jobs) - i))
            running = as_completed(list(futures), with_results=True, raise_errors=False)
            for future, value in running:
                first, count, serial = futures.pop(future)
                if future.status in ("error", "cancelled"):
                    # A cancelled task (its inputs were lost with a dead worker)
                    # comes as the exception itself, a failed one as (type, exc, tb).
                    exc = value if isinstance(value, BaseException) else value[1]
                    if not contain_failures:
                        raise exc
                    if count > 1:
                        # Which job failed its worker: run each alone.
                        for j in range(first, first + count):
                            running.add(submit(j, 1))
                        continue
                    crashed, token = isinstance(exc, KilledWorker), f"0:{serial}"
                    never_started = future.status == "cancelled" or (
                        crashed and visible and status_dir is not None and token not in status_dir.tokens()
                    )
                    if never_started:
                        if requeued.get(first, 0) < REQUEUES:
                            # It waited on the worker another run crashed, or lost its inputs with it.
                            requeued[first] = requeued.get(first, 0) + 1
                            running.add(submit(first, 1))
                            continue
                        # Not its own crash: say so rather than blame it.
                        failure = RunFailure(
                            jobs[first].case,
                            jobs[first].seed,
                            f"WorkerCrash: never started; {REQUEUES + 1} attempts each lost their worker or "
                            f"their inputs to another run ({type(exc).__name__}: {exc})",
                        )
                    else:
                        failure = task_failure(jobs[first], exc, crashed, status_dir, token, visible)
                    value = [Outcome(failure, 0.0, 0.0, -1, 0)]
                for offset, outcome in enumerate(value):
                    outcomes[first + offset] = outcome
                    if on_outcome is not None:
                        on_outcome(first + offset, outcome)
                if bar is not None:
                    bar.update(len(value))
            wall = time.perf_counter() - start
            if bar is not None:
                bar.close()
        finally:
            if status_dir is not None and self.scheduler is not None:
                try:  # the workers outlive the campaign: no engine of theirs logs into a deleted directory
                    client.run(status.attach, None)
                except Exception:  # noqa: BLE001 - an unhealthy cluster must not hide the campaign's outcome
                    pass
            client.close()
            if cluster is not None:
                cluster.close()
            if status_dir is not None:
                status_dir.remove()
        done = [o for o in outcomes if o is not None]
        return CampaignResult(done, wall, n_workers, threads, {"batch": size, "tasks": len(starts)})
