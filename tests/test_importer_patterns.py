"""Real importer call patterns on both FMUs, with FMPy.

Each pattern is one test:

* inputs set before ``fmi2SetupExperiment`` (FMPy's ``simulate_fmu`` applies
  start values in the Instantiated state; OMSimulator and libcosim set inputs
  early too);
* no stop time (``stopTimeDefined = false``: run past the default experiment);
* variable communication steps (``canHandleVariableCommunicationStepSize``);
* ``fmpy simulate`` from the command line with an input CSV;
* ``fmi2Reset`` between runs in a loop (FMPy's parameter-sweep pattern:
  ``examples/parameter_variation.py`` resets without terminating and
  accumulates ``time += h``; ``examples/efficient_loops.py`` reuses one
  instance with ``simulate_fmu(..., fmu_instance=...)``);
* two instances of the same FMU in one process (one shared library), stepped
  interleaved and from two threads.
"""

from __future__ import annotations

import math
import shutil
import subprocess
import sys
import threading
from collections.abc import Iterator, Mapping
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, instantiate_fmu, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.model_description import ModelDescription

from auvsim.interop import cross_check as xc
from auvsim.paths import repo_root

CROSS_CHECK = repo_root() / "interop" / "cross_check"
PLANT, CONTROLLER = "AuvHeadingPlant", "AuvHeadingController"
QUIET = {"wave_model": 0, "current_model": 0, "heading_noise_std": 0.0}  # plant without disturbances


class Unpacked:
    """One extracted FMU: its model description and value references by name."""

    def __init__(self, fmu: Path) -> None:
        self.fmu = fmu
        self.md: ModelDescription = read_model_description(str(fmu))
        self.dir = Path(extract(str(fmu)))
        self.vars = {v.name: v for v in self.md.modelVariables}

    def instance(self, name: str) -> FMU2Slave:
        slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=str(self.dir),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        slave.instantiate()
        return slave

    def set(self, slave: FMU2Slave, values: Mapping[str, float | int]) -> None:
        for name, value in values.items():
            var = self.vars[name]
            if var.type == "Real":
                slave.setReal([var.valueReference], [float(value)])
            else:
                slave.setInteger([var.valueReference], [int(value)])

    def get(self, slave: FMU2Slave, names: list[str]) -> list[float]:
        out = []
        for name in names:
            var = self.vars[name]
            vr = [var.valueReference]
            out.append(slave.getReal(vr)[0] if var.type == "Real" else float(slave.getInteger(vr)[0]))
        return out


@pytest.fixture(scope="module")
def unpacked(plant_fmu: Path, controller_fmu: Path) -> Iterator[dict[str, Unpacked]]:
    fmus = {PLANT: Unpacked(plant_fmu), CONTROLLER: Unpacked(controller_fmu)}
    yield fmus
    for u in fmus.values():
        shutil.rmtree(u.dir, ignore_errors=True)


# What each FMU gets and what we look at.
INPUTS = {
    PLANT: {"rudder_command": math.radians(10.0), "sea_state": 3},
    CONTROLLER: {"heading_reference": math.radians(20.0), "heading_measured": math.radians(12.0), "sea_state": 3},
}
OUTPUTS = {
    PLANT: ["heading", "heading_measured", "yaw_rate", "rudder_angle", "wave_yaw_moment"],
    CONTROLLER: ["rudder_command", "heading_error", "disturbance_estimate", "cost_pid", "active_strategy"],
}


def run(
    u: Unpacked,
    slave: FMU2Slave,
    steps: list[float],
    *,
    parameters: Mapping | None = None,
    inputs_early: bool = False,
    stop_time: float | None = None,
    model: str = PLANT,
) -> np.ndarray:
    """Standard sequence; returns the outputs after each step (rows).

    Inputs are set in Initialization Mode (where the standard and FMPy's
    ``simulate_fmu`` put them), or with ``inputs_early`` in the Instantiated
    state before ``fmi2SetupExperiment``.
    """
    if inputs_early:
        u.set(slave, INPUTS[model])
    u.set(slave, parameters or {})
    slave.setupExperiment(startTime=0.0, stopTime=stop_time)
    slave.enterInitializationMode()
    if not inputs_early:
        u.set(slave, INPUTS[model])
    slave.exitInitializationMode()
    rows, t = [], 0.0
    for k, h in enumerate(steps):
        slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t = float(np.sum(steps[: k + 1]))
        rows.append(u.get(slave, OUTPUTS[model]))
    slave.terminate()
    return np.array(rows)


