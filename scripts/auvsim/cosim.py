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
5. record sample ``k`` (the values exchanged at ``t_k``);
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

Compiled loop
-------------
Made from Python through ctypes, the ten-odd FMI calls of a step cost far
more than the FMUs' own work.  By default :class:`ClosedLoop` therefore runs
the stepping loop (steps 1-6 above, ``k = 0 .. N``) in the ``cosim-loop``
crate (``libcosim_loop.so``, built by ``scripts/setup.sh``): the master hands
it the C functions of both FMUs as FMPy loaded them, the value references and
buffers of every value block, the per-step reference and sea-state series
and the record buffers, and it makes the same calls in the same order with
the same values, so the results are bit-identical to the Python loop
(:meth:`ClosedLoop._loop`, which stays the reference).  Parameters, the
initialization exchange and everything after the loop stay in Python.  The
Python loop runs instead when asked for (``loop="python"``), when the
connection map converts units (the compiled loop only copies values), or
when either FMU is not an FMI 2.0 FMU (the library makes ``fmi2*`` calls),
or when the library is missing or does not match (unless the environment
variable ``AUV_REQUIRE_COMPILED_LOOP=1`` makes that an error);
:attr:`ClosedLoop.last_loop` says which one ran.
"""

from __future__ import annotations

import ctypes
import os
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
from .paths import COSIM_LOOP_BUILD_COMMAND, controller_fmu_path, cosim_loop_library_path, plant_fmu_path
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


#: The stepping loops :class:`ClosedLoop` can run (``loop=``).
LOOPS: tuple[str, ...] = ("compiled", "python")

#: Environment variable: ``1`` makes a missing or mismatched compiled loop
#: library an error of :class:`ClosedLoop` instead of a fall-back to Python.
REQUIRE_COMPILED_LOOP_ENV: str = "AUV_REQUIRE_COMPILED_LOOP"


class CoSimulationError(RuntimeError):
    """An FMI call failed during a run; the message says which and when."""


# ------------------------------------------------------------ compiled loop
# ctypes mirrors of the structs of cosim-loop/src/lib.rs (same field order;
# the sizes are checked against the library's when it is loaded).

#: ``cosim_loop_abi_version()`` this module was written against.
_COMPILED_ABI_VERSION = 1
_RUN_COMPLETED, _RUN_FAILED, _RUN_INVALID_ARGUMENTS = 0, 1, -1

#: ``LoopOutcome.phase`` codes: the phases the Python loop names.
_COMPILED_PHASES = {
    1: "reading the plant outputs",
    2: "setting the controller inputs",
    3: "reading the controller outputs",
    4: "setting the plant inputs",
    5: "controller fmi2DoStep",
    6: "plant fmi2DoStep",
}
#: ``LoopOutcome.function`` codes: the names FMICallException reports.
_COMPILED_FUNCTIONS = {
    1: "fmi2GetReal",
    2: "fmi2GetInteger",
    3: "fmi2GetBoolean",
    4: "fmi2SetReal",
    5: "fmi2SetInteger",
    6: "fmi2DoStep",
}
#: The Fmu struct's function fields and the C functions they hold.
_COMPILED_FUNCTION_FIELDS = (
    ("get_real", "fmi2GetReal"),
    ("get_integer", "fmi2GetInteger"),
    ("get_boolean", "fmi2GetBoolean"),
    ("set_real", "fmi2SetReal"),
    ("set_integer", "fmi2SetInteger"),
    ("do_step", "fmi2DoStep"),
)
#: The LoopArgs struct's blocks.
_COMPILED_BLOCKS = (
    "plant_out_real",
    "plant_out_integer",
    "plant_out_boolean",
    "controller_out_real",
    "controller_out_integer",
    "controller_out_boolean",
    "plant_in_real",
    "plant_in_integer",
    "controller_in_real",
    "controller_in_integer",
)


class _CFmu(ctypes.Structure):
    _fields_ = [("component", ctypes.c_void_p)] + [(f, ctypes.c_void_p) for f, _ in _COMPILED_FUNCTION_FIELDS]


class _CBlock(ctypes.Structure):
    _fields_ = [
        ("vr", ctypes.c_void_p),
        ("values", ctypes.c_void_p),
        ("len", ctypes.c_size_t),
        ("record", ctypes.c_void_p),
    ]


class _CLoopArgs(ctypes.Structure):
    _fields_ = (
        [("plant", _CFmu), ("controller", _CFmu)]
        + [(name, _CBlock) for name in _COMPILED_BLOCKS]
        + [
            ("i_measured", ctypes.c_size_t),
            ("i_rudder", ctypes.c_size_t),
            ("reference", ctypes.c_void_p),
            ("sea_state", ctypes.c_void_p),
            ("controller_sea_state", ctypes.c_void_p),
            ("t0", ctypes.c_double),
            ("h", ctypes.c_double),
            ("n", ctypes.c_size_t),
            ("int_inputs_set", ctypes.c_int),
        ]
    )


class _CLoopOutcome(ctypes.Structure):
    _fields_ = [
        ("step", ctypes.c_size_t),
        ("phase", ctypes.c_int),
        ("function", ctypes.c_int),
        ("status", ctypes.c_int),
        ("int_inputs_set", ctypes.c_int),
    ]


#: Loaded compiled-loop libraries by path (one load per process).
_COMPILED_LIBRARIES: dict[Path, ctypes.CDLL] = {}


def compiled_loop_library() -> tuple[ctypes.CDLL | None, str]:
    """The compiled loop library (:func:`auvsim.paths.cosim_loop_library_path`),
    loaded once per process, or None and why it cannot be used."""
    path = cosim_loop_library_path()
    library = _COMPILED_LIBRARIES.get(path)
    if library is not None:
        return library, ""
    if not path.is_file():
        return None, f"{path} not found (build it with: {COSIM_LOOP_BUILD_COMMAND})"
    try:
        library = ctypes.CDLL(str(path))
        for name in ("cosim_loop_abi_version", "cosim_loop_args_size", "cosim_loop_outcome_size"):
            getattr(library, name).argtypes = []
        library.cosim_loop_abi_version.restype = ctypes.c_uint32
        library.cosim_loop_args_size.restype = ctypes.c_size_t
        library.cosim_loop_outcome_size.restype = ctypes.c_size_t
        library.cosim_loop_run.argtypes = [ctypes.POINTER(_CLoopArgs), ctypes.POINTER(_CLoopOutcome)]
        library.cosim_loop_run.restype = ctypes.c_int
    except (OSError, AttributeError) as exc:
        return None, f"{path} cannot be loaded: {exc}"
    layout = (library.cosim_loop_abi_version(), library.cosim_loop_args_size(), library.cosim_loop_outcome_size())
    expected = (_COMPILED_ABI_VERSION, ctypes.sizeof(_CLoopArgs), ctypes.sizeof(_CLoopOutcome))
    if layout != expected:
        return None, (
            f"{path} has ABI version/struct sizes {layout}, this master expects {expected} "
            f"(rebuild it with: {COSIM_LOOP_BUILD_COMMAND})"
        )
    _COMPILED_LIBRARIES[path] = library
    return library, ""


class _CompiledLoop:
    """The arguments of ``cosim_loop_run`` for one :class:`ClosedLoop`: the
    functions, components and value blocks resolved once; the per-run series
    and records filled in by :meth:`run`."""

    def __init__(
        self,
        library: ctypes.CDLL,
        plant: FmuSlave,
        controller: FmuSlave,
        blocks: Mapping[str, ValueBlock],
        i_measured: int,
        i_rudder: int,
    ) -> None:
        self._run = library.cosim_loop_run
        self.args = _CLoopArgs()
        for field_name, slave in (("plant", plant), ("controller", controller)):
            fmu = getattr(self.args, field_name)
            fmu.component = slave.component_pointer.value
            for function_field, function in _COMPILED_FUNCTION_FIELDS:
                setattr(fmu, function_field, ctypes.cast(slave.raw_function(function), ctypes.c_void_p).value)
        # Value references as C arrays (kept alive here); the value buffers are
        # the blocks' own, so the Python side sees every value the loop exchanged.
        self._value_references: list[np.ndarray] = []
        self._blocks: list[tuple[ValueBlock, _CBlock]] = []
        for name in _COMPILED_BLOCKS:
            block, cblock = blocks[name], getattr(self.args, name)
            vr = np.array(block.value_references, dtype=np.uint32).reshape(-1)
            self._value_references.append(vr)
            cblock.vr = vr.ctypes.data
            cblock.values = block.array.ctypes.data
            cblock.len = block.size
            self._blocks.append((block, cblock))
        self.args.i_measured = i_measured
        self.args.i_rudder = i_rudder

    def run(
        self,
        n: int,
        t0: float,
        h: float,
        reference: np.ndarray,
        sea_state: np.ndarray,
        controller_sea_state: np.ndarray,
        records: Mapping[int, np.ndarray],
        int_inputs_set: bool,
    ) -> tuple[int, _CLoopOutcome]:
        """Call ``cosim_loop_run``; ``records`` maps ``id(block)`` to its record."""
        args = self.args
        series = (
            np.ascontiguousarray(reference, dtype=np.float64),
            np.ascontiguousarray(sea_state, dtype=np.int32),
            np.ascontiguousarray(controller_sea_state, dtype=np.int32),
        )
        if any(len(s) != n + 1 for s in series):
            raise ValueError(f"the per-step series must have {n + 1} elements")
        args.reference, args.sea_state, args.controller_sea_state = (s.ctypes.data for s in series)
        for block, cblock in self._blocks:
            record = records.get(id(block))
            if record is not None and block.size:
                if record.shape != (n + 1, block.size) or record.dtype != block.dtype or not record.flags.c_contiguous:
                    raise ValueError(f"record of {block.names} has the wrong shape or type")
                cblock.record = record.ctypes.data
            else:
                cblock.record = None
        args.t0, args.h, args.n = t0, h, n
        args.int_inputs_set = 1 if int_inputs_set else 0
        outcome = _CLoopOutcome()
        try:
            code = self._run(ctypes.byref(args), ctypes.byref(outcome))
        finally:
            # No pointer into this run's arrays outlives it.
            args.reference = args.sea_state = args.controller_sea_state = None
            for _, cblock in self._blocks:
                cblock.record = None
        return code, outcome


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


@dataclass
class CoSimResult:
    """Recorded samples of a run: ``time`` plus one column per interface variable.

    Columns are named ``plant.<variable>`` and ``controller.<variable>``
    (every output of each FMU and every input the master drives), in SI
    units as exchanged.  ``result["plant.heading"]`` returns a column.  With
    a swapped plant the ``plant.<variable>`` columns are the vendor's, in its
    units, and every mapped role is added as ``plant.<role>`` in canonical
    units (a vendor column whose name clashes with a role moves to
    ``plant.raw.<variable>``).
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


