#!/usr/bin/env python3
"""Run the fused scenario in three importers and compare them with our master.

The fused scenario (paper Fig. 9; ``auvsim.campaign.experiment(Case("fused",
"fusion"), seed=1)``): heading hold at 8 deg from 8 deg, sea state SS1 for
0-12 s, SS3 for 12-24 s, SS4 for 24-36 s, plant ``wave_gain`` 3.91, controller
strategy 0 (fusion), communication step 0.01 s.  Runs:

``master``
    ``auvsim.cosim`` (FMPy's FMI 2.0 wrapper; Gauss-Seidel, one
    initialization exchange).
``fmpy-ssp``
    ``fmpy.ssp.simulate_ssp`` on ``AuvHeadingLoop_SeaStateInput.ssp`` with the
    schedule as the ``sea_state`` input.
``libcosim-ssp``
    ``CosimExecution.from_ssp_file`` on ``AuvHeadingLoop.ssp`` plus the
    scenario ``interop/fused_scenario.json``.
``libcosim-osp``
    ``CosimExecution.from_osp_config_file`` on ``interop/OspSystemStructure.xml``
    plus the same scenario.

Coupling of each tool (what the comparison has to allow for):

* master: at ``t_k`` read the plant, set the controller, read the controller,
  set the plant, step the controller, step the plant.  Before the first step
  one such exchange inside initialization mode.
* libcosim (fixed-step algorithm): steps every slave from ``t_k`` (in
  parallel), then copies each output at ``t_{k+1}`` to the connected inputs:
  Jacobi, each input held over ``[t_k, t_{k+1})`` is the other slave's output
  at ``t_k``, in both directions.  Before the first step an iterative exchange
  in initialization mode.  Scenario events with time ``T`` take effect in the
  step starting at ``T``.  Our master reads the controller's command at
  ``t_k`` *before* stepping the controller, and the controller has no direct
  feedthrough (its law runs in ``fmi2DoStep``), so it exchanges exactly the
  values Jacobi does: the runs are identical (tolerance 1e-12 rad; 0 measured).
* FMPy's SSP master (fmpy 0.3.32, ``fmpy/ssp/simulation.py``): Jacobi as well
  (each component: set inputs, ``doStep``, read outputs; then the connections
  are applied), but (1) no exchange at initialization: every connector starts
  at 0.0, so in the first step ``[0, h)`` the controller sees
  ``heading_measured = 0`` (an 8 deg error for one sample, a saturated rudder
  kick) and both ``sea_state`` inputs are 0; (2) a top-level input evaluated
  at ``t_k`` reaches the components only with the connections after that step,
  i.e. one step late, so we pass ``schedule(t + h)``; (3) the row stamped
  ``t_k`` holds the values after the step, i.e. at ``t_{k+1}``; (4) the SSD's
  ParameterBindings are ignored: the parameter set must be passed, with
  component-prefixed names (:func:`fmpy_parameter_set` reads it from the
  archive).  The start kick makes the heading differ from the master by up to
  ~0.14 deg in the first seconds, decaying with the loop dynamics
  (FMPY_TOLERANCES_DEG).

Usage::

    .venv/bin/auvsim-run-interop    # builds build/ssp/*.ssp, prints the agreement
"""

from __future__ import annotations

import argparse
import xml.etree.ElementTree as ET
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import campaign, paper
from ..angles import ssa
from ..cosim import Experiment, simulate_closed_loop
from ..paths import controller_fmu_path, fmu_dir, plant_fmu_path, repo_root
from ..profiles import sea_state_series
from . import system_files

#: Communication step of every run (s) and in libcosim's integer nanoseconds.
STEP_SIZE: float = 0.01
STEP_NS: int = 10_000_000

#: Libcosim runs identical to the master (see the module docstring).
LIBCOSIM_TOLERANCE_RAD: float = 1e-12

#: FMPy's SSP master: largest |heading difference| to the master (deg) over
#: the windows ``t >= start``: the zero-input first step kicks the loop, the
#: kick decays with the closed-loop dynamics (the measured differences are in
#: interop/README.md). The 12 s window holds more of it since the controller
#: sees the kick as an 8 deg manoeuvre (its inactive laws follow the vehicle
#: until it holds), so ADRC takes over at 12 s from another state.
FMPY_TOLERANCES_DEG: dict[float, float] = {0.0: 0.3, 12.0: 0.1, 30.0: 0.01}

