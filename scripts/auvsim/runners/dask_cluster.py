"""The Dask back-end: a local cluster of worker processes, or an existing
cluster given by its scheduler's address."""

from __future__ import annotations

import io
import os
import tempfile
import time
import zipfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..paths import ENGINE_LIBRARY_ENV, engine_library_path
from .worker import CampaignResult, ClosedLoopCache, FmuRef, Job, Outcome, RunFailure, execute, fmu_path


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
) -> list[Outcome]:
    """:func:`~.worker.execute` for each of `jobs` (one Dask task). A worker
    without this checkout gets the engine library as bytes (`engine`)."""
    plant_fmu, controller_fmu = fmu_path(plant, plant_data), fmu_path(controller, controller_data)
    if engine is not None:
        os.environ[ENGINE_LIBRARY_ENV] = fmu_path(engine, engine_data)
    return [execute(job, plant_fmu, controller_fmu, contain_failures, master) for job in jobs]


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
    that fails alone is reported as a :class:`~.worker.RunFailure`."""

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
        from distributed import Client, LocalCluster, as_completed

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
            client.register_plugin(ClosedLoopCache(), name=ClosedLoopCache.name)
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
                future = client.submit(
                    run_batch, batch, plant, controller, contain_failures, master, *data, *engine, pure=False
                )
                futures[future] = (first, count)
                return future

            futures: dict[Any, tuple[int, int]] = {}
            for i in starts:
                submit(i, min(size, len(jobs) - i))
            running = as_completed(list(futures), with_results=True, raise_errors=False)
            for future, value in running:
                first, count = futures.pop(future)
                if future.status == "error":
                    _, exc, _ = value
                    if not contain_failures:
                        raise exc
                    if count > 1:
                        # Which job failed its worker: run each alone.
                        for j in range(first, first + count):
                            running.add(submit(j, 1))
                        continue
                    job = jobs[first]
                    error = (
                        f"WorkerCrash: the Dask worker running it died or failed the task ({type(exc).__name__}: {exc})"
                    )
                    value = [Outcome(RunFailure(job.case, job.seed, error), 0.0, 0.0, -1, 0)]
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
            client.close()
            if cluster is not None:
                cluster.close()
        done = [o for o in outcomes if o is not None]
        return CampaignResult(done, wall, n_workers, threads, {"batch": size, "tasks": len(starts)})