# ------------------------------------------------------- inputs before setup


@pytest.mark.parametrize("model", [PLANT, CONTROLLER])
def test_inputs_set_before_setup_experiment(unpacked: dict[str, Unpacked], model: str) -> None:
    u = unpacked[model]
    steps = [0.01] * 300
    slave = u.instance("early")
    try:
        early = run(u, slave, steps, inputs_early=True, model=model)
        slave.reset()
        late = run(u, slave, steps, inputs_early=False, model=model)
    finally:
        slave.freeInstance()
    assert np.array_equal(early, late), "inputs set before setupExperiment must act like inputs set in init mode"
    if model == PLANT:
        assert early[-1, 3] == pytest.approx(math.radians(10.0), abs=1e-9)  # rudder_angle reached the command
        assert early[-1, 2] > 0.0  # starboard turn
        assert np.any(early[:, 4] != 0.0)  # sea state 3 waves
    else:
        assert early[0, 1] == pytest.approx(math.radians(8.0), abs=1e-12)  # heading_error
        assert early[-1, 0] > 0.0  # rudder to starboard


# ------------------------------------------------------------- no stop time


@pytest.mark.parametrize("model", [PLANT, CONTROLLER])
def test_no_stop_time_runs_past_the_default_experiment(unpacked: dict[str, Unpacked], model: str) -> None:
    u = unpacked[model]
    assert float(u.md.defaultExperiment.stopTime) == pytest.approx(36.0)
    slave = u.instance("open-ended")
    try:
        rows = run(u, slave, [0.5] * 200, stop_time=None, model=model, parameters=QUIET if model == PLANT else {})
        assert np.all(np.isfinite(rows))
        slave.reset()
        u.set(slave, {**INPUTS[model], **(QUIET if model == PLANT else {})})
        slave.setupExperiment(startTime=0.0, stopTime=1.0)  # a defined stop time is enforced
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=1.0)
        with pytest.raises(FMICallException):
            slave.doStep(currentCommunicationPoint=1.0, communicationStepSize=0.5)
        slave.terminate()
    finally:
        slave.freeInstance()
    result = simulate_fmu(
        str(u.fmu),
        stop_time=50.0,
        output_interval=0.1,
        set_stop_time=False,
        start_values=QUIET if model == PLANT else {},
    )
    assert result["time"][-1] == pytest.approx(50.0)


# ------------------------------------------------- variable communication steps


def _variable_steps(seed: int, quantum: float | None) -> list[float]:
    """Random steps, every whole second hit exactly; multiples of ``quantum`` if given."""
    rng = np.random.default_rng(seed)
    steps: list[float] = []
    for _ in range(20):
        if quantum is None:
            cuts = np.sort(rng.uniform(0.0, 1.0, rng.integers(2, 40)))
            edges = np.concatenate([[0.0], cuts, [1.0]])
        else:
            n = int(round(1.0 / quantum))
            cuts = np.sort(rng.choice(np.arange(1, n), size=rng.integers(2, 30), replace=False))
            edges = np.concatenate([[0], cuts, [n]]) * quantum
        steps.extend(float(h) for h in np.diff(edges) if h > 0)
    return steps


def _at_whole_seconds(rows: np.ndarray, steps: list[float]) -> np.ndarray:
    t = np.cumsum(steps)
    return rows[np.isclose(t, np.round(t), atol=1e-9) & (np.round(t) >= 1)]


def test_variable_communication_steps_plant(unpacked: dict[str, Unpacked]) -> None:
    """With waves (sea state 3) and current on: the disturbance has its own grid, so
    the true heading at whole seconds does not depend on the step sequence."""
    u = unpacked[PLANT]
    assert u.md.coSimulation.canHandleVariableCommunicationStepSize
    variable = _variable_steps(1, None)
    assert min(variable) < 0.005 and max(variable) > 0.1
    params = {"heading_noise_std": 0.0, "seed": 5}
    slave = u.instance("steps")
    try:
        fixed = _at_whole_seconds(run(u, slave, [0.01] * 2000, parameters=params), [0.01] * 2000)
        slave.reset()
        varied = _at_whole_seconds(run(u, slave, variable, parameters=params), variable)
    finally:
        slave.freeInstance()
    assert fixed.shape == varied.shape == (20, 5)
    # Measured: 1.4e-9 rad heading, 3.5e-7 N m wave moment (of ~10 N m) for 444 steps of 0.16 ms to 0.48 s.
    assert np.allclose(varied[:, :4], fixed[:, :4], atol=1e-8, rtol=0.0), np.abs(varied - fixed).max(axis=0)
    assert np.allclose(varied[:, 4], fixed[:, 4], atol=1e-5, rtol=0.0)  # the wave moment itself


