"""The compiled engine (``cosim-engine``, :class:`auvsim.engine.EngineLoop`)
against the Python master it mirrors (:class:`auvsim.cosim.ClosedLoop`).

Both make the same FMI calls with the same values, so every recorded column
of every scenario of the paper campaign and of the manoeuvre matrix must be
bit-identical. Failures (an FMI error mid-run, NaN, a refused parameter, a
crashed process) must be reported with the run's case, seed and time, and the
campaign must go on. The engine is built by ``scripts/setup.sh``; without it
these tests FAIL with the build command.
"""

from __future__ import annotations

import json
import math
import re
import shutil
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fmpy import extract, read_model_description

from auvsim import campaign, engine, manoeuvres
from auvsim.connection_map import (
    ConnectionMapError,
    connection_map_from_dict,
    default_connection_map,
    load_connection_map,
)
from auvsim.cosim import ClosedLoop, CoSimResult, CoSimulationError, Experiment
from auvsim.engine import EngineLoop, EngineUnavailable, engine_library, open_engine
from auvsim.paths import ENGINE_BUILD_COMMAND, repo_root
from auvsim.runners import CampaignResult, DaskCluster, Job, ProcessPool, RunFailure, run_campaign

PLANT_SWAP = repo_root() / "interop" / "plant_swap"
#: Every connection map file the project ships.
# (glob, not iterdir: a Dask worker that unpickles this module's functions
# imports it where the repository's files may not be.)
MAP_FILES = sorted([*PLANT_SWAP.glob("*.map.json"), *PLANT_SWAP.glob("*.map.toml")])


@pytest.fixture(scope="session", autouse=True)
def engine_built() -> None:
    """The built engine; fail (never skip) without it."""
    try:
        engine_library()
    except EngineUnavailable as exc:
        pytest.fail(f"{exc}\nBuild it from the repository root:\n    {ENGINE_BUILD_COMMAND}", pytrace=False)


def assert_bit_identical(python: CoSimResult, engine: CoSimResult, what: str) -> None:
    assert python.names == engine.names, what
    assert np.array_equal(python.time, engine.time), what
    for name in python.names:
        a, b = python[name], engine[name]
        assert a.dtype == b.dtype, f"{what}: {name}"
        assert np.array_equal(a, b), f"{what}: {name} differs between the Python master and the engine"


def compare(fmu_pair: tuple[Path, Path], experiments: list[tuple[str, Experiment]], **kwargs: object) -> None:
    """Run every experiment back to back (fmi2Reset between runs) on both masters."""
    with ClosedLoop(*fmu_pair, **kwargs) as python, EngineLoop(*fmu_pair, **kwargs) as engine:
        for what, experiment in experiments:
            assert_bit_identical(python.run(experiment), engine.run(experiment), what)


def test_every_paper_campaign_scenario_is_bit_identical(fmu_pair: tuple[Path, Path]) -> None:
    cases = campaign.step_cases() + campaign.fused_cases() + campaign.switching_variant_cases()
    compare(fmu_pair, [(str(case), campaign.experiment(case, 7)) for case in cases])


def test_every_manoeuvre_matrix_case_is_bit_identical(fmu_pair: tuple[Path, Path]) -> None:
    cases = manoeuvres.matrix_cases()
    compare(fmu_pair, [(str(case), manoeuvres.experiment(case, 3)) for case in cases])


def test_a_converting_connection_map_is_bit_identical(fmu_pair: tuple[Path, Path], tmp_path: Path) -> None:
    """A map whose rudder and heading go through the conversion arithmetic
    (the identity plant with a scaled, offset rudder and an unwrapped heading)."""
    cmap = load_connection_map(PLANT_SWAP / "AuvHeadingPlant.map.json").to_dict()
    cmap["inputs"]["rudder_command"] = {"variable": "rudder_command", "scale": 1.0, "offset": 0.0}
    cmap["outputs"]["heading_measured"] = {"variable": "heading_measured", "convention": "unwrapped"}
    path = tmp_path / "converting.map.json"
    path.write_text(json.dumps(cmap))
    case = campaign.fused_cases()[0]
    compare(fmu_pair, [("converting map", campaign.experiment(case, 2))], connection_map=path)


