"""The process-pool back-end: worker processes on this machine.

A run that kills its worker process (a crashing FMU) breaks the whole pool.
With ``contain_failures`` the campaign goes on: every worker notes which job
it runs in the campaign's status directory (:mod:`.status`: the job, the
time the engine reached and the FMUs' log lines, in files that outlive the
process), so after a break the jobs that were running are run again one at
a time in a pool of their own; one that kills its worker again is reported
as a :class:`~.worker.RunFailure` with its case, seed, the time it reached
and its last log lines, and the other jobs continue in a fresh pool.
Without ``contain_failures`` a dead worker stops the campaign with an error.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.util
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass

from . import status
from .status import StatusDirectory
from .worker import LOCAL_CACHE, CampaignResult, Job, Outcome, execute

#: Most jobs handed to a worker at once.
MAX_CHUNK: int = 8


def _start_worker(status_dir: str) -> None:
    status.attach(status_dir)
    # multiprocessing's children leave without running atexit: free the FMU
    # instances and delete their extraction directories on the way out.
    multiprocessing.util.Finalize(None, LOCAL_CACHE.close, exitpriority=10)


def _execute_chunk(chunk: list[tuple[int, Job, str, str, bool, str]]) -> list[tuple[int, Outcome]]:
    out = []
    for index, job, plant_fmu, controller_fmu, contain_failures, master in chunk:
        progress = status.begin(str(index)) if contain_failures else None
        out.append((index, execute(job, plant_fmu, controller_fmu, contain_failures, master, progress)))
    return out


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
        master: str,
    ) -> CampaignResult:
        workers = self.workers or min(len(jobs), os.cpu_count() or 1) or 1
        # Small chunks: a run costs milliseconds to a second, so the last chunk
        # decides how long one worker waits for the others at the end.
        chunk = max(1, min(MAX_CHUNK, len(jobs) // (8 * workers)))
        outcomes: dict[int, Outcome] = {}
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(jobs), desc="co-simulations", unit="run")

        def done(index: int, outcome: Outcome) -> None:
            outcomes[index] = outcome
            if on_outcome is not None:
                on_outcome(index, outcome)
            if bar is not None:
                bar.update(1)

        status_dir = StatusDirectory.create("auvsim-pool-")
        start = time.perf_counter()
        try:
            pending = list(range(len(jobs)))
            while pending:
                broken = self._run_pool(
                    jobs, pending, workers, chunk, status_dir, plant_fmu, controller_fmu, contain_failures, master, done
                )
                pending = [i for i in pending if i not in outcomes]
                if not broken:
                    break
                # Which jobs were running when the pool broke: run each alone.
                running = status_dir.tokens()
                suspects = [i for i in pending if str(i) in running]
                if not contain_failures or not suspects:
                    raise RuntimeError(
                        f"a worker process died while running the campaign ({len(pending)} runs not done); "
                        "run with contain_failures to report the run that killed it and go on"
                    )
                status_dir.clear()
                for index in suspects:
                    if self._run_pool(jobs, [index], 1, 1, status_dir, plant_fmu, controller_fmu, True, master, done):
                        failure = status_dir.crash_failure(str(index), jobs[index])
                        if not contain_failures:
                            raise RuntimeError(failure.error)
                        done(index, Outcome(failure, 0.0, 0.0, -1, 0))
                    status_dir.clear()
                pending = [i for i in pending if i not in outcomes]
        finally:
            status_dir.remove()
            if bar is not None:
                bar.close()
        ordered = [outcomes[i] for i in range(len(jobs))]
        return CampaignResult(
            ordered, time.perf_counter() - start, workers, workers, {"batch": chunk, "tasks": -(-len(jobs) // chunk)}
        )

    @staticmethod
    def _run_pool(
        jobs: Sequence[Job],
        indices: list[int],
        workers: int,
        chunk: int,
        status_dir: StatusDirectory,
        plant_fmu: str,
        controller_fmu: str,
        contain_failures: bool,
        master: str,
        done: Callable[[int, Outcome], None],
    ) -> bool:
        """Run `indices` in a fresh pool; True if a worker process died."""
        # A fork server's children, not forks of this process: a fork of a
        # process that runs other threads (a libcosim execution, a Dask
        # cluster, a test runner's helpers) can inherit a held lock and hang.
        context = multiprocessing.get_context("forkserver")
        chunks = [
            [(i, jobs[i], plant_fmu, controller_fmu, contain_failures, master) for i in indices[k : k + chunk]]
            for k in range(0, len(indices), chunk)
        ]
        with ProcessPoolExecutor(
            min(workers, len(chunks)), mp_context=context, initializer=_start_worker, initargs=(str(status_dir.path),)
        ) as pool:
            futures = {pool.submit(_execute_chunk, c) for c in chunks}
            broken = False
            while futures:
                finished, futures = wait(futures, return_when=FIRST_COMPLETED)
                for future in finished:
                    try:
                        for index, outcome in future.result():
                            done(index, outcome)
                    except BrokenProcessPool:
                        broken = True
            return broken


__all__ = ["ProcessPool"]
