"""The process-pool back-end: worker processes on this machine.

A run that kills its worker process (a crashing FMU) breaks the whole pool.
With ``contain_failures`` the campaign goes on: every worker notes which job
it runs in a small status file, and the engine writes the communication
time it reached into a shared page beside it, so after a break the jobs that
were running are run again one at a time in a pool of their own; one that
kills its worker again is reported as a :class:`~.worker.RunFailure` with
its case, seed and the time it reached, and the other jobs continue in a
fresh pool. Without ``contain_failures`` a dead worker stops the campaign
with an error.
"""

from __future__ import annotations

import ctypes
import mmap
import multiprocessing
import multiprocessing.util
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path

from ..engine import LOG_DIR_ENV
from .worker import LOCAL_CACHE, CampaignResult, Job, Outcome, RunFailure, execute

#: Most jobs handed to a worker at once.
MAX_CHUNK: int = 8

#: The directory of this worker process's status files (set by the initializer).
_STATUS_DIR: Path | None = None


def _start_worker(status_dir: str) -> None:
    global _STATUS_DIR
    _STATUS_DIR = Path(status_dir)
    os.environ[LOG_DIR_ENV] = status_dir
    # multiprocessing's children leave without running atexit: free the FMU
    # instances and delete their extraction directories on the way out.
    multiprocessing.util.Finalize(None, LOCAL_CACHE.close, exitpriority=10)


class _Progress:
    """This worker's shared page: the engine writes the communication time into it."""

    def __init__(self, path: Path) -> None:
        with open(path, "wb") as f:
            f.write(b"\0" * 8)
        self._file = open(path, "r+b")  # noqa: SIM115 - lives as long as the worker
        self._map = mmap.mmap(self._file.fileno(), 8)
        self.value = ctypes.c_double.from_buffer(self._map)


_PROGRESS: _Progress | None = None


def _execute_chunk(chunk: list[tuple[int, Job, str, str, bool, str]]) -> list[tuple[int, Outcome]]:
    global _PROGRESS
    out = []
    status_dir = _STATUS_DIR
    for index, job, plant_fmu, controller_fmu, contain_failures, master in chunk:
        if status_dir is not None and contain_failures:
            if _PROGRESS is None:
                _PROGRESS = _Progress(status_dir / f"{os.getpid()}.time")
            _PROGRESS.value.value = float("nan")
            (status_dir / f"{os.getpid()}.job").write_text(str(index))
        progress = _PROGRESS.value if _PROGRESS is not None else None
        out.append((index, execute(job, plant_fmu, controller_fmu, contain_failures, master, progress)))
    return out


def _crash_description(status_dir: Path, index: int, job: Job) -> RunFailure:
    """The failure of a job that killed its worker, with the time it reached."""
    reached = None
    for path in status_dir.glob("*.job"):
        if path.read_text() == str(index):
            raw = (path.with_suffix(".time")).read_bytes() if path.with_suffix(".time").is_file() else b""
            if len(raw) == 8:
                value = ctypes.c_double.from_buffer_copy(raw).value
                reached = None if value != value else value  # NaN: before the first step
    where = f" at t = {reached} s" if reached is not None else " before the first step"
    log = [line for path in sorted(status_dir.glob("*.log")) for line in path.read_text().splitlines()]
    shown = f"; log: {' | '.join(log[-20:])}" if log else "; the FMUs logged nothing"
    return RunFailure(
        job.case, job.seed, f"WorkerCrash: the worker process died{where} (an FMU crashed it){shown}", reached
    )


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

        status_dir = Path(tempfile.mkdtemp(prefix="auvsim-pool-"))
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
                suspects = [i for i in pending if any(p.read_text() == str(i) for p in status_dir.glob("*.job"))]
                if not contain_failures or not suspects:
                    raise RuntimeError(
                        f"a worker process died while running the campaign ({len(pending)} runs not done); "
                        "run with contain_failures to report the run that killed it and go on"
                    )
                for path in status_dir.glob("*"):
                    path.unlink()
                for index in suspects:
                    if self._run_pool(jobs, [index], 1, 1, status_dir, plant_fmu, controller_fmu, True, master, done):
                        failure = _crash_description(status_dir, index, jobs[index])
                        if not contain_failures:
                            raise RuntimeError(failure.error)
                        done(index, Outcome(failure, 0.0, 0.0, -1, 0))
                    for path in status_dir.glob("*"):
                        path.unlink()
                pending = [i for i in pending if i not in outcomes]
        finally:
            shutil.rmtree(status_dir, ignore_errors=True)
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
        status_dir: Path,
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
            min(workers, len(chunks)), mp_context=context, initializer=_start_worker, initargs=(str(status_dir),)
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
