"""The compiled co-simulation engine (``cosim-engine``, ``libcosim_engine.so``)
behind the interface of :class:`auvsim.cosim.ClosedLoop`.

:class:`EngineLoop` opens both FMUs in the engine (it loads their binaries
itself, through their C symbols) and runs whole experiments there: reset,
parameters, initialization, every communication step, termination. The
engine couples the plant by its connection map, which it reads in the file
format of :mod:`auvsim.connection_map` (it checks the map against the plant,
derives the coupled roles and conversions, and translates the plant
parameters itself). Python only prepares the per-step series and the
canonical parameters and turns the engine's records into a
:class:`~auvsim.cosim.CoSimResult`. The coupling is the Python master's, call
for call, so the results are bit-identical to it; the Python master stays the
reference (``master="python"``).

Python reaches the engine through a C API and ctypes: nothing to build but
the Rust crate (``cargo build --release -p cosim-engine``, done by
``scripts/setup.sh``), no interpreter-specific extension module, and one C
call per run, whose few microseconds are nothing beside a run's milliseconds.
"""

from __future__ import annotations

import ctypes
import json
import os
import shutil
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from fmpy import extract

from .connection_map import ConnectionMap, ConnectionMapError, resolve_connection_map
from .cosim import (
    CoSimResult,
    CoSimulationError,
    Experiment,
    assemble_result,
    run_series,
)
from .paths import ENGINE_BUILD_COMMAND, controller_fmu_path, engine_library_path, plant_fmu_path

if TYPE_CHECKING:
    from .cosim import ClosedLoop

#: ``cosim_engine_abi_version()`` this module was written against.
ABI_VERSION = 3
_RUN_COMPLETED, _RUN_FAILED, _RUN_INVALID_ARGUMENTS = 0, 1, -1

#: The engine's recorded blocks (``master::BLOCKS``), in record order, with
#: the result prefix, the FMI type and the numpy type of each.
BLOCKS: tuple[tuple[str, str, str, type], ...] = (
    ("plant_in_real", "plant.", "Real", np.float64),
    ("plant_in_integer", "plant.", "Integer", np.int32),
    ("plant_out_real", "plant.", "Real", np.float64),
    ("plant_out_integer", "plant.", "Integer", np.int32),
    ("plant_out_boolean", "plant.", "Boolean", np.int32),
    ("controller_in_real", "controller.", "Real", np.float64),
    ("controller_in_integer", "controller.", "Integer", np.int32),
    ("controller_out_real", "controller.", "Real", np.float64),
    ("controller_out_integer", "controller.", "Integer", np.int32),
    ("controller_out_boolean", "controller.", "Boolean", np.int32),
)


#: Environment variable: a directory where every engine of this process
#: appends its FMUs' log lines to ``<pid>.log``.
LOG_DIR_ENV: str = "AUV_ENGINE_LOG_DIR"


class EngineUnavailable(RuntimeError):
    """The engine library is missing, cannot be loaded, or does not match."""


class _RunArgs(ctypes.Structure):
    _fields_ = [
        ("parameters_json", ctypes.c_char_p),
        ("start_time", ctypes.c_double),
        ("stop_time", ctypes.c_double),
        ("step_size", ctypes.c_double),
        ("steps", ctypes.c_size_t),
        ("record_stride", ctypes.c_size_t),
        ("reference", ctypes.c_void_p),
        ("sea_state", ctypes.c_void_p),
        ("controller_sea_state", ctypes.c_void_p),
        ("records", ctypes.c_void_p * len(BLOCKS)),
        ("progress", ctypes.c_void_p),
        ("measure", ctypes.c_int),
    ]


class _RunOutcome(ctypes.Structure):
    _fields_ = [
        ("phase", ctypes.c_int),
        ("step", ctypes.c_size_t),
        ("time", ctypes.c_double),
        ("status", ctypes.c_int),
        ("fmu_ns", ctypes.c_uint64),
        ("calls", ctypes.c_uint64),
    ]


_LIBRARIES: dict[Path, ctypes.CDLL] = {}