def test_a_record_interval_thins_both_masters_alike(fmu_pair: tuple[Path, Path]) -> None:
    """Every 0.1 s of a fused run: the same rows on both masters, and the
    rows of the full-rate run (the FMUs exchange at every step either way)."""
    full = campaign.experiment(campaign.fused_cases()[-1], 4)
    thinned = replace(full, record_interval=0.1)
    with ClosedLoop(*fmu_pair) as python, EngineLoop(*fmu_pair) as engine:
        every = engine.run(full)
        python_rows, engine_rows = python.run(thinned), engine.run(thinned)
    assert_bit_identical(python_rows, engine_rows, "record_interval 0.1 s")
    assert len(engine_rows.time) == full.n_steps() // 10 + 1
    assert engine_rows.time[-1] == every.time[-1]
    for name in every.names:
        assert np.array_equal(engine_rows[name], every[name][::10]), name


@pytest.mark.parametrize("interval", [0.015, 0.0, 0.35])
def test_a_record_interval_that_does_not_fit_is_refused_by_name(interval: float) -> None:
    experiment = replace(campaign.experiment(campaign.fused_cases()[0], 1), record_interval=interval)
    with pytest.raises(ValueError, match="record_interval"):
        experiment.record_stride()


# ------------------------------------------------------------ connection maps


def toml_text(document: dict[str, Any]) -> str:
    """A map document as TOML (null as false, as TOML has none)."""

    def value(v: object) -> str:
        if v is None or isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(v)
        if isinstance(v, str):
            return json.dumps(v)
        assert isinstance(v, dict), v
        return "{ " + ", ".join(f"{json.dumps(k)} = {value(x)}" for k, x in v.items()) + " }"

    lines = [f"{key} = {value(v)}" for key, v in document.items() if not isinstance(v, dict)]
    for key, section in document.items():
        if isinstance(section, dict):
            lines += [f"[{key}]", *(f"{json.dumps(k)} = {value(v)}" for k, v in section.items())]
    return "\n".join(lines) + "\n"


def engine_reads_the_file(monkeypatch: pytest.MonkeyPatch, path: Path) -> None:
    """Make every EngineLoop give the engine the map file's path instead of the document."""
    real = engine.open_engine

    def from_file(config: dict[str, object]) -> int:
        return real({**config, "connection_map": str(path), "connection_map_source": None})

    monkeypatch.setattr(engine, "open_engine", from_file)


@pytest.mark.parametrize("path", [*MAP_FILES, None], ids=lambda p: p.name if p else "default")
def test_every_map_to_dict_round_trips(path: Path | None) -> None:
    """EngineLoop sends the engine ``to_dict()``: it must read back as the same map."""
    for cmap in [load_connection_map(path) if path else default_connection_map()]:
        again = connection_map_from_dict(cmap.to_dict())
        assert replace(again, source=None) == replace(cmap, source=None)
        assert again.to_dict() == cmap.to_dict()


@pytest.mark.parametrize("form", ["document", "json file", "toml file"])
@pytest.mark.parametrize("path", MAP_FILES, ids=lambda p: p.name)
def test_every_plant_swap_map_runs_bit_identical_in_the_engine(
    path: Path, form: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, request: pytest.FixtureRequest
) -> None:
    """Every shipped map, given to the engine as a document (what EngineLoop
    sends) or as a JSON or TOML file the engine reads itself. A map for a
    plant the engine cannot load (the pythonfmu Nomoto plant) is read by the
    engine, which then refuses the plant for the Python master."""
    cmap = load_connection_map(path)
    if form == "toml file":
        path = tmp_path / (path.name.removesuffix(".json") + ".toml")
        path.write_text(toml_text(cmap.to_dict()))
        assert load_connection_map(path).to_dict() == cmap.to_dict()
    if form != "document":
        engine_reads_the_file(monkeypatch, path)
    plant = {"NomotoHeadingPlant": "nomoto_fmu"}.get(cmap.model_identifier or "", "plant_fmu")
    pair = (request.getfixturevalue(plant), request.getfixturevalue("controller_fmu"))
    if plant == "nomoto_fmu":
        with pytest.raises(CoSimulationError, match="Python master"):
            EngineLoop(*pair, connection_map=path)
        return
    cases = [campaign.fused_cases()[0], campaign.step_cases()[0]]
    compare(pair, [(f"{path.name} {case}", campaign.experiment(case, 4)) for case in cases], connection_map=path)