def test_variable_communication_steps_controller(unpacked: dict[str, Unpacked]) -> None:
    """Any multiple of the 0.01 s sample period is accepted and gives the same samples;
    a step that is not one is refused with fmi2Error and changes nothing."""
    u = unpacked[CONTROLLER]
    variable = _variable_steps(2, 0.01)
    slave = u.instance("steps")
    try:
        fixed = _at_whole_seconds(run(u, slave, [0.01] * 2000, model=CONTROLLER), [0.01] * 2000)
        slave.reset()
        varied = _at_whole_seconds(run(u, slave, variable, model=CONTROLLER), variable)
        slave.reset()
        u.set(slave, INPUTS[CONTROLLER])
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        slave.doStep(0.0, 0.5)
        before = u.get(slave, OUTPUTS[CONTROLLER])
        with pytest.raises(FMICallException):
            slave.doStep(0.5, 0.015)
        assert u.get(slave, OUTPUTS[CONTROLLER]) == before
        slave.doStep(0.5, 0.5)  # time did not move: the next step starts at 0.5
        after = u.get(slave, OUTPUTS[CONTROLLER])
        slave.terminate()
    finally:
        slave.freeInstance()
    assert np.array_equal(varied, fixed)
    assert np.array_equal(np.array(after), fixed[0])


# ------------------------------------------------ fmpy simulate on the command line


def _fmpy_cli() -> list[str]:
    exe = Path(sys.executable).parent / "fmpy"
    return [str(exe)] if exe.is_file() else [sys.executable, "-m", "fmpy"]


