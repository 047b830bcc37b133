"""Fixed-step Gauss-Seidel co-simulation master for the AUV heading loop.

Wiring (FMI variable names)::

    reference(t) ---------------------------> controller.heading_reference
    plant.heading_measured -----------------> controller.heading_measured
    schedule(t) (or -1 = unknown) ----------> controller.sea_state
    controller.rudder_command --------------> plant.rudder_command
    schedule(t) ----------------------------> plant.sea_state

Coupling order
--------------
Initialization: both FMUs are instantiated; parameters are set by name in the
Instantiated state; ``fmi2SetupExperiment(start, stop)``;
``fmi2EnterInitializationMode``; one *initialization exchange* in the same
order as a loop exchange (below) so the controller starts from the plant's
initial heading; ``fmi2ExitInitializationMode``.

Loop: at each communication point ``t_k = start + k h`` (integer ``k``, no
accumulated ``t += h`` drift), ``k = 0 .. N``:

1. read all plant outputs at ``t_k``;
2. set the controller inputs: ``heading_reference = reference(t_k)``,
   ``heading_measured = plant.heading_measured(t_k)``,
   ``sea_state = schedule(t_k)``;
3. read all controller outputs (``rudder_command`` ...);
4. set the plant inputs: ``rudder_command``, ``sea_state = schedule(t_k)``
   (the Integer ``sea_state`` inputs of both FMUs are set at the
   initialization exchange and then only when the schedule changes: an
   input keeps its value until it is set again);
5. record sample ``k`` (the values exchanged at ``t_k``; with a record
   interval of ``m`` steps, only when ``m`` divides ``k``);
6. if ``k < N``: ``fmi2DoStep(t_k, h)`` on the controller, then on the plant.

This is Gauss-Seidel at the communication points (the controller sees the
plant's outputs of the same instant, the plant sees the command derived from
them) with the inputs held constant over ``[t_k, t_k + h)``.  Whether the
command read in step 3 already reflects the inputs of step 2 is the
controller FMU's business: a sampled controller that computes its law in
``fmi2DoStep`` adds the usual one-sample delay.

After the run both instances are terminated.  :class:`ClosedLoop` keeps them
loaded so the next :meth:`ClosedLoop.run` starts with ``fmi2Reset`` (FMPy's
parameter-sweep pattern); :func:`simulate_closed_loop` is the one-shot form.

FMI versions
------------
The plant and the controller may each be an FMI 2.0 or an FMI 3.0 FMU
(:class:`~auvsim.slave.FmuSlave` picks the calls from the modelDescription):
the names above are the same in both versions, the value blocks are wired by
kind (``Real``, ``Integer``, ``Boolean``; FMI 3.0 ``Float64``, ``Int32`` and
``Enumeration``, ``Boolean``), the experiment goes to
``fmi3EnterInitializationMode`` instead of ``fmi2SetupExperiment``, and
``fmi3DoStep`` setting ``terminateSimulation`` ends the run with a
:class:`CoSimulationError`.  The FMI calls, their order and the values are
the same, so an FMI 3.0 pair built from the same model code gives
bit-identical results.

Plant swap
----------
The plant names above are *roles*.  A connection map
(:mod:`auvsim.connection_map`, usually a JSON file) binds each role to a
variable of another vendor's plant FMU, with a linear unit conversion
(``vendor = scale * canonical + offset``, e.g. degrees) and the vendor's
heading convention.  The master resolves the value references once and
converts the two coupled signals with plain float arithmetic in the loop:
the measured heading to canonical radians wrapped to [0, 2 pi) before the
controller sees it, the rudder command to the vendor's units before the plant
gets it.  The result holds the vendor's columns as recorded
(``plant.<vendor variable>``) plus every mapped role in canonical units
(``plant.heading``, ``plant.heading_measured``, ``plant.rudder_command``, ...),
so metrics and plots work unchanged.  After each run the recorded vendor
headings are checked against the declared convention.  The default map is the
identity on ``AuvHeadingPlant``: then nothing is converted and the loop is
exactly the one described above.

Compiled engine
---------------
Made from Python through ctypes, the ten-odd FMI calls of a step cost far
more than the FMUs' own work.  :class:`ClosedLoop` is the reference master;
campaigns run the same coupling in the compiled engine
(:class:`auvsim.engine.EngineLoop`, the ``cosim-engine`` crate), whose
results are bit-identical to it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy.fmi1 import FMICallException

from .angles import TWO_PI, wrap_to_2pi
from .connection_map import (
    ConnectionMap,
    HeadingConvention,
    resolve_connection_map,
)
from .paths import controller_fmu_path, plant_fmu_path
from .profiles import (
    SEA_STATE_UNKNOWN,
    ReferenceProfile,
    SeaStateSchedule,
    reference_series,
    sea_state_series,
)
from .slave import FmuSlave, Value, ValueBlock

#: Default communication step (s), that of the paper's scenarios.
DEFAULT_STEP_SIZE: float = 0.01

# Interface names (modelDescription); value references are looked up.
# The PLANT_* names are the canonical roles of a connection map; the default
# map binds each to the AuvHeadingPlant variable of the same name.
PLANT_RUDDER_INPUT = "rudder_command"
PLANT_SEA_STATE_INPUT = "sea_state"
PLANT_HEADING = "heading"
PLANT_HEADING_MEASURED = "heading_measured"
CONTROLLER_REFERENCE_INPUT = "heading_reference"
CONTROLLER_HEADING_INPUT = "heading_measured"
CONTROLLER_SEA_STATE_INPUT = "sea_state"
CONTROLLER_RUDDER_OUTPUT = "rudder_command"

#: Prefixes of the result columns.
PLANT_PREFIX = "plant."
CONTROLLER_PREFIX = "controller."


class CoSimulationError(RuntimeError):
    """An FMI call failed during a run; the message says which and when.

    Attributes:
        time: the communication time it failed at (None: before the loop or unknown).
        step: the communication step ``k`` (None: unknown).
    """

    def __init__(self, message: str, time: float | None = None, step: int | None = None) -> None:
        super().__init__(message)
        self.time = time
        self.step = step

    def __reduce__(self) -> tuple[object, ...]:
        # Keep time and step when a campaign's worker sends the error back.
        return (type(self), (str(self), self.time, self.step))


@dataclass(frozen=True)
class Experiment:
    """Everything that defines one closed-loop run.

    Attributes:
        stop_time: end of the run (s).
        step_size: communication step ``h`` (s); ``stop_time - start_time``
            must be an integer multiple of it.
        start_time: start of the run (s).
        reference: heading reference, a callable ``t -> rad`` or a constant (rad).
        sea_state: ``(time, code)`` schedule for the plant (and the controller).
        plant_parameters: plant parameters/start values by variable name
            (e.g. ``initial_heading``, ``seed``; an FMI 3.0 array variable
            such as ``significant_wave_height_per_code`` takes a sequence).
        controller_parameters: controller parameters by variable name
            (e.g. ``strategy``).
        controller_knows_sea_state: feed the schedule to the controller's
            ``sea_state`` input; if False it gets -1 (unknown, estimate).
        controller_sea_state: a schedule for the controller's ``sea_state``
            input alone, when it is told another code than the plant's sea
            (e.g. to make the fusion run one law, then switch, as in the
            paper's sea trials); None: the plant's schedule (or -1).
        plant_parameters_if_declared: plant parameters applied only if the
            plant declares them (e.g. "switch the sensor noise off" for a
            plant that may have no noise model); set before
            ``plant_parameters``, which win on a clash.
        record_interval: seconds between recorded samples (a whole multiple
            of ``step_size`` that divides the span), from ``start_time`` to
            ``stop_time`` inclusive; None: every communication point.  The
            FMUs still exchange values at every step: only the result is
            thinner (a long sweep keeps a tenth of the memory at 0.1 s).
            A swapped plant's heading convention is checked on the
            recorded samples only.

    With a swapped plant, names that its connection map lists under
    ``parameters`` are renamed and converted (``initial_heading`` stays in
    rad here); other names reach the plant unchanged.
    """

    stop_time: float
    step_size: float = DEFAULT_STEP_SIZE
    start_time: float = 0.0
    reference: ReferenceProfile | float = 0.0
    sea_state: SeaStateSchedule = ((0.0, 0),)
    plant_parameters: Mapping[str, Value] = field(default_factory=dict)
    controller_parameters: Mapping[str, Value] = field(default_factory=dict)
    controller_knows_sea_state: bool = True
    controller_sea_state: SeaStateSchedule | None = None
    plant_parameters_if_declared: Mapping[str, Value] = field(default_factory=dict)
    record_interval: float | None = None

    def n_steps(self) -> int:
        """Number of communication steps ``N`` (raises if not an integer multiple)."""
        if not self.step_size > 0.0:
            raise ValueError(f"step_size must be positive, got {self.step_size}")
        span = self.stop_time - self.start_time
        if not span > 0.0:
            raise ValueError(f"stop_time {self.stop_time} must exceed start_time {self.start_time}")
        n = int(round(span / self.step_size))
        if abs(n * self.step_size - span) > 1e-9 * max(1.0, abs(span)):
            raise ValueError(f"the span {span} s is not a multiple of the step {self.step_size} s")
        return n

    def times(self) -> np.ndarray:
        """The communication points ``start + k h``, ``k = 0 .. N``."""
        return self.start_time + np.arange(self.n_steps() + 1, dtype=np.float64) * self.step_size

    def record_stride(self) -> int:
        """Communication steps between recorded samples (1: every point;
        raises if :attr:`record_interval` does not fit the steps and the span)."""
        n = self.n_steps()
        interval = self.record_interval
        if interval is None:
            return 1
        if not interval > 0.0:
            raise ValueError(f"record_interval must be positive, got {interval}")
        stride = int(round(interval / self.step_size))
        if stride < 1 or abs(stride * self.step_size - interval) > 1e-9 * max(1.0, interval):
            raise ValueError(f"record_interval {interval} s is not a whole multiple of the step {self.step_size} s")
        if n % stride:
            raise ValueError(
                f"record_interval {interval} s does not divide the span {self.stop_time - self.start_time} s "
                f"({n} steps of {self.step_size} s): the last point would not be recorded"
            )
        return stride


@dataclass
class CoSimResult:
    """Recorded samples of a run: ``time`` plus one column per interface variable.

    Columns are named ``plant.<variable>`` and ``controller.<variable>``
    (every output of each FMU and every input the master drives), in SI
    units as exchanged.  ``result["plant.heading"]`` returns a column.  With
    a swapped plant the ``plant.<variable>`` columns are the vendor's, in its
    units, and every mapped role is added as ``plant.<role>`` in canonical
    units (a vendor column whose name clashes with a role moves to
    ``plant.raw.<variable>``).  ``time`` holds the recorded points: every
    communication point, or every ``record_interval`` of the experiment;
    ``step_size`` is the communication step either way.
    """

    time: np.ndarray
    columns: dict[str, np.ndarray]
    step_size: float
    #: The plant's connection map (None: results built before plant swap existed).
    connection_map: ConnectionMap | None = None

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.columns[name]
        except KeyError:
            raise KeyError(f"no column {name!r}; columns: {', '.join(self.columns)}") from None

    def __contains__(self, name: object) -> bool:
        return name in self.columns

    @property
    def names(self) -> list[str]:
        """The column names."""
        return list(self.columns)

    @property
    def heading(self) -> np.ndarray:
        """True heading (rad, [0, 2 pi))."""
        return self.columns[PLANT_PREFIX + PLANT_HEADING]

    @property
    def reference(self) -> np.ndarray:
        """Heading reference fed to the controller (rad)."""
        return self.columns[CONTROLLER_PREFIX + CONTROLLER_REFERENCE_INPUT]

    def to_structured(self) -> np.ndarray:
        """The result as a numpy structured array (``time`` first), e.g. for ``fmpy.util``."""
        dtype = [("time", np.float64)] + [(n, c.dtype) for n, c in self.columns.items()]
        out = np.empty(len(self.time), dtype=dtype)
        out["time"] = self.time
        for name, col in self.columns.items():
            out[name] = col
        return out


@dataclass(frozen=True)
class RunSeries:
    """The per-step inputs of a run, one value per communication point."""

    steps: int
    times: np.ndarray
    reference: np.ndarray
    sea_state: np.ndarray
    controller_sea_state: np.ndarray
    #: Communication steps between recorded samples.
    record_stride: int = 1

    @property
    def records(self) -> int:
        """Recorded samples: every ``record_stride``-th point, the first and the last included."""
        return self.steps // self.record_stride + 1

    @property
    def recorded_times(self) -> np.ndarray:
        return self.times[:: self.record_stride]


def run_series(experiment: Experiment) -> RunSeries:
    """The communication points, the reference and sea-state codes at each,
    and the stride of the recorded samples."""
    stride = experiment.record_stride()
    times = experiment.times()
    sea_state = sea_state_series(experiment.sea_state, times)
    if not experiment.controller_knows_sea_state:
        controller_sea_state = np.full_like(sea_state, SEA_STATE_UNKNOWN)
    elif experiment.controller_sea_state is not None:
        controller_sea_state = sea_state_series(experiment.controller_sea_state, times)
    else:
        controller_sea_state = sea_state
    return RunSeries(
        experiment.n_steps(),
        times,
        reference_series(experiment.reference, times),
        sea_state,
        controller_sea_state,
        stride,
    )


def parameter_groups(
    experiment: Experiment, cmap: ConnectionMap, plant_variables: Mapping[str, object]
) -> list[tuple[str, Mapping[str, Value]]]:
    """The parameter groups of a run in the order they are set, each with
    ``"plant"`` or ``"controller"``: the map's fixed parameters, the
    parameters applied only if the plant declares them, the plant's, the
    controller's (plant names translated by the connection map)."""
    return [
        ("plant", cmap.fixed_parameters),
        ("plant", cmap.translate_parameters(experiment.plant_parameters_if_declared, declared=plant_variables)),
        ("plant", cmap.translate_parameters(experiment.plant_parameters)),
        ("controller", experiment.controller_parameters),
    ]


def assemble_result(
    blocks: list[tuple[str, str, tuple[str, ...], np.ndarray]],
    times: np.ndarray,
    step_size: float,
    cmap: ConnectionMap,
) -> CoSimResult:
    """The result of a run from its recorded blocks ``(prefix, FMI type,
    names, (n + 1) x len record)``: one column per name (Booleans as bool),
    the recorded headings checked against the map's convention, and the
    canonical role columns of a swapped plant."""
    columns: dict[str, np.ndarray] = {}
    for prefix, type_name, names, data in blocks:
        for j, name in enumerate(names):
            column = data[:, j]
            columns[prefix + name] = column.astype(bool) if type_name == "Boolean" else column
    cmap.check_headings(columns, times, PLANT_PREFIX)
    if not cmap.is_identity:
        columns = _add_canonical_columns(columns, cmap)
    return CoSimResult(time=times, columns=columns, step_size=step_size, connection_map=cmap)


def _add_canonical_columns(columns: dict[str, np.ndarray], cmap: ConnectionMap) -> dict[str, np.ndarray]:
    """Add ``plant.<role>`` in canonical units for every mapped role (after the run, vectorized)."""
    signals = [cmap.rudder, *cmap.outputs.values()]
    if cmap.sea_state is not None:
        signals.append(cmap.sea_state)
    canonical: dict[str, np.ndarray] = {}
    for signal in signals:
        raw = columns[PLANT_PREFIX + signal.variable]
        value = signal.to_canonical(raw)
        if signal.convention is not None:
            value = wrap_to_2pi(np.asarray(value, dtype=np.float64))
        canonical[PLANT_PREFIX + signal.role] = value
    out: dict[str, np.ndarray] = {}
    for name, column in columns.items():
        if name in canonical and not np.array_equal(canonical[name], column):
            # A vendor variable named like a role but holding other values.
            name = PLANT_PREFIX + "raw." + name[len(PLANT_PREFIX) :]
        out[name] = column
    out.update(canonical)
    return out


class ClosedLoop:
    """The plant and controller FMUs loaded, instantiated and wired.

    Use as a context manager; :meth:`run` may be called repeatedly, with an
    ``fmi2Reset`` / ``fmi3Reset`` of both instances before every run but the first.
    """

    def __init__(
        self,
        plant_fmu: str | Path | None = None,
        controller_fmu: str | Path | None = None,
        logging_on: bool = False,
        connection_map: ConnectionMap | str | Path | None = None,
    ) -> None:
        """Load and instantiate both FMUs (``.fmu`` files or extracted directories).

        Defaults: ``build/fmu/AuvHeadingPlant.fmu`` and ``build/fmu/AuvHeadingController.fmu``.
        ``connection_map``: how the plant's variables play the canonical roles
        (a :class:`~auvsim.connection_map.ConnectionMap` or the path of a map
        file); default: the identity map of ``AuvHeadingPlant``.  It is
        checked against the plant's modelDescription before anything runs.
        """
        self.connection_map: ConnectionMap = resolve_connection_map(connection_map)
        self.plant = FmuSlave(plant_fmu or plant_fmu_path(), "plant", logging_on)
        try:
            self.controller = FmuSlave(controller_fmu or controller_fmu_path(), "controller", logging_on)
        except BaseException:
            self.plant.close()
            raise
        try:
            self._wire()
        except BaseException:
            self.close()
            raise
        self.runs = 0
        self._phase = "idle"
        self._int_inputs_set = False

    def _wire(self) -> None:
        """Resolve every value reference used in the loop into :class:`ValueBlock` s."""
        p, c = self.plant, self.controller
        cmap = self.connection_map
        cmap.check(p.variables, p.model_identifier)
        rudder, sea_state, measured = cmap.rudder, cmap.sea_state, cmap.heading_measured
        self._p_out = [p.block(p.names("output", [t]), t) for t in ("Real", "Integer", "Boolean")]
        self._c_out = [c.block(c.names("output", [t]), t) for t in ("Real", "Integer", "Boolean")]
        self._p_in_real = p.block([rudder.variable], "Real")
        self._p_in_int = p.block([sea_state.variable] if sea_state is not None else [], "Integer")
        self._c_in_real = c.block([CONTROLLER_REFERENCE_INPUT, CONTROLLER_HEADING_INPUT], "Real")
        self._c_in_int = c.block([CONTROLLER_SEA_STATE_INPUT], "Integer")
        for slave, name in ((p, measured.variable), (p, cmap.heading.variable), (c, CONTROLLER_RUDDER_OUTPUT)):
            if slave.variable(name).causality != "output":
                raise ValueError(f"{slave.model_identifier}.{name} is not an output")
        self._i_measured = self._p_out[0].index(measured.variable)
        self._i_rudder = self._c_out[0].index(CONTROLLER_RUDDER_OUTPUT)
        # Conversions of the two coupled signals, as plain floats for the loop.
        # Identity map with a [0, 2 pi) heading: nothing to do (the original loop).
        self._convert = not (
            rudder.is_identity and measured.is_identity and measured.convention is HeadingConvention.POSITIVE
        )
        self._heading_offset = measured.offset
        self._heading_scale = measured.scale
        self._rudder_scale = rudder.scale
        self._rudder_offset = rudder.offset
        # Recorded blocks, in column order: plant inputs, plant outputs,
        # controller inputs, controller outputs.
        self._recorded: list[tuple[str, ValueBlock]] = [
            (PLANT_PREFIX, b) for b in (self._p_in_real, self._p_in_int, *self._p_out)
        ] + [(CONTROLLER_PREFIX, b) for b in (self._c_in_real, self._c_in_int, *self._c_out)]

    def reset(self) -> None:
        """Reset both instances (``fmi2Reset`` / ``fmi3Reset``: back to Instantiated, start values restored)."""
        self.plant.reset()
        self.controller.reset()

    def run(self, experiment: Experiment) -> CoSimResult:
        """Co-simulate ``experiment`` and return the recorded samples.

        Both instances are terminated afterwards, also on failure.
        """
        if self.runs > 0:
            self.reset()
        self.runs += 1
        series = run_series(experiment)
        n, h, t0 = series.steps, experiment.step_size, experiment.start_time
        reference, sea_state, controller_sea_state = series.reference, series.sea_state, series.controller_sea_state
        records = [np.empty((series.records, b.size), dtype=b.dtype) for _, b in self._recorded]
        try:
            self._initialize(experiment, reference[0], int(sea_state[0]), int(controller_sea_state[0]))
            self._loop(n, t0, h, reference, sea_state, controller_sea_state, records, series.record_stride)
        finally:
            for slave in (self.controller, self.plant):
                if slave.is_initialized:
                    try:
                        slave.terminate()
                    except FMICallException:
                        pass
        blocks = [(prefix, b.type_name, b.names, data) for (prefix, b), data in zip(self._recorded, records)]
        return assemble_result(blocks, series.recorded_times, h, self.connection_map)

    def _initialize(
        self, experiment: Experiment, reference0: float, sea_state0: int, controller_sea_state0: int
    ) -> None:
        """Parameters, setupExperiment, initialization exchange, exitInitializationMode."""
        p, c = self.plant, self.controller
        cmap = self.connection_map
        slaves = {"plant": p, "controller": c}
        for target, values in parameter_groups(experiment, cmap, p.variables):
            slave = slaves[target]
            try:
                slave.set_values(values)
            except FMICallException as exc:
                # A plain message: FMICallException does not survive pickling
                # out of a campaign's worker process.
                raise CoSimulationError(
                    f"setting the {slave.model_identifier} parameters {dict(values)} "
                    f"failed: {exc} (the FMU's log names the refused variable)"
                ) from exc
        try:
            for slave in (p, c):
                slave.setup_experiment(experiment.start_time, experiment.stop_time)
                slave.enter_initialization_mode()
        except FMICallException as exc:
            raise CoSimulationError(f"setting up the experiment failed: {exc}") from exc
        self._int_inputs_set = False  # after fmi2Reset they hold their start values again
        try:
            self._exchange(reference0, sea_state0, controller_sea_state0)
        except FMICallException as exc:
            raise CoSimulationError(f"initialization exchange: {self._phase} failed: {exc}") from exc
        try:
            p.exit_initialization_mode()
            c.exit_initialization_mode()
        except FMICallException as exc:
            raise CoSimulationError(f"exiting Initialization Mode failed: {exc}") from exc

    def _exchange(self, reference: float, sea_state: int, controller_sea_state: int) -> None:
        """One Gauss-Seidel exchange at a communication point (steps 1-4 of the loop)."""
        self._phase = "reading the plant outputs"
        for b in self._p_out:
            b.get()
        self._phase = "setting the controller inputs"
        self._c_in_real.array[0] = reference
        if self._convert:
            vendor = float(self._p_out[0].array[self._i_measured])
            # Same arithmetic as Signal.to_canonical + angles.wrap_to_2pi (the recorded columns).
            heading = ((vendor - self._heading_offset) / self._heading_scale) % TWO_PI
            self._c_in_real.array[1] = heading if heading < TWO_PI else 0.0
        else:
            self._c_in_real.array[1] = self._p_out[0].array[self._i_measured]
        self._c_in_real.put()
        # An Integer input keeps its value until set again (FMI 2.0 section
        # 4.2.1), so the sea-state codes are only set when the schedule changes.
        if controller_sea_state != self._c_in_int.array[0] or not self._int_inputs_set:
            self._c_in_int.array[0] = controller_sea_state
            self._c_in_int.put()
        self._phase = "reading the controller outputs"
        for b in self._c_out:
            b.get()
        self._phase = "setting the plant inputs"
        if self._convert:
            self._p_in_real.array[0] = (
                float(self._c_out[0].array[self._i_rudder]) * self._rudder_scale + self._rudder_offset
            )
        else:
            self._p_in_real.array[0] = self._c_out[0].array[self._i_rudder]
        self._p_in_real.put()
        if self._p_in_int.size and (sea_state != self._p_in_int.array[0] or not self._int_inputs_set):
            self._p_in_int.array[0] = sea_state
            self._p_in_int.put()
        self._int_inputs_set = True

    def _loop(
        self,
        n: int,
        t0: float,
        h: float,
        reference: np.ndarray,
        sea_state: np.ndarray,
        controller_sea_state: np.ndarray,
        records: list[np.ndarray],
        stride: int,
    ) -> None:
        """The stepping loop (steps 1-6; sample ``k`` recorded when ``stride``
        divides ``k``); everything it touches is resolved beforehand."""
        exchange = self._exchange
        recorded = [(rec, b.array) for rec, (_, b) in zip(records, self._recorded) if b.size]
        p_step, c_step = self.plant.step_function(h), self.controller.step_function(h)
        p_phase = f"plant {self.plant.api.do_step_name}"
        c_phase = f"controller {self.controller.api.do_step_name}"
        k = 0
        try:
            for k in range(n + 1):
                exchange(reference[k], sea_state[k], controller_sea_state[k])
                if k % stride == 0:
                    row = k // stride
                    for rec, values in recorded:
                        rec[row] = values
                if k < n:
                    t = t0 + k * h
                    self._phase = c_phase
                    c_step(t)
                    self._phase = p_phase
                    p_step(t)
        except FMICallException as exc:
            raise CoSimulationError(f"{self._phase} failed at step {k} (t = {t0 + k * h:.6g} s): {exc}") from exc

    def close(self) -> None:
        """Terminate (if needed) and free both instances; always frees both."""
        try:
            self.controller.close()
        finally:
            self.plant.close()

    def __enter__(self) -> "ClosedLoop":
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def simulate_closed_loop(
    experiment: Experiment,
    plant_fmu: str | Path | None = None,
    controller_fmu: str | Path | None = None,
    logging_on: bool = False,
    connection_map: ConnectionMap | str | Path | None = None,
) -> CoSimResult:
    """Load both FMUs, run ``experiment`` once, terminate and free (in a finally block).

    ``connection_map``: see :class:`ClosedLoop` (default: identity on
    ``AuvHeadingPlant``).
    """
    closed_loop = ClosedLoop(plant_fmu, controller_fmu, logging_on, connection_map)
    try:
        return closed_loop.run(experiment)
    finally:
        closed_loop.close()