def converting_map() -> dict[str, Any]:
    """Our plant through a map that converts on every path the engine has:
    the rudder and the measured heading (scaled, offset, unwrapped), the
    plant parameters (renamed to themselves with a conversion, dropped),
    fixed parameters, an extra output role."""
    cmap = default_connection_map().to_dict()
    cmap["inputs"]["rudder_command"] = {"variable": "rudder_command", "scale": 1.0, "offset": 0.0}
    cmap["outputs"]["heading_measured"] = {"variable": "heading_measured", "scale": 1.0, "convention": "unwrapped"}
    cmap["outputs"]["yaw_rate"] = {"variable": "yaw_rate", "unit": "rad/s"}
    cmap["parameters"] = {
        "initial_heading": {"variable": "initial_heading", "unit": "rad", "scale": 1.0, "offset": 0.125},
        "wave_gain": {"variable": "wave_gain", "scale": 0.75},
        "seed": "seed",
        "heading_bias": None,
    }
    cmap["fixed_parameters"] = {"rudder_time_constant": 0.2, "wave_components": 24}
    return cmap


def test_a_map_converting_parameters_is_bit_identical(fmu_pair: tuple[Path, Path], tmp_path: Path) -> None:
    path = tmp_path / "parameters.map.json"
    path.write_text(json.dumps(converting_map()))
    cases = [campaign.fused_cases()[0], campaign.step_cases()[0]]  # plant parameters, and if declared
    experiments = [(str(case), campaign.experiment(case, 5)) for case in cases]
    compare(fmu_pair, experiments, connection_map=path)
    # A value the map cannot convert: refused by both masters.
    bad = Experiment(stop_time=1.0, reference=0.1, plant_parameters={"initial_heading": True})
    for master in (ClosedLoop, EngineLoop):
        with master(*fmu_pair, connection_map=path) as loop:
            with pytest.raises(ValueError, match="parameter initial_heading: cannot convert True"):
                loop.run(bad)


def extracted(fmu: Path, tmp_path: Path) -> str:
    return str(Path(extract(str(fmu), unzipdir=str(tmp_path / fmu.stem))).resolve())


def malformed(edit: str) -> dict[str, Any]:
    """The identity map with one mistake."""
    cmap = default_connection_map().to_dict()
    if edit == "unknown unit":
        cmap["inputs"]["rudder_command"]["unit"] = "furlong"
    elif edit == "missing rudder_command":
        del cmap["inputs"]["rudder_command"]
    elif edit == "wrong variable":
        cmap["outputs"]["heading_measured"]["variable"] = "compass"
    elif edit == "wrong unit":
        cmap["outputs"]["yaw_rate"] = {"variable": "yaw_rate", "unit": "deg/s"}
    elif edit == "unknown key":
        cmap["colour"] = "red"
    elif edit == "bad convention":
        cmap["outputs"]["heading"]["convention"] = "clockwise"
    elif edit == "output as a fixed parameter":
        cmap["fixed_parameters"] = {"heading": 1.0}
    return cmap


MALFORMED = {
    "unknown unit": "rudder_command: unknown unit 'furlong'",
    "missing rudder_command": "input 'rudder_command' is required",
    "wrong variable": "output heading_measured: the FMU has no variable 'compass'",
    "wrong unit": "output yaw_rate: the map says 'deg/s', the FMU declares yaw_rate in 'rad/s'",
    "unknown key": "unknown keys ['colour']",
    "bad convention": "unknown heading convention 'clockwise'",
    "output as a fixed parameter": "fixed parameter heading has causality output",
}