@pytest.mark.parametrize("model", [PLANT, CONTROLLER])
def test_fmpy_simulate_command_line_with_input_csv(unpacked: dict[str, Unpacked], model: str, tmp_path: Path) -> None:
    """The cross-check input CSV through ``fmpy simulate --input-file``; the output
    CSV equals the committed reference (same numbers as in-process FMPy)."""
    folder = CROSS_CHECK / model
    opts = xc.read_ref_opt(folder / f"{model}_ref.opt")
    reference = xc.read_csv(folder / f"{model}_ref.csv")
    out = tmp_path / f"{model}_out.csv"
    cmd = _fmpy_cli() + [
        "simulate",
        str(unpacked[model].fmu),
        "--input-file",
        str(folder / f"{model}_in.csv"),
        "--start-time",
        repr(opts["StartTime"]),
        "--stop-time",
        repr(opts["StopTime"]),
        "--output-interval",
        repr(opts["StepSize"]),
        "--output-file",
        str(out),
        "--output-variables",
        *reference.dtype.names[1:],
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    result = xc.read_csv(out)
    assert result["time"][-1] == pytest.approx(opts["StopTime"])
    checks = xc.validate_result(result, reference)
    assert all(c.passed for c in checks), checks
    assert max(c.max_deviation for c in checks) == 0.0, [(c.name, c.max_deviation) for c in checks]


# ------------------------------------------------- fmi2Reset in a parameter sweep


SWEEPS = {
    PLANT: ("seed", [1, 2, 1, 3, 1], {"sea_state": 3}),
    CONTROLLER: ("pid_kp", [0.3, 0.6, 0.3, 0.9, 0.3], {"strategy": 1}),
}


@pytest.mark.parametrize("model", [PLANT, CONTROLLER])
def test_reset_between_runs_fmpy_parameter_variation_pattern(unpacked: dict[str, Unpacked], model: str) -> None:
    """``fmu.reset()`` first thing in every iteration (also right after instantiate), no
    terminate between runs, parameters after setupExperiment, ``time += h``."""
    u = unpacked[model]
    name, values, extra = SWEEPS[model]
    h, stop = 0.01, 3.0
    slave = u.instance("sweep")
    runs = []
    try:
        for value in values:
            slave.reset()
            slave.setupExperiment()
            u.set(slave, {name: value, **(extra if model == CONTROLLER else {})})
            slave.enterInitializationMode()
            u.set(slave, {**INPUTS[model], **(extra if model == PLANT else {})})
            slave.exitInitializationMode()
            time, rows = 0.0, []
            while time < stop - 1e-9:
                slave.doStep(currentCommunicationPoint=time, communicationStepSize=h)
                time += h
                rows.append(u.get(slave, OUTPUTS[model]))
            runs.append(np.array(rows))
        slave.terminate()
    finally:
        slave.fmi2FreeInstance(slave.component)
        slave.freeLibrary()
    first = runs[0]
    for value, result in zip(values, runs):
        if value == values[0]:
            assert np.array_equal(result, first), f"{name} = {value} after a reset differs from the first run"
        else:
            assert not np.array_equal(result, first), f"{name} = {value} had no effect"


@pytest.mark.parametrize("model", [PLANT, CONTROLLER])
def test_reset_between_runs_fmpy_efficient_loop_pattern(unpacked: dict[str, Unpacked], model: str) -> None:
    """One instance reused by ``simulate_fmu(..., fmu_instance=...)`` with ``reset()`` between
    runs (after simulate_fmu's terminate)."""
    u = unpacked[model]
    name, values, extra = SWEEPS[model]
    fmu = instantiate_fmu(str(u.dir), u.md, "CoSimulation")
    start = extra if model == CONTROLLER else {}
    signals = np.array(
        [(0.0, *INPUTS[model].values()), (3.0, *INPUTS[model].values())],
        dtype=[("time", np.float64)]
        + [(n, np.float64 if u.vars[n].type == "Real" else np.int32) for n in INPUTS[model]],
    )
    results = []
    try:
        for value in values:
            fmu.reset()
            result = simulate_fmu(
                str(u.dir),
                stop_time=3.0,
                output_interval=0.01,
                input=signals,
                start_values={**start, name: value},
                model_description=u.md,
                fmu_instance=fmu,
                output=OUTPUTS[model],
            )
            results.append(np.array([result[n] for n in OUTPUTS[model]], dtype=np.float64))
    finally:
        fmu.freeInstance()
    for value, result in zip(values, results):
        assert np.array_equal(result, results[0]) == (value == values[0]), f"{name} = {value}"


# ------------------------------------------------ two instances in one process


@pytest.mark.parametrize("model", [PLANT, CONTROLLER])
def test_two_instances_of_one_fmu_in_one_process(unpacked: dict[str, Unpacked], model: str) -> None:
    """Different parameters per instance; interleaved steps and two threads give each
    instance exactly its solo result (no shared mutable state in the library)."""
    u = unpacked[model]
    name, values, _ = SWEEPS[model]
    params = [{name: values[0]}, {name: values[1]}]
    if model == PLANT:
        params = [{**p, "initial_heading": h} for p, h in zip(params, (0.3, 5.9))]
    steps = [0.01] * 500

    def solo(p: Mapping) -> np.ndarray:
        slave = u.instance("solo")
        try:
            return run(u, slave, steps, parameters=p, model=model)
        finally:
            slave.freeInstance()

    expected = [solo(p) for p in params]
    assert not np.array_equal(expected[0], expected[1])

    # Interleaved: A and B alternate every step.
    a, b = u.instance("A"), u.instance("B")
    try:
        for slave, p in ((a, params[0]), (b, params[1])):
            u.set(slave, p)
            slave.setupExperiment(startTime=0.0)
            slave.enterInitializationMode()
            u.set(slave, INPUTS[model])
            slave.exitInitializationMode()
        rows: list[list[list[float]]] = [[], []]
        for k, hk in enumerate(steps):
            for i, slave in enumerate((a, b)):
                slave.doStep(k * 0.01, hk)
                rows[i].append(u.get(slave, OUTPUTS[model]))
        for i in range(2):
            assert np.array_equal(np.array(rows[i]), expected[i]), f"interleaved instance {i}"
    finally:
        a.freeInstance()
        b.freeInstance()

    # Two threads, each stepping its own instance (ctypes releases the GIL in the calls).
    # The instances are loaded here: FMPy's loader changes the process-wide working
    # directory around dlopen, which is not safe from two threads at once.
    slaves = [u.instance(f"thread{i}") for i in range(2)]
    got: list[np.ndarray | BaseException | None] = [None, None]

    def worker(i: int) -> None:
        try:
            got[i] = run(u, slaves[i], steps, parameters=params[i], model=model)
        except BaseException as exc:  # reported below
            got[i] = exc

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join(timeout=60)
    for slave in slaves:
        slave.freeInstance()
    for i in range(2):
        assert isinstance(got[i], np.ndarray), got[i]
        assert np.array_equal(got[i], expected[i]), f"threaded instance {i}"