#: Switch times may differ by at most this much (s) where the trajectory is
#: the master's bit for bit (libcosim): not at all.
SWITCH_TIME_TOLERANCE: float = 0.5 * STEP_SIZE
#: ... and where it is not (FMPy's SSP master: zero-initialized connectors in
#: the first step): a due switch waits until the new law's command agrees with
#: the rudder sent, for at most the controller's transfer_time (1 s), so a
#: heading a few thousandths of a degree apart can move the switch within it.
FMPY_SWITCH_TIME_TOLERANCE: float = 1.0

PLANT = system_files.PLANT
CONTROLLER = system_files.CONTROLLER

#: The variables every trace records, as (component, variable).
RECORDED: tuple[tuple[str, str], ...] = (
    (PLANT, "heading"),
    (PLANT, "heading_measured"),
    (PLANT, "sea_state"),
    (CONTROLLER, "rudder_command"),
    (CONTROLLER, "active_strategy"),
    (CONTROLLER, "switch_count"),
    (CONTROLLER, "sea_state"),
)


@dataclass
class Trace:
    """Samples of one run at the communication points ``k h``.

    ``steps`` are the integer indices ``k``; ``values["plant.heading"]`` etc.
    Outputs are the values at ``t_k`` in every trace.  Inputs (``sea_state``):
    the master and FMPy record the value used in the step *starting* at
    ``t_k``, libcosim's observer the value used in the step *ending* at ``t_k``.
    """

    tool: str
    steps: np.ndarray
    values: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def time(self) -> np.ndarray:
        return self.steps * STEP_SIZE

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[name]


@dataclass(frozen=True)
class Switch:
    """A change of ``controller.active_strategy``, first visible at ``time``."""

    time: float
    before: int
    after: int


@dataclass(frozen=True)
class Agreement:
    """How one trace compares with the master on their common samples."""

    tool: str
    samples: int
    max_heading_diff_deg: dict[float, float]
    switches: tuple[Switch, ...]
    master_switches: tuple[Switch, ...]
    final_switch_count: int


# ---------------------------------------------------------------- scenario


def fused_experiment() -> Experiment:
    """The master's definition of the fused scenario (fusion, seed 1)."""
    return campaign.experiment(campaign.Case("fused", "fusion"), seed=1)


def sea_state_at(t: float) -> int:
    """The fused schedule's code at ``t`` (paper Fig. 9)."""
    return int(sea_state_series(paper.FUSED_SCHEDULE, np.array([t]))[0])


# ---------------------------------------------------------------- runs


def run_master(experiment: Experiment | None = None) -> Trace:
    """Our master (``auvsim.cosim``): samples ``k = 0 .. N``."""
    result = simulate_closed_loop(experiment or fused_experiment())
    steps = np.rint(result.time / STEP_SIZE).astype(np.int64)
    values = {f"{c}.{v}": np.asarray(result[f"{c}.{v}"]) for c, v in RECORDED}
    return Trace("master", steps, values)


def fmpy_parameter_set(ssp: Path):
    """The archive's component parameter sets as one FMPy ``ParameterSet``.

    FMPy reads the SSD's ParameterBindings but ``simulate_ssp`` only applies its
    ``parameter_set`` argument, whose names must start with the component name.
    """
    from fmpy.ssp.ssd import Component, Parameter, ParameterSet, read_ssd

    ssd = read_ssd(str(ssp))
    merged = ParameterSet(name="fused")
    for element in ssd.system.elements:
        if not isinstance(element, Component):
            continue
        for binding in element.parameterBindings:
            for parameter_set in binding.parameterValues:
                for p in parameter_set.parameters:
                    merged.parameters.append(
                        Parameter(name=f"{element.name}.{p.name}", type=p.type, value=p.value, unit=p.unit)
                    )
    return merged


def run_fmpy_ssp(
    ssp: Path,
    stop_time: float = paper.FUSED_DURATION,
    sea_state: Callable[[float], int] | None = sea_state_at,
) -> Trace:
    """``fmpy.ssp.simulate_ssp``: samples ``k = 1 .. N`` (row ``t_k`` holds ``t_{k+1}``).

    ``sea_state`` drives the archive's top-level ``sea_state`` input (shifted by
    one step, see the module docstring); ``None`` for an archive without one.
    """
    from fmpy.ssp.simulation import simulate_ssp

    inputs = {}
    if sea_state is not None:
        inputs[system_files.SEA_STATE_CONNECTOR] = lambda t: sea_state(t + STEP_SIZE)
    rows = simulate_ssp(
        str(ssp),
        start_time=0.0,
        stop_time=stop_time,
        step_size=STEP_SIZE,
        parameter_set=fmpy_parameter_set(ssp),
        input=inputs,
    )
    steps = np.rint(rows["time"] / STEP_SIZE).astype(np.int64) + 1
    names = rows.dtype.names or ()
    values = {}
    for c, v in RECORDED:
        name = f"{c}.{v}"
        if name in names:
            values[name] = np.asarray(rows[name])
    return Trace("fmpy-ssp", steps, values)