@pytest.mark.parametrize("edit", list(MALFORMED))
def test_the_engine_refuses_a_malformed_map_naming_the_problem(
    edit: str, fmu_pair: tuple[Path, Path], tmp_path: Path
) -> None:
    """The engine's own reading and check of a map, bypassing Python's: the
    configuration is built by hand. Python refuses the same map for the same
    reason."""
    plant, controller = fmu_pair
    document = malformed(edit)
    message = re.escape(MALFORMED[edit])
    variables = {v.name: v for v in read_model_description(str(plant)).modelVariables}
    with pytest.raises(ConnectionMapError, match=message):
        connection_map_from_dict(document).check(variables, "AuvHeadingPlant")
    config = {
        "plant": {"directory": extracted(plant, tmp_path), "instance_name": "plant"},
        "controller": {"directory": extracted(controller, tmp_path), "instance_name": "controller"},
        "connection_map": document,
    }
    for form in ("document", "file"):
        if form == "file":
            path = tmp_path / "malformed.map.json"
            path.write_text(json.dumps(document))
            config["connection_map"] = str(path)
        with pytest.raises(ConnectionMapError, match=message) as error:
            engine_library().cosim_engine_close(open_engine(config))
        assert str(error.value).startswith("the engine refused the connection map: connection map")
        if form == "file":
            assert str(path) in str(error.value)  # a file names itself


def test_an_engine_loop_reports_a_map_that_does_not_fit_with_its_file(
    fmu_pair: tuple[Path, Path], tmp_path: Path
) -> None:
    path = tmp_path / "compass.map.json"
    path.write_text(json.dumps(malformed("wrong variable")))
    with pytest.raises(ConnectionMapError, match=re.escape(f"({path}):\n  output heading_measured: the FMU has no")):
        EngineLoop(*fmu_pair, connection_map=path)


def test_the_engine_measures_the_fmus_time_and_counts_calls(fmu_pair: tuple[Path, Path]) -> None:
    experiment = campaign.experiment(campaign.fused_cases()[0], 1)
    with EngineLoop(*fmu_pair) as engine:
        engine.run(experiment)
        assert math.isnan(engine.last_fmu_seconds)
        engine.measure = True
        engine.run(experiment)
        n = experiment.n_steps()
        assert engine.last_calls > 7 * n  # two steps and at least five exchanges a step
        assert 0 < engine.last_fmu_seconds < 10


def fault_experiment(fault: int, at: float, seed: int) -> Experiment:
    return Experiment(
        stop_time=5.0,
        reference=0.3,
        sea_state=((0.0, 1),),
        plant_parameters={"fault": fault, "fault_time": at},
        controller_parameters={"strategy": 1},
    )


def test_an_fmu_error_and_nan_are_explained_with_time_and_log(faulty_fmu: Path, controller_fmu: Path) -> None:
    with EngineLoop(faulty_fmu, controller_fmu) as engine:
        with pytest.raises(CoSimulationError) as error:
            engine.run(fault_experiment(1, 2.0, 0))
        assert error.value.time == pytest.approx(2.0) and error.value.step == 200
        assert "plant fmi2DoStep" in str(error.value) and "fault 1 at t = 2" in str(error.value)
        with pytest.raises(CoSimulationError, match="measured heading is not finite") as error:
            engine.run(fault_experiment(2, 1.0, 0))
        assert error.value.time == pytest.approx(1.0)
        engine.run(fault_experiment(0, 0.0, 0))  # still usable


@dataclass(frozen=True)
class FaultCase:
    fault: int
    at: float


def build_fault(case: FaultCase, seed: int) -> Experiment:
    return fault_experiment(case.fault, case.at, seed)


def keep_final_heading(case: FaultCase, seed: int, result: CoSimResult) -> float:
    return float(result["plant.heading"][-1])


FAULT_CASES = [FaultCase(0, 0.0), FaultCase(3, 1.5), FaultCase(1, 2.0), FaultCase(0, 0.0), FaultCase(2, 0.5)]


@pytest.mark.parametrize("master", ["engine", "python"])
def test_a_campaign_contains_a_crashed_process_an_error_and_nan(
    faulty_fmu: Path, controller_fmu: Path, master: str
) -> None:
    jobs = [Job(build_fault, keep_final_heading, case, seed) for seed, case in enumerate(FAULT_CASES)]
    result = run_campaign(
        jobs, faulty_fmu, controller_fmu, ProcessPool(2), contain_failures=True, progress=False, master=master
    )
    assert len(result.outcomes) == len(jobs)
    failures = {o.value.case.fault: o.value for o in result.outcomes if o.failed}
    assert sorted(failures) == [1, 2, 3], failures
    crash = failures[3]
    assert isinstance(crash, RunFailure) and crash.seed == 1
    assert "WorkerCrash" in crash.error
    if master == "engine":
        # The engine wrote the time it reached and the FMU's last line before the abort.
        assert crash.time == pytest.approx(1.5, abs=0.011), crash
        assert "aborting the process" in crash.error, crash.error
        assert failures[1].time == pytest.approx(2.0)
    for outcome in result.outcomes:
        if not outcome.failed:
            assert math.isfinite(outcome.value)