class ClosedLoop:
    """The plant and controller FMUs loaded, instantiated and wired.

    Use as a context manager; :meth:`run` may be called repeatedly, with an
    ``fmi2Reset`` / ``fmi3Reset`` of both instances before every run but the first.

    Attributes:
        loop: the stepping loop asked for (``"compiled"`` or ``"python"``).
        last_loop: the loop the last :meth:`run` used (None before the first).
        compiled_unavailable: why the compiled loop is not used ("" if it is).
    """

    def __init__(
        self,
        plant_fmu: str | Path | None = None,
        controller_fmu: str | Path | None = None,
        logging_on: bool = False,
        connection_map: ConnectionMap | str | Path | None = None,
        *,
        loop: str = "compiled",
    ) -> None:
        """Load and instantiate both FMUs (``.fmu`` files or extracted directories).

        Defaults: ``build/fmu/AuvHeadingPlant.fmu`` and ``build/fmu/AuvHeadingController.fmu``.
        ``connection_map``: how the plant's variables play the canonical roles
        (a :class:`~auvsim.connection_map.ConnectionMap` or the path of a map
        file); default: the identity map of ``AuvHeadingPlant``.  It is
        checked against the plant's modelDescription before anything runs.
        ``loop``: ``"compiled"`` (default) steps in ``libcosim_loop.so`` if the
        library is there and the map converts nothing, else in Python;
        ``"python"``: always the Python loop.  Both give bit-identical results.
        """
        if loop not in LOOPS:
            raise ValueError(f"loop must be one of {LOOPS}, got {loop!r}")
        self.loop: str = loop
        self.last_loop: str | None = None
        self.compiled_unavailable: str = ""
        self._compiled: _CompiledLoop | None = None
        self.connection_map: ConnectionMap = resolve_connection_map(connection_map)
        self.plant = FmuSlave(plant_fmu or plant_fmu_path(), "plant", logging_on)
        try:
            self.controller = FmuSlave(controller_fmu or controller_fmu_path(), "controller", logging_on)
        except BaseException:
            self.plant.close()
            raise
        try:
            self._wire()
            self._compiled = self._prepare_compiled_loop()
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

    def _prepare_compiled_loop(self) -> _CompiledLoop | None:
        """The compiled loop's arguments, or None (and :attr:`compiled_unavailable` says why)."""
        if self.loop != "compiled":
            self.compiled_unavailable = "the Python loop was asked for"
            return None
        if self._convert:
            # The compiled loop only copies the coupled values.
            self.compiled_unavailable = "the connection map converts the coupled signals"
            return None
        versions = (self.plant.fmi_version, self.controller.fmi_version)
        if versions != ("2.0", "2.0"):
            # Its Fmu struct holds fmi2 function pointers with their signatures.
            self.compiled_unavailable = (
                f"the compiled loop drives FMI 2.0 FMUs only (plant FMI {versions[0]}, controller FMI {versions[1]})"
            )
            return None
        library, reason = compiled_loop_library()
        if library is None:
            if os.environ.get(REQUIRE_COMPILED_LOOP_ENV, "") not in ("", "0"):
                raise RuntimeError(f"{REQUIRE_COMPILED_LOOP_ENV} is set but the compiled loop is unavailable: {reason}")
            self.compiled_unavailable = reason
            return None
        blocks = {
            "plant_out_real": self._p_out[0],
            "plant_out_integer": self._p_out[1],
            "plant_out_boolean": self._p_out[2],
            "controller_out_real": self._c_out[0],
            "controller_out_integer": self._c_out[1],
            "controller_out_boolean": self._c_out[2],
            "plant_in_real": self._p_in_real,
            "plant_in_integer": self._p_in_int,
            "controller_in_real": self._c_in_real,
            "controller_in_integer": self._c_in_int,
        }
        return _CompiledLoop(library, self.plant, self.controller, blocks, self._i_measured, self._i_rudder)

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
        n = experiment.n_steps()
        h = experiment.step_size
        t0 = experiment.start_time
        times = experiment.times()
        reference = reference_series(experiment.reference, times)
        sea_state = sea_state_series(experiment.sea_state, times)
        if not experiment.controller_knows_sea_state:
            controller_sea_state = np.full_like(sea_state, SEA_STATE_UNKNOWN)
        elif experiment.controller_sea_state is not None:
            controller_sea_state = sea_state_series(experiment.controller_sea_state, times)
        else:
            controller_sea_state = sea_state
        records = [np.empty((n + 1, b.size), dtype=b.dtype) for _, b in self._recorded]
        try:
            self._initialize(experiment, reference[0], int(sea_state[0]), int(controller_sea_state[0]))
            if self._compiled is not None:
                self.last_loop = "compiled"
                self._compiled_loop(n, t0, h, reference, sea_state, controller_sea_state, records)
            else:
                self.last_loop = "python"
                self._loop(n, t0, h, reference, sea_state, controller_sea_state, records)
        finally:
            for slave in (self.controller, self.plant):
                if slave.is_initialized:
                    try:
                        slave.terminate()
                    except FMICallException:
                        pass
        columns: dict[str, np.ndarray] = {}
        for (prefix, block), data in zip(self._recorded, records):
            for j, name in enumerate(block.names):
                column = data[:, j]
                columns[prefix + name] = column.astype(bool) if block.type_name == "Boolean" else column
        self.connection_map.check_headings(columns, times, PLANT_PREFIX)
        if not self.connection_map.is_identity:
            columns = self._add_canonical_columns(columns)
        return CoSimResult(time=times, columns=columns, step_size=h, connection_map=self.connection_map)

    def _add_canonical_columns(self, columns: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Add ``plant.<role>`` in canonical units for every mapped role (after the run, vectorized)."""
        cmap = self.connection_map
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

    def _initialize(
        self, experiment: Experiment, reference0: float, sea_state0: int, controller_sea_state0: int
    ) -> None:
        """Parameters, setupExperiment, initialization exchange, exitInitializationMode."""
        p, c = self.plant, self.controller
        cmap = self.connection_map
        settings = [
            (p, cmap.fixed_parameters),
            (p, cmap.translate_parameters(experiment.plant_parameters_if_declared, declared=p.variables)),
            (p, cmap.translate_parameters(experiment.plant_parameters)),
            (c, experiment.controller_parameters),
        ]
        for slave, values in settings:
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
    ) -> None:
        """The stepping loop (steps 1-6); everything it touches is resolved beforehand."""
        exchange = self._exchange
        recorded = [(rec, b.array) for rec, (_, b) in zip(records, self._recorded) if b.size]
        p_step, c_step = self.plant.step_function(h), self.controller.step_function(h)
        p_phase = f"plant {self.plant.api.do_step_name}"
        c_phase = f"controller {self.controller.api.do_step_name}"
        k = 0
        try:
            for k in range(n + 1):
                exchange(reference[k], sea_state[k], controller_sea_state[k])
                for rec, values in recorded:
                    rec[k] = values
                if k < n:
                    t = t0 + k * h
                    self._phase = c_phase
                    c_step(t)
                    self._phase = p_phase
                    p_step(t)
        except FMICallException as exc:
            raise CoSimulationError(f"{self._phase} failed at step {k} (t = {t0 + k * h:.6g} s): {exc}") from exc

    def _compiled_loop(
        self,
        n: int,
        t0: float,
        h: float,
        reference: np.ndarray,
        sea_state: np.ndarray,
        controller_sea_state: np.ndarray,
        records: list[np.ndarray],
    ) -> None:
        """:meth:`_loop` in ``libcosim_loop.so``: the same calls, values, records and errors."""
        assert self._compiled is not None
        by_block = {id(b): rec for rec, (_, b) in zip(records, self._recorded)}
        code, outcome = self._compiled.run(
            n, t0, h, reference, sea_state, controller_sea_state, by_block, self._int_inputs_set
        )
        self._int_inputs_set = bool(outcome.int_inputs_set)
        if code == _RUN_COMPLETED:
            return
        if code != _RUN_FAILED:
            raise RuntimeError(f"cosim_loop_run refused its arguments (code {code})")
        k = int(outcome.step)
        self._phase = _COMPILED_PHASES[outcome.phase]
        exc = FMICallException(function=_COMPILED_FUNCTIONS[outcome.function], status=outcome.status)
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
    *,
    loop: str = "compiled",
) -> CoSimResult:
    """Load both FMUs, run ``experiment`` once, terminate and free (in a finally block).

    ``connection_map``, ``loop``: see :class:`ClosedLoop` (default: identity
    on ``AuvHeadingPlant``, the compiled loop).
    """
    closed_loop = ClosedLoop(plant_fmu, controller_fmu, logging_on, connection_map, loop=loop)
    try:
        return closed_loop.run(experiment)
    finally:
        closed_loop.close()