def _libcosim():
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)


def _libcosim_error() -> str:
    try:
        from libcosimpy._internal import get_last_error_message

        return get_last_error_message()
    except Exception:  # pragma: no cover - private helper of libcosimpy
        return "(no libcosim error message)"


def _open_libcosim(factory: str, path: Path):
    """``CosimExecution.<factory>(path)``, with libcosim's own message on failure."""
    _libcosim()
    from libcosimpy.CosimExecution import CosimExecution

    try:
        return getattr(CosimExecution, factory)(str(path))
    except AssertionError as exc:
        raise RuntimeError(f"libcosim cannot load {path}: {_libcosim_error()}") from exc


def open_libcosim_ssp(ssp: Path):
    """``CosimExecution.from_ssp_file`` (step size from the SSD's OSP annotation)."""
    return _open_libcosim("from_ssp_file", ssp)


def open_libcosim_osp(config: Path):
    """``CosimExecution.from_osp_config_file``."""
    return _open_libcosim("from_osp_config_file", config)


def run_libcosim(
    execution,
    tool: str,
    scenario: Path | None = system_files.SCENARIO_FILE,
    stop_time: float = paper.FUSED_DURATION,
) -> Trace:
    """Run a libcosim execution to ``stop_time`` with ``scenario`` loaded at t = 0.

    A time-series observer records every step ``k = 0 .. N`` (``k = 0`` is the
    state after initialization).
    """
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    slaves = {info.name.decode(): info.index for info in execution.slave_infos()}
    if set(slaves) != {PLANT, CONTROLLER}:
        raise RuntimeError(f"{tool}: expected slaves {PLANT!r} and {CONTROLLER!r}, got {sorted(slaves)}")
    variables = {
        (name, v.name.decode()): (v.reference, CosimVariableType(v.type))
        for name, index in slaves.items()
        for v in execution.slave_variables(index)
    }
    observer = CosimObserver.create_time_series()
    if not execution.add_observer(observer):
        raise RuntimeError(f"{tool}: add_observer failed: {_libcosim_error()}")
    if scenario is not None:
        manager = CosimManipulator.create_scenario_manager()
        if not execution.add_manipulator(manager):
            raise RuntimeError(f"{tool}: add_manipulator failed: {_libcosim_error()}")
        if not execution.load_scenario(manager, str(scenario)):
            raise RuntimeError(f"{tool}: cannot load scenario {scenario}: {_libcosim_error()}")
    for c, v in RECORDED:
        ref, kind = variables[(c, v)]
        if not observer.start_time_series(slaves[c], ref, kind):
            raise RuntimeError(f"{tool}: cannot observe {c}.{v}: {_libcosim_error()}")
    n = int(round(stop_time / STEP_SIZE))
    if not execution.simulate_until(n * STEP_NS):
        raise RuntimeError(f"{tool}: simulation failed: {_libcosim_error()}")
    status = execution.status()
    if status.current_time != n * STEP_NS:
        raise RuntimeError(f"{tool}: stopped at {status.current_time} ns, expected {n * STEP_NS} ns")

    values: dict[str, np.ndarray] = {}
    steps = None
    for c, v in RECORDED:
        ref, kind = variables[(c, v)]
        get = (
            observer.time_series_real_samples
            if kind == CosimVariableType.REAL
            else observer.time_series_integer_samples
        )
        # libcosimpy trims a result by the number of zero step numbers, which
        # counts step 0 as "empty": fetch step 0 and steps 1..N separately.
        t0, s0, x0 = get(slaves[c], ref, from_step=0, sample_count=2)
        t1, s1, x1 = get(slaves[c], ref, from_step=1, sample_count=n)
        k = np.array([*s0[:1], *s1], dtype=np.int64)
        t_ns = np.array([*t0[:1], *t1], dtype=np.int64)
        if not (np.array_equal(k, np.arange(n + 1)) and np.array_equal(t_ns, k * STEP_NS)):
            raise RuntimeError(f"{tool}: {c}.{v}: unexpected samples (steps {k[:3]}..{k[-3:]})")
        values[f"{c}.{v}"] = np.array([*x0[:1], *x1])
        steps = k
    assert steps is not None
    return Trace(tool, steps, values)