def engine_library() -> ctypes.CDLL:
    """The engine library (:func:`auvsim.paths.engine_library_path`), loaded
    once per process; :class:`EngineUnavailable` says why it cannot be used."""
    path = engine_library_path()
    library = _LIBRARIES.get(path)
    if library is not None:
        return library
    if not path.is_file():
        raise EngineUnavailable(f"{path} not found (build it with: {ENGINE_BUILD_COMMAND})")
    try:
        library = ctypes.CDLL(str(path))
        library.cosim_engine_abi_version.restype = ctypes.c_uint32
        library.cosim_engine_run_args_size.restype = ctypes.c_size_t
        library.cosim_engine_run_outcome_size.restype = ctypes.c_size_t
        library.cosim_engine_open.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_size_t]
        library.cosim_engine_open.restype = ctypes.c_void_p
        for name in ("cosim_engine_layout", "cosim_engine_message"):
            getattr(library, name).argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_size_t]
            getattr(library, name).restype = ctypes.c_size_t
        library.cosim_engine_run.argtypes = [ctypes.c_void_p, ctypes.POINTER(_RunArgs), ctypes.POINTER(_RunOutcome)]
        library.cosim_engine_run.restype = ctypes.c_int
        library.cosim_engine_close.argtypes = [ctypes.c_void_p]
        library.cosim_engine_close.restype = None
    except (OSError, AttributeError) as exc:
        raise EngineUnavailable(f"{path} cannot be loaded: {exc}") from exc
    layout = (
        library.cosim_engine_abi_version(),
        library.cosim_engine_run_args_size(),
        library.cosim_engine_run_outcome_size(),
    )
    expected = (ABI_VERSION, ctypes.sizeof(_RunArgs), ctypes.sizeof(_RunOutcome))
    if layout != expected:
        raise EngineUnavailable(
            f"{path} has ABI version/struct sizes {layout}, this module expects {expected} "
            f"(rebuild it with: {ENGINE_BUILD_COMMAND})"
        )
    _LIBRARIES[path] = library
    return library


def _text(function: ctypes._CFuncPtr, handle: int) -> str:
    """A string the engine writes into a caller's buffer (sized on the first call)."""
    size = function(handle, None, 0)
    buffer = ctypes.create_string_buffer(size + 1)
    function(handle, buffer, size + 1)
    return buffer.value.decode("utf-8", "replace")


def open_engine(config: Mapping[str, object]) -> int:
    """Open an engine from its configuration (``cosim_engine_open``) and
    return its handle; free it with ``engine_library().cosim_engine_close``.

    ``config``: ``plant`` and ``controller`` (``directory``,
    ``instance_name``, ``logging_on``), ``connection_map`` (the map document,
    :meth:`ConnectionMap.to_dict`, or the path of a map file, which the
    engine reads), ``connection_map_source`` (the file a document came from,
    for messages) and ``log_file``. A map the engine refuses (malformed, or
    not fitting the plant) raises :class:`ConnectionMapError`, other
    failures :class:`CoSimulationError`.
    """
    error = ctypes.create_string_buffer(4096)
    handle = engine_library().cosim_engine_open(json.dumps(config).encode(), error, len(error))
    if not handle:
        message = error.value.decode("utf-8", "replace")
        if message.startswith("connection map"):
            raise ConnectionMapError(f"the engine refused the connection map: {message}")
        raise CoSimulationError(f"the engine could not open the FMUs: {message}")
    return handle


def _parameters(values: Mapping[str, object]) -> list[list[object]]:
    """Parameters as the engine reads them: ``[[name, value], ...]`` in order."""
    return [[name, _json_value(value)] for name, value in values.items()]