def test_a_crash_without_containment_stops_the_campaign(faulty_fmu: Path, controller_fmu: Path) -> None:
    jobs = [Job(build_fault, keep_final_heading, FaultCase(3, 0.5), 0)]
    with pytest.raises(RuntimeError, match="worker process died"):
        run_campaign(jobs, faulty_fmu, controller_fmu, ProcessPool(1), contain_failures=False, progress=False)


def assert_the_crash_is_explained(result: CampaignResult) -> None:
    """Only the run that crashed its worker failed that way, with the time the
    engine reached and the FMU's last line before the abort (as on the pool)."""
    failures = {o.value.case.fault: o.value for o in result.outcomes if o.failed}
    crash = failures[3]
    assert isinstance(crash, RunFailure) and crash.seed == 1
    assert "WorkerCrash" in crash.error
    assert crash.time == pytest.approx(1.5, abs=0.011), crash
    assert "aborting the process" in crash.error, crash.error
    for outcome in result.outcomes:
        if not outcome.failed:
            assert math.isfinite(outcome.value)


def test_dask_contains_a_crashed_worker(faulty_fmu: Path, controller_fmu: Path) -> None:
    jobs = [Job(build_fault, keep_final_heading, case, seed) for seed, case in enumerate(FAULT_CASES)]
    result = run_campaign(
        jobs, faulty_fmu, controller_fmu, DaskCluster(2, batch=1), contain_failures=True, progress=False
    )
    assert len(result.outcomes) == len(jobs)
    failures = {o.value.case.fault: o.value for o in result.outcomes if o.failed}
    # The runs queued on the worker that died are run again, not counted as failures.
    assert sorted(failures) == [1, 2, 3], failures
    assert_the_crash_is_explained(result)
    assert failures[1].time == pytest.approx(2.0)


def test_a_dask_batch_that_crashes_is_run_again_one_run_per_task(faulty_fmu: Path, controller_fmu: Path) -> None:
    jobs = [Job(build_fault, keep_final_heading, case, seed) for seed, case in enumerate(FAULT_CASES[:2])]
    result = run_campaign(
        jobs, faulty_fmu, controller_fmu, DaskCluster(1, batch=2), contain_failures=True, progress=False
    )
    assert [o.failed for o in result.outcomes] == [False, True]
    assert_the_crash_is_explained(result)


def test_an_existing_dask_cluster_on_this_file_system_explains_a_crash(
    tmp_path: Path, faulty_fmu: Path, controller_fmu: Path
) -> None:
    import dask
    from distributed import LocalCluster

    # An existing cluster gets the FMUs as bytes: the faulty plant as a .fmu file.
    # Two workers: the bytes scattered to them outlive the one the crash kills.
    fmu = Path(shutil.make_archive(str(tmp_path / "FaultyPlant"), "zip", faulty_fmu)).rename(
        tmp_path / "FaultyPlant.fmu"
    )
    jobs = [Job(build_fault, keep_final_heading, case, seed) for seed, case in enumerate(FAULT_CASES[:2])]
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
            backend = DaskCluster(scheduler=cluster.scheduler_address, batch=1)
            result = run_campaign(jobs, fmu, controller_fmu, backend, contain_failures=True, progress=False)
    assert [o.failed for o in result.outcomes] == [False, True]
    assert_the_crash_is_explained(result)


def test_a_pythonfmu_plant_is_refused_and_the_python_master_runs_it(nomoto_fmu: Path, controller_fmu: Path) -> None:
    with pytest.raises(CoSimulationError, match="Python master"):
        EngineLoop(nomoto_fmu, controller_fmu, connection_map=PLANT_SWAP / "NomotoHeadingPlant.map.json")