def osp_config(fmu_directory: Path | None = None, out_dir: Path | None = None) -> Path:
    """``interop/OspSystemStructure.xml`` if its sources are the FMUs of
    ``fmu_directory`` (default ``build/fmu`` / ``$AUV_FMU_DIR``), otherwise a copy
    in ``out_dir`` (default ``build/osp``) pointing at them."""
    directory = Path(fmu_directory) if fmu_directory is not None else fmu_dir()
    wanted = {
        "plant": plant_fmu_path(directory).resolve(),
        "controller": controller_fmu_path(directory).resolve(),
    }
    ns = {"osp": "http://opensimulationplatform.com/MSMI/OSPSystemStructure"}
    tree = ET.parse(system_files.OSP_CONFIG)
    simulators = tree.getroot().findall("osp:Simulators/osp:Simulator", ns)
    resolved = {s.get("name"): (system_files.OSP_CONFIG.parent / (s.get("source") or "")).resolve() for s in simulators}
    if resolved == wanted:
        return system_files.OSP_CONFIG
    target_dir = Path(out_dir) if out_dir is not None else repo_root() / "build" / "osp"
    target_dir.mkdir(parents=True, exist_ok=True)
    ET.register_namespace("", ns["osp"])
    for s in simulators:
        s.set("source", wanted[s.get("name") or ""].as_uri())
    target = target_dir / "OspSystemStructure.xml"
    tree.write(target, encoding="UTF-8", xml_declaration=True)
    return target


# ---------------------------------------------------------------- comparison


def switches(trace: Trace) -> tuple[Switch, ...]:
    """Every change of ``controller.active_strategy``."""
    a = np.asarray(trace["controller.active_strategy"], dtype=np.int64)
    idx = np.nonzero(np.diff(a))[0] + 1
    return tuple(Switch(float(trace.time[i]), int(a[i - 1]), int(a[i])) for i in idx)


def heading_difference_deg(trace: Trace, reference: Trace) -> tuple[np.ndarray, np.ndarray]:
    """``(time, |ssa(psi - psi_ref)|)`` in degrees on the common samples."""
    common, i, j = np.intersect1d(trace.steps, reference.steps, return_indices=True)
    d = np.asarray(trace["plant.heading"])[i] - np.asarray(reference["plant.heading"])[j]
    return common * STEP_SIZE, np.degrees(np.abs(ssa(d)))


def compare(trace: Trace, reference: Trace, windows: Sequence[float] = tuple(FMPY_TOLERANCES_DEG)) -> Agreement:
    """Heading agreement over ``t >= w`` for each window start ``w``, and the switches."""
    t, d = heading_difference_deg(trace, reference)
    return Agreement(
        tool=trace.tool,
        samples=len(t),
        max_heading_diff_deg={w: float(d[t >= w].max()) for w in windows},
        switches=switches(trace),
        master_switches=switches(reference),
        final_switch_count=int(trace["controller.switch_count"][-1]),
    )


def run_all(out_dir: Path | None = None) -> tuple[Trace, list[Trace]]:
    """Build the archives and run the master and the three importers."""
    archives = system_files.build_ssp(out_dir)
    master = run_master()
    runs = [run_fmpy_ssp(archives.sea_state_input)]
    execution = open_libcosim_ssp(archives.loop)
    runs.append(run_libcosim(execution, "libcosim-ssp"))
    del execution
    execution = open_libcosim_osp(osp_config())
    runs.append(run_libcosim(execution, "libcosim-osp"))
    del execution
    return master, runs


def format_report(master: Trace, runs: Sequence[Trace]) -> str:
    lines = [
        "fused scenario, strategy 0 (fusion), seed 1, h = 0.01 s; heading vs our master (deg)",
        "master switches: " + ", ".join(f"{s.before}->{s.after} at {s.time:.2f} s" for s in switches(master)),
        f"{'tool':<14}{'samples':>8}"
        + "".join(f"{f'max t>={w:g}s':>14}" for w in FMPY_TOLERANCES_DEG)
        + "  switches (strategy 1 PID, 2 ADRC, 3 FOADRC)",
    ]
    for run in runs:
        a = compare(run, master)
        sw = ", ".join(f"{s.before}->{s.after} at {s.time:.2f} s" for s in a.switches)
        lines.append(
            f"{a.tool:<14}{a.samples:>8}"
            + "".join(f"{a.max_heading_diff_deg[w]:>14.3g}" for w in FMPY_TOLERANCES_DEG)
            + f"  {sw} (switch_count {a.final_switch_count})"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--out",
        type=Path,
        default=system_files.DEFAULT_OUT_DIR,
        help="where to build the .ssp files (default: build/ssp)",
    )
    args = parser.parse_args(argv)
    master, runs = run_all(args.out)
    print(format_report(master, runs))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
