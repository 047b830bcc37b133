"""Status files that outlive a worker process an FMU crashed, for both
back-ends (:mod:`.pool`, :mod:`.dask_cluster`).

A campaign makes a status directory (:class:`StatusDirectory`; on Dask
with ``contain_failures`` only) and tells its workers where it is. There, each
worker thread notes the run it starts in ``<pid>-<thread>.job`` (the run's
token, the process id and how long the process's log was), and the engine
writes the communication time it reaches into a shared page beside it
(``<pid>-<thread>.time``, the ``progress`` argument of
:meth:`~auvsim.engine.EngineLoop.run`) and appends its FMUs' log lines to
``<pid>.log`` as they arrive (:data:`~auvsim.engine.LOG_DIR_ENV`). When a
worker process dies, the client reads these files back: which run it held,
the time it reached and the log lines that run wrote
(:meth:`StatusDirectory.crash_failure`).

The log file is the process's: on a worker process with several threads it
holds the lines of the runs beside the one that crashed too.

Worker side: :func:`attach` (once per process, or per task) and
:func:`begin` (before each run). Files are never deleted while their
process lives (its page and log stay open), only with the directory, or by
:meth:`StatusDirectory.clear` between two process pools.
"""

from __future__ import annotations

import ctypes
import json
import mmap
import os
import shutil
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path

from ..engine import LOG_DIR_ENV
from .worker import Job, RunFailure

#: Log lines a crash report shows (the last ones).
LOG_TAIL: int = 20


@dataclass(frozen=True)
class RunStatus:
    """What the status files say about one run."""

    token: str
    pid: int
    reached: float | None
    """Communication time the engine reached (None: before the first step)."""
    log: list[str]
    """The log lines written since the run started."""


class StatusDirectory:
    """The client's side of a status directory."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    @staticmethod
    def create(prefix: str) -> "StatusDirectory":
        """A new, empty directory in the temporary directory (``TMPDIR``)."""
        return StatusDirectory(tempfile.mkdtemp(prefix=prefix))

    def tokens(self) -> set[str]:
        """The runs the worker threads started last (one per thread)."""
        return {record["token"] for record in self._records()}

    def status(self, token: str) -> RunStatus | None:
        """The run `token` as the files recorded it (the latest attempt if
        several processes ran it), or None if no worker noted it."""
        held = [(path, record) for path, record in self._records(with_paths=True) if record["token"] == token]
        if not held:
            return None
        path, record = max(held, key=lambda item: item[0].stat().st_mtime_ns)
        reached = None
        raw = path.with_suffix(".time").read_bytes() if path.with_suffix(".time").is_file() else b""
        if len(raw) == 8:
            value = ctypes.c_double.from_buffer_copy(raw).value
            reached = None if value != value else value  # NaN: before the first step
        log_path = self.path / f"{record['pid']}.log"
        log: list[str] = []
        if log_path.is_file():
            with open(log_path, "rb") as f:
                f.seek(record["log_offset"])
                log = f.read().decode("utf-8", "replace").splitlines()
        return RunStatus(token, record["pid"], reached, log)

    def crash_failure(self, token: str, job: Job, worker: str = "the worker process") -> RunFailure:
        """The :class:`RunFailure` of run `token` (`job`), which killed its
        worker process: the time it reached and its last log lines."""
        status = self.status(token)
        reached = status.reached if status is not None else None
        where = f" at t = {reached} s" if reached is not None else " before the first step"
        log = status.log if status is not None else []
        shown = f"; log: {' | '.join(log[-LOG_TAIL:])}" if log else "; the FMUs logged nothing"
        return RunFailure(job.case, job.seed, f"WorkerCrash: {worker} died{where} (an FMU crashed it){shown}", reached)

    def clear(self) -> None:
        """Delete every status file (only once no worker process uses them)."""
        for path in self.path.glob("*"):
            path.unlink()

    def remove(self) -> None:
        shutil.rmtree(self.path, ignore_errors=True)

    def _records(self, with_paths: bool = False) -> list:
        records = []
        for path in self.path.glob("*.job"):
            try:
                record = json.loads(path.read_text())
            except (OSError, ValueError):  # being written, or cut short by the crash
                continue
            records.append((path, record) if with_paths else record)
        return records


def sees(directory: str) -> bool:
    """Whether this process sees `directory` (a worker on the client's file system)."""
    return Path(directory).is_dir()


class _Page:
    """One thread's shared page: the engine writes the communication time into it."""

    def __init__(self, path: Path) -> None:
        with open(path, "wb") as f:
            f.write(b"\0" * 8)
        self._file = open(path, "r+b")  # noqa: SIM115 - lives as long as the thread's status
        self._map = mmap.mmap(self._file.fileno(), 8)
        self.value = ctypes.c_double.from_buffer(self._map)


_LOCK = threading.Lock()
_ATTACHED: Path | None = None
_PAGES: dict[int, _Page] = {}


def attach(directory: str | None) -> bool:
    """Write this process's status files into `directory` (None, or a
    directory this process cannot see: write none). Sets
    :data:`~auvsim.engine.LOG_DIR_ENV`, so call it before the FMUs are loaded.
    True if attached."""
    global _ATTACHED, _PAGES
    path = Path(directory) if directory is not None and sees(directory) else None
    with _LOCK:
        if path == _ATTACHED:
            return path is not None
        if _ATTACHED is not None and os.environ.get(LOG_DIR_ENV) == str(_ATTACHED):
            del os.environ[LOG_DIR_ENV]
        _ATTACHED, _PAGES = path, {}
        if path is not None:
            os.environ[LOG_DIR_ENV] = str(path)
    return path is not None


def begin(token: str) -> ctypes.c_double | None:
    """Note that this thread starts run `token`; the page the engine writes
    its time into (None if not attached)."""
    with _LOCK:
        directory = _ATTACHED
        if directory is None:
            return None
        thread = threading.get_native_id()
        stem = f"{os.getpid()}-{thread}"
        page = _PAGES.get(thread)
        if page is None:
            page = _PAGES[thread] = _Page(directory / f"{stem}.time")
    page.value.value = float("nan")
    log = directory / f"{os.getpid()}.log"
    offset = log.stat().st_size if log.is_file() else 0
    record = {"token": token, "pid": os.getpid(), "log_offset": offset}
    (directory / f"{stem}.job").write_text(json.dumps(record))
    return page.value


__all__ = ["LOG_TAIL", "RunStatus", "StatusDirectory", "attach", "begin", "sees"]
