"""The process-pool back-end: worker processes on this machine."""

from __future__ import annotations

import multiprocessing
import multiprocessing.util
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

from .worker import LOCAL_CACHE, CampaignResult, Job, Outcome, execute

#: Most jobs handed to a worker at once.
MAX_CHUNK: int = 8


def _start_worker() -> None:
    # multiprocessing's children leave without running atexit: free the FMU
    # instances and delete their extraction directories on the way out.
    multiprocessing.util.Finalize(None, LOCAL_CACHE.close, exitpriority=10)


def _execute(arguments: tuple[Job, str, str, bool]) -> Outcome:
    return execute(*arguments)


@dataclass(frozen=True)
class ProcessPool:
    """`workers` processes (default: one per core, at most one per job) from a
    fork server, each running jobs on its own loaded pair of FMUs."""

    workers: int | None = None

    def run(
        self,
        jobs: Sequence[Job],
        plant_fmu: str,
        controller_fmu: str,
        *,
        contain_failures: bool,
        progress: bool,
        on_outcome: Callable[[int, Outcome], None] | None,
    ) -> CampaignResult:
        workers = self.workers or min(len(jobs), os.cpu_count() or 1) or 1
        # Small chunks: a run costs milliseconds to a second, so the last chunk
        # decides how long one worker waits for the others at the end.
        chunk = max(1, min(MAX_CHUNK, len(jobs) // (8 * workers)))
        # A fork server's children, not forks of this process: a fork of a
        # process that runs other threads (a libcosim execution, a Dask
        # cluster, a test runner's helpers) can inherit a held lock and hang.
        context = multiprocessing.get_context("forkserver")
        arguments = [(job, plant_fmu, controller_fmu, contain_failures) for job in jobs]
        outcomes: list[Outcome] = []
        start = time.perf_counter()
        with ProcessPoolExecutor(workers, mp_context=context, initializer=_start_worker) as pool:
            results = pool.map(_execute, arguments, chunksize=chunk)
            if progress:
                from tqdm import tqdm

                results = tqdm(results, total=len(jobs), desc="co-simulations", unit="run")
            for index, outcome in enumerate(results):
                outcomes.append(outcome)
                if on_outcome is not None:
                    on_outcome(index, outcome)
        return CampaignResult(
            outcomes, time.perf_counter() - start, workers, workers, {"batch": chunk, "tasks": -(-len(jobs) // chunk)}
        )
