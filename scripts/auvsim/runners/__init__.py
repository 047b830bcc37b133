"""One campaign API over two back-ends: many co-simulations, each made by a
:class:`Job`, run on worker processes that keep one loaded pair of FMUs.

* :class:`ProcessPool`: worker processes on this machine (a fork server's
  children, :mod:`concurrent.futures`);
* :class:`DaskCluster`: a Dask cluster, a :class:`distributed.LocalCluster` of
  worker processes by default or an existing one given by its scheduler's
  address (the package and both FMUs are then sent to its workers).

A job is ``build(case, seed) -> Experiment`` and ``keep(case, seed, result)
-> record``: both run on the worker, so only the record travels back (a small
summary, never the signals unless `keep` keeps them). Every worker process
loads the FMUs once (:class:`~.worker.ClosedLoopCache`) into the chosen
master, the compiled engine (``master="engine"``, the default) or the Python
reference master (``"python"``), and starts each run with ``fmi2Reset``. :func:`run_campaign` returns an :class:`Outcome` per job in
job order; with ``contain_failures`` a failed run's outcome holds a
:class:`RunFailure` (its case, seed and error) and the campaign goes on,
otherwise the first failure is raised. :func:`run_jobs` is the short form for
the paper campaign: records only, failures raised.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from ..engine import MASTERS
from .pool import ProcessPool
from .worker import Backend, CampaignResult, ClosedLoopCache, FmuRef, Job, Outcome, RunFailure

if TYPE_CHECKING:
    from .dask_cluster import DaskCluster


def __getattr__(name: str) -> Any:
    # Dask is imported when asked for: a process-pool worker that unpickles a
    # job from this package does not pay distributed's second of imports.
    if name == "DaskCluster":
        from .dask_cluster import DaskCluster

        return DaskCluster
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


Case_ = TypeVar("Case_")
Record_ = TypeVar("Record_")


def run_campaign(
    jobs: Sequence[Job],
    plant_fmu: str | Path,
    controller_fmu: str | Path,
    backend: Backend | None = None,
    *,
    contain_failures: bool = False,
    progress: bool = True,
    on_outcome: Callable[[int, Outcome], None] | None = None,
    master: str = MASTERS[0],
) -> CampaignResult:
    """Run `jobs` on `backend` (default: a :class:`ProcessPool` on every core)
    with `master` (one of :data:`~auvsim.engine.MASTERS`) and return their
    outcomes in job order. ``on_outcome(index, outcome)`` is called as each
    job completes, in completion order."""
    if master not in MASTERS:
        raise ValueError(f"master must be one of {MASTERS}, got {master!r}")
    chosen = backend if backend is not None else ProcessPool()
    return chosen.run(
        list(jobs),
        str(plant_fmu),
        str(controller_fmu),
        contain_failures=contain_failures,
        progress=progress,
        on_outcome=on_outcome,
        master=master,
    )


def run_jobs(
    cases: Sequence[Case_],
    seeds: Iterable[int],
    build: Callable[[Case_, int], Any],
    keep: Callable[[Case_, int, Any], Record_],
    plant_fmu: str | Path,
    controller_fmu: str | Path,
    workers: int | None = None,
    progress: bool = True,
    backend: Backend | None = None,
    master: str = MASTERS[0],
) -> list[Record_]:
    """``keep(case, seed, result)`` of ``build(case, seed)`` for every case and
    seed (seeds innermost), in that order; the first failure is raised.
    `build` and `keep` must be picklable (module-level functions or partials
    of them). Default back-end: a :class:`ProcessPool` of `workers` processes."""
    jobs = [Job(build, keep, case, seed) for case in cases for seed in seeds]
    result = run_campaign(
        jobs, plant_fmu, controller_fmu, backend or ProcessPool(workers), progress=progress, master=master
    )
    return [outcome.value for outcome in result.outcomes]


__all__ = [
    "Backend",
    "CampaignResult",
    "ClosedLoopCache",
    "DaskCluster",
    "FmuRef",
    "Job",
    "Outcome",
    "ProcessPool",
    "RunFailure",
    "run_campaign",
    "run_jobs",
]
