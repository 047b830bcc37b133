"""The campaign API (auvsim.runners): the same jobs give the same records on
the process pool and on Dask, in job order; a failing run is contained and
explained when asked, raised otherwise; the strategy codes the tooling uses
are the ones the controller FMU declares."""

from __future__ import annotations

import dataclasses
import functools
import math
import os
from pathlib import Path

import pytest

from auvsim import strategies
from auvsim.campaign import Case, experiment
from auvsim.cosim import CoSimResult, CoSimulationError, Experiment
from auvsim.runners import DaskCluster, Job, ProcessPool, RunFailure, run_campaign, run_jobs
from auvsim.runners import status
from auvsim.runners.dask_cluster import package_zip, task_failure
from auvsim.runners.status import StatusDirectory

CASES = [Case("ss3", "PID"), Case("ss4", "FOADRC"), Case("fused", "fusion")]
SEEDS = (1, 2)


def short(case: Case, seed: int) -> Experiment:
    """The paper case cut to 5 s (the runners are under test, not the paper)."""
    return dataclasses.replace(experiment(case, seed), stop_time=5.0)


def final_heading(case: Case, seed: int, result: CoSimResult) -> tuple[str, str, int, float, int]:
    return case.scenario, case.strategy, seed, float(result.heading[-1]), len(result.time)


def refused(case: Case, seed: int) -> Experiment:
    """Seed 2 asks for a GL memory the controller refuses."""
    exp = short(case, seed)
    if seed == 2:
        return dataclasses.replace(exp, controller_parameters={"foadrc_memory": -3})
    return exp


def test_pool_and_dask_give_the_same_records_in_job_order(fmu_pair: tuple[Path, Path]) -> None:
    pool = run_jobs(CASES, SEEDS, short, final_heading, *fmu_pair, progress=False, backend=ProcessPool(2))
    dask = run_jobs(CASES, SEEDS, short, final_heading, *fmu_pair, progress=False, backend=DaskCluster(2))
    assert [r[:3] for r in pool] == [(c.scenario, c.strategy, s) for c in CASES for s in SEEDS]
    assert pool == dask  # the same runs on the same machine: the same bits
    assert all(r[4] == 501 for r in pool)


@pytest.mark.parametrize("backend", [ProcessPool(2), DaskCluster(2)], ids=["pool", "dask"])
def test_a_failing_run_is_contained_and_explained(fmu_pair: tuple[Path, Path], backend) -> None:
    jobs = [Job(refused, final_heading, case, seed) for case in CASES for seed in SEEDS]
    seen: list[int] = []
    result = run_campaign(
        jobs, *fmu_pair, backend, contain_failures=True, progress=False, on_outcome=lambda i, _: seen.append(i)
    )
    assert sorted(seen) == list(range(len(jobs)))
    failed = [o for o in result.outcomes if o.failed]
    assert len(failed) == len(CASES) and len(result.failures) == len(CASES)
    for job, outcome in zip(jobs, result.outcomes):
        if job.seed == 2:
            failure = outcome.value
            assert isinstance(failure, RunFailure) and failure.case == job.case and failure.seed == 2
            assert "CoSimulationError" in failure.error and "foadrc_memory" in failure.error, failure.error
        else:
            assert outcome.value[2] == 1 and math.isfinite(outcome.value[3])
    assert result.worker_cpu_s > 0 and result.wall_s > 0 and result.loads >= 1


def test_a_failing_run_is_raised_without_containment(fmu_pair: tuple[Path, Path]) -> None:
    with pytest.raises(CoSimulationError, match="foadrc_memory"):
        run_jobs(CASES, SEEDS, refused, final_heading, *fmu_pair, progress=False, backend=ProcessPool(1))


def test_builders_and_keepers_are_picklable_partials(fmu_pair: tuple[Path, Path]) -> None:
    build = functools.partial(short)
    records = run_jobs(
        [Case("ss1", "ADRC")], [3], build, final_heading, *fmu_pair, progress=False, backend=ProcessPool(1)
    )
    assert records[0][:3] == ("ss1", "ADRC", 3)


def test_a_crash_on_a_remote_dask_worker_says_why_time_and_log_are_missing(tmp_path: Path) -> None:
    job = Job(short, final_heading, CASES[0], 1)
    status_dir = StatusDirectory(tmp_path)
    failure = task_failure(job, RuntimeError("worker died"), True, status_dir, "0:7", visible=False)
    assert failure.case == CASES[0] and failure.seed == 1 and failure.time is None
    assert "WorkerCrash" in failure.error and "unavailable: the worker is remote" in failure.error, failure.error
    # A worker that sees the directory noted the run: its time and log lines are read back.
    status.attach(str(tmp_path))
    try:
        page = status.begin("0:7")
        assert page is not None
        page.value = 1.25
        (tmp_path / f"{os.getpid()}.log").write_text("[fmi2Error] plant: the last line\n")
    finally:
        status.attach(None)
    failure = task_failure(job, RuntimeError("worker died"), True, status_dir, "0:7", visible=False)
    assert failure.time == 1.25 and failure.error.endswith("log: [fmi2Error] plant: the last line"), failure.error


def test_the_package_sent_to_remote_workers_holds_every_module() -> None:
    import io
    import zipfile

    names = set(zipfile.ZipFile(io.BytesIO(package_zip())).namelist())
    for module in (
        "auvsim/__init__.py",
        "auvsim/runners/worker.py",
        "auvsim/montecarlo/run_metrics.py",
        "auvsim/campaign.py",
        "auvsim/strategies.py",
    ):
        assert module in names


def test_strategy_codes_are_the_controllers(controller_fmu: Path) -> None:
    assert strategies.declared_codes(controller_fmu) == strategies.CODES
    strategies.check_declared(controller_fmu)
    assert [strategies.name_of(c) for c in range(4)] == list(strategies.ALL)
    with pytest.raises(ValueError, match="no strategy has code 7"):
        strategies.name_of(7)