def _json_value(value: object) -> bool | int | float:
    """A parameter value as JSON (numpy scalars included; bool before int)."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    raise TypeError(f"the engine sets numbers and booleans, got {value!r}")


class EngineLoop:
    """Plant and controller FMUs opened in the compiled engine; the interface
    of :class:`~auvsim.cosim.ClosedLoop` (``run``, ``close``, a context
    manager), the same results bit for bit.

    Attributes:
        measure: time the FMI calls of each run (:attr:`last_fmu_seconds`).
        last_fmu_seconds: seconds the last run spent inside FMI calls (with
            :attr:`measure`), else NaN.
        last_calls: FMI calls the last run made.
    """

    def __init__(
        self,
        plant_fmu: str | Path | None = None,
        controller_fmu: str | Path | None = None,
        logging_on: bool = False,
        connection_map: ConnectionMap | str | Path | None = None,
        log_file: str | Path | None = None,
    ) -> None:
        """Open both FMUs (``.fmu`` files or extracted directories) in the engine.

        ``log_file``: append every FMU log line there as it arrives (default:
        ``<pid>.log`` in the directory :data:`LOG_DIR_ENV` names, if set; a
        campaign's worker pool sets it, so the lines of a run that crashes
        its process survive it).
        """
        self._library = engine_library()
        if log_file is None and os.environ.get(LOG_DIR_ENV):
            log_file = Path(os.environ[LOG_DIR_ENV]) / f"{os.getpid()}.log"
        self.connection_map: ConnectionMap = resolve_connection_map(connection_map)
        self._tempdirs: list[Path] = []
        self._handle: int | None = None
        self.runs = 0
        self.measure = False
        self.last_fmu_seconds = float("nan")
        self.last_calls = 0
        try:
            plant_dir = self._directory(Path(plant_fmu or plant_fmu_path()))
            controller_dir = self._directory(Path(controller_fmu or controller_fmu_path()))
            source = self.connection_map.source
            config = {
                "plant": {"directory": str(plant_dir), "instance_name": "plant", "logging_on": logging_on},
                "controller": {
                    "directory": str(controller_dir),
                    "instance_name": "controller",
                    "logging_on": logging_on,
                },
                # The engine checks the map against the plant and couples by it.
                "connection_map": self.connection_map.to_dict(),
                "connection_map_source": str(source) if source is not None else None,
                "log_file": str(log_file) if log_file is not None else None,
            }
            handle = open_engine(config)
            self._handle = handle
            layout = json.loads(_text(self._library.cosim_engine_layout, handle))
            self._layout: list[tuple[str, str, type, tuple[str, ...]]] = [
                (prefix, type_name, dtype, tuple(layout[block])) for block, prefix, type_name, dtype in BLOCKS
            ]
        except BaseException:
            self.close()
            raise

    def _directory(self, fmu: Path) -> Path:
        """An extracted FMU directory (a ``.fmu`` file is extracted to a temporary one)."""
        if not fmu.exists():
            raise FileNotFoundError(f"FMU not found: {fmu}")
        if fmu.is_dir():
            return fmu.resolve()
        tempdir = Path(tempfile.mkdtemp(prefix=f"{fmu.stem}-engine-"))
        self._tempdirs.append(tempdir)
        return Path(extract(str(fmu), unzipdir=str(tempdir))).resolve()

    def run(self, experiment: Experiment, progress: ctypes.c_double | None = None) -> CoSimResult:
        """Co-simulate ``experiment`` and return the recorded samples.

        ``progress``: a ``c_double`` (e.g. in shared memory) where the engine
        writes the communication time before each step.
        """
        if self._handle is None:
            raise CoSimulationError("the engine is closed")
        self.runs += 1
        series = run_series(experiment)
        n = series.steps
        # Canonical names: the engine applies the map's fixed parameters and
        # translates the plant's (cosim.parameter_groups, natively).
        parameters = json.dumps(
            {
                "plant_if_declared": _parameters(experiment.plant_parameters_if_declared),
                "plant": _parameters(experiment.plant_parameters),
                "controller": _parameters(experiment.controller_parameters),
            }
        )
        records = [np.empty((series.records, len(names)), dtype=dtype) for _, _, dtype, names in self._layout]
        args = _RunArgs()
        args.parameters_json = parameters.encode()
        args.start_time = experiment.start_time
        args.stop_time = experiment.stop_time
        args.step_size = experiment.step_size
        args.steps = n
        args.record_stride = series.record_stride
        reference = np.ascontiguousarray(series.reference, dtype=np.float64)
        sea_state = np.ascontiguousarray(series.sea_state, dtype=np.int32)
        controller_sea_state = np.ascontiguousarray(series.controller_sea_state, dtype=np.int32)
        args.reference = reference.ctypes.data
        args.sea_state = sea_state.ctypes.data
        args.controller_sea_state = controller_sea_state.ctypes.data
        for i, record in enumerate(records):
            args.records[i] = record.ctypes.data if record.size else None
        args.progress = ctypes.addressof(progress) if progress is not None else None
        args.measure = 1 if self.measure else 0
        outcome = _RunOutcome()
        code = self._library.cosim_engine_run(self._handle, ctypes.byref(args), ctypes.byref(outcome))
        self.last_calls = int(outcome.calls)
        self.last_fmu_seconds = outcome.fmu_ns * 1e-9 if self.measure else float("nan")
        if code != _RUN_COMPLETED:
            message = _text(self._library.cosim_engine_message, self._handle)
            if code == _RUN_INVALID_ARGUMENTS:
                raise ValueError(f"the engine refused the run: {message}")
            raise CoSimulationError(message, time=float(outcome.time), step=int(outcome.step))
        blocks = [
            (prefix, type_name, names, data) for (prefix, type_name, _, names), data in zip(self._layout, records)
        ]
        return assemble_result(blocks, series.recorded_times, experiment.step_size, self.connection_map)

    def close(self) -> None:
        """Free both instances, unload the FMUs, delete the extractions."""
        handle, self._handle = self._handle, None
        if handle is not None:
            self._library.cosim_engine_close(handle)
        for tempdir in self._tempdirs:
            shutil.rmtree(tempdir, ignore_errors=True)
        self._tempdirs = []

    def __enter__(self) -> "EngineLoop":
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def open_master(
    master: str,
    plant_fmu: str | Path | None = None,
    controller_fmu: str | Path | None = None,
    logging_on: bool = False,
    connection_map: ConnectionMap | str | Path | None = None,
) -> "EngineLoop | ClosedLoop":
    """The master called ``master``: ``"engine"`` (:class:`EngineLoop`) or
    ``"python"`` (:class:`~auvsim.cosim.ClosedLoop`, the reference)."""
    from .cosim import ClosedLoop

    if master == "engine":
        return EngineLoop(plant_fmu, controller_fmu, logging_on, connection_map)
    if master == "python":
        return ClosedLoop(plant_fmu, controller_fmu, logging_on, connection_map)
    raise ValueError(f"master must be one of {MASTERS}, got {master!r}")


#: The masters a campaign can run on; the first is the default.
MASTERS: tuple[str, ...] = ("engine", "python")


__all__ = ["MASTERS", "EngineLoop", "EngineUnavailable", "engine_library", "open_engine", "open_master"]
