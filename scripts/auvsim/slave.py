"""One FMI 2.0 co-simulation instance, addressed by variable name.

:class:`FmuSlave` wraps :class:`fmpy.fmi2.FMU2Slave`: it reads the
modelDescription, extracts the ``.fmu`` (or uses an already extracted
directory), loads the binary, instantiates it, and offers typed access by
variable name (the declared type decides between ``fmi2SetReal``,
``fmi2SetInteger``, ``fmi2SetBoolean`` and ``fmi2SetString``).  Value
references always come from the modelDescription, never from constants.

:class:`ValueBlock` is the hot-loop counterpart: a fixed list of variables of
one type with their value references and a value buffer resolved once, so a
co-simulation step makes one FMI call per block and no dictionary look-ups.
Its calls, and :meth:`FmuSlave.raw_function`'s, go to the C function of the
library FMPy loaded with every argument pre-built and the status checked
inline (as FMPy's wrapper does: above ``fmi2Warning`` raises
``FMICallException``), which takes FMPy's two Python frames and ctypes'
argument conversion out of the loop.
"""

from __future__ import annotations

import contextlib
import ctypes
import shutil
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Callable, Union

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2Boolean,
    fmi2False,
    fmi2Integer,
    fmi2Real,
    fmi2True,
    fmi2ValueReference,
    fmi2Warning,
)
from fmpy.fmi1 import FMICallException
from fmpy.model_description import ModelDescription, ScalarVariable

#: A value that can be assigned to a parameter, start value or input.
ScalarValue = Union[float, int, bool, str]

#: FMI 2.0 types handled by :class:`ValueBlock`, and their ctypes / numpy types.
_BLOCK_TYPES: dict[str, tuple[type, type]] = {
    "Real": (fmi2Real, np.float64),
    "Integer": (fmi2Integer, np.int32),
    "Enumeration": (fmi2Integer, np.int32),
    "Boolean": (fmi2Boolean, np.int32),
}


class FmuSlave:
    """A loaded and instantiated FMI 2.0 co-simulation FMU.

    Life cycle: ``__init__`` (extract, load, ``fmi2Instantiate``) ->
    :meth:`set_values` (parameters, start values) -> :meth:`setup_experiment`
    -> :meth:`enter_initialization_mode` -> :meth:`exit_initialization_mode`
    -> ``fmi2DoStep`` ... -> :meth:`terminate` -> (:meth:`reset` and again, or)
    :meth:`close` (``fmi2FreeInstance``, unload, delete the extraction).
    """

    def __init__(
        self,
        fmu: str | Path,
        instance_name: str | None = None,
        logging_on: bool = False,
        fmi_call_logger: Callable[[str], None] | None = None,
    ) -> None:
        """Extract (if ``fmu`` is a ``.fmu`` file), load and instantiate.

        Parameters:
            fmu: path of a ``.fmu`` file or of an extracted FMU directory.
            instance_name: the ``instanceName`` (default: the modelIdentifier).
            logging_on: the ``loggingOn`` argument of ``fmi2Instantiate``.
            fmi_call_logger: FMPy call logger, for debugging: it sees the calls made
                through FMPy's methods, not those of :class:`ValueBlock` or
                :meth:`raw_function` (the co-simulation loop's).
        """
        path = Path(fmu)
        if not path.exists():
            raise FileNotFoundError(f"FMU not found: {path}")
        self.path: Path = path
        self.model_description: ModelDescription = read_model_description(str(path))
        if self.model_description.fmiVersion != "2.0":
            raise ValueError(f"{path}: FMI version {self.model_description.fmiVersion}, expected 2.0")
        if self.model_description.coSimulation is None:
            raise ValueError(f"{path}: the FMU does not support co-simulation")
        self.model_identifier: str = self.model_description.coSimulation.modelIdentifier
        self.variables: dict[str, ScalarVariable] = {v.name: v for v in self.model_description.modelVariables}
        self._tempdir: Path | None = None
        if path.is_dir():
            unzipdir = path
        else:
            self._tempdir = Path(tempfile.mkdtemp(prefix=f"{self.model_identifier}-"))
            unzipdir = Path(extract(str(path), unzipdir=self._tempdir))
        self.unzipdir: Path = unzipdir
        self.fmu: FMU2Slave | None = None
        self._state = "loaded"
        try:
            self.fmu = FMU2Slave(
                guid=self.model_description.guid,
                unzipDirectory=str(unzipdir),
                modelIdentifier=self.model_identifier,
                instanceName=instance_name or self.model_identifier,
                fmiCallLogger=fmi_call_logger,
            )
            self.fmu.instantiate(loggingOn=logging_on)
            self._state = "instantiated"
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ lookup

    def variable(self, name: str) -> ScalarVariable:
        """Return the declared variable ``name``; ``KeyError`` lists the known names."""
        try:
            return self.variables[name]
        except KeyError:
            known = ", ".join(sorted(self.variables))
            raise KeyError(f"{self.model_identifier} has no variable {name!r}; known: {known}") from None

    def names(self, causality: str, types: Iterable[str] | None = None) -> list[str]:
        """Names with the given causality (in modelDescription order), optionally filtered by type."""
        wanted = set(types) if types is not None else None
        return [
            v.name
            for v in self.model_description.modelVariables
            if v.causality == causality and (wanted is None or v.type in wanted)
        ]

    # ------------------------------------------------------- typed get and set

    def set_values(self, values: Mapping[str, ScalarValue]) -> None:
        """Set variables by name, each with the setter of its declared type.

        One FMI call per type.  Raises ``KeyError`` for an unknown name and
        ``TypeError`` for a value that does not fit the declared type.
        """
        grouped: dict[str, tuple[list[int], list[ScalarValue]]] = {}
        for name, value in values.items():
            var = self.variable(name)
            kind = "Integer" if var.type == "Enumeration" else var.type
            if kind == "Real":
                converted: ScalarValue = float(value)
            elif kind == "Integer":
                if isinstance(value, float) and not value.is_integer():
                    raise TypeError(f"{name} is an Integer, got {value!r}")
                converted = int(value)
            elif kind == "Boolean":
                converted = fmi2True if bool(value) else fmi2False
            elif kind == "String":
                converted = str(value)
            else:
                raise TypeError(f"{name}: unsupported type {var.type}")
            vrs, vals = grouped.setdefault(kind, ([], []))
            vrs.append(var.valueReference)
            vals.append(converted)
        fmu = self._require_fmu()
        setters = {
            "Real": fmu.setReal,
            "Integer": fmu.setInteger,
            "Boolean": fmu.setBoolean,
            "String": fmu.setString,
        }
        for kind, (vrs, vals) in grouped.items():
            setters[kind](vrs, vals)

    def get_values(self, names: Sequence[str]) -> dict[str, ScalarValue]:
        """Read variables by name with the getter of their declared type."""
        fmu = self._require_fmu()
        out: dict[str, ScalarValue] = {}
        for name in names:
            var = self.variable(name)
            vr = [var.valueReference]
            if var.type == "Real":
                out[name] = fmu.getReal(vr)[0]
            elif var.type in ("Integer", "Enumeration"):
                out[name] = fmu.getInteger(vr)[0]
            elif var.type == "Boolean":
                out[name] = bool(fmu.getBoolean(vr)[0])
            else:
                raw = fmu.getString(vr)[0]
                out[name] = raw.decode("utf-8") if isinstance(raw, bytes) else raw
        return out

    def raw_function(self, name: str) -> ctypes._CFuncPtr:
        """The C function ``name`` of the loaded binary as a fresh ctypes
        object without argument types (pass ctypes objects) returning the
        ``fmi2Status`` as an int. FMPy's own function objects keep their
        argument types."""
        function = self._require_fmu().dll[name]
        function.restype = ctypes.c_int
        return function

    @property
    def component_pointer(self) -> ctypes.c_void_p:
        """The instance's ``fmi2Component`` as a ctypes pointer (for :meth:`raw_function`)."""
        return ctypes.c_void_p(self._require_fmu().component)

    def block(self, names: Sequence[str], type_name: str) -> "ValueBlock":
        """A pre-resolved :class:`ValueBlock` for ``names``, all of declared type ``type_name``."""
        return ValueBlock(self, names, type_name)

    # ------------------------------------------------------------- life cycle

    def setup_experiment(self, start_time: float, stop_time: float | None) -> None:
        """``fmi2SetupExperiment`` (no tolerance; ``stop_time`` None: not defined)."""
        self._require_fmu().setupExperiment(startTime=start_time, stopTime=stop_time)

    def enter_initialization_mode(self) -> None:
        """``fmi2EnterInitializationMode``."""
        self._require_fmu().enterInitializationMode()
        self._state = "initialization"

    def exit_initialization_mode(self) -> None:
        """``fmi2ExitInitializationMode``; the instance can step afterwards."""
        self._require_fmu().exitInitializationMode()
        self._state = "stepping"

    @property
    def is_initialized(self) -> bool:
        """True between ``fmi2EnterInitializationMode`` and ``fmi2Terminate``."""
        return self._state in ("initialization", "stepping")

    def terminate(self) -> None:
        """``fmi2Terminate``."""
        self._require_fmu().terminate()
        self._state = "terminated"

    def reset(self) -> None:
        """``fmi2Reset``: back to the Instantiated state with the start values."""
        self._require_fmu().reset()
        self._state = "instantiated"

    def close(self) -> None:
        """Terminate if needed, free the instance, unload, delete the extraction.

        Safe to call more than once and after a failure; errors while
        terminating do not prevent freeing.
        """
        fmu, self.fmu = self.fmu, None
        try:
            if fmu is not None:
                try:
                    if self._state in ("initialization", "stepping"):
                        with contextlib.suppress(Exception):
                            fmu.terminate()
                finally:
                    if self._state != "loaded":
                        fmu.freeInstance()  # fmi2FreeInstance + unload the library
                    else:
                        fmu.freeLibrary()
        finally:
            self._state = "closed"
            if self._tempdir is not None:
                shutil.rmtree(self._tempdir, ignore_errors=True)
                self._tempdir = None

    def __enter__(self) -> "FmuSlave":
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def _require_fmu(self) -> FMU2Slave:
        if self.fmu is None:
            raise RuntimeError(f"{self.model_identifier}: instance is closed")
        return self.fmu


class ValueBlock:
    """Variables of one FMI type with value references and a buffer resolved once.

    ``array`` is a numpy view of the ctypes value buffer: write inputs into it
    and call :meth:`put`, or call :meth:`get` and read outputs from it.  Each
    call is one ``fmi2Get*``/``fmi2Set*`` C call (:meth:`FmuSlave.raw_function`),
    status checked as FMPy does: ``FMICallException`` above ``fmi2Warning``.
    """

    def __init__(self, slave: FmuSlave, names: Sequence[str], type_name: str) -> None:
        if type_name not in _BLOCK_TYPES:
            raise ValueError(f"unsupported block type {type_name}")
        for name in names:
            declared = slave.variable(name).type
            if declared != type_name:
                raise TypeError(f"{slave.model_identifier}.{name} is declared {declared}, expected {type_name}")
        slave._require_fmu()  # a closed slave cannot have value blocks
        ctype, dtype = _BLOCK_TYPES[type_name]
        self.names: tuple[str, ...] = tuple(names)
        self.type_name: str = type_name
        self.dtype: type = dtype
        self.size: int = len(self.names)
        self.value_references: tuple[int, ...] = tuple(slave.variable(n).valueReference for n in names)
        self._vr = (fmi2ValueReference * max(self.size, 1))(*self.value_references)
        self._buffer = (ctype * max(self.size, 1))()
        self.array: np.ndarray = np.ctypeslib.as_array(self._buffer)[: self.size]
        self._component = slave.component_pointer
        self._count = ctypes.c_size_t(self.size)
        prefix = {"Real": "Real", "Boolean": "Boolean"}.get(type_name, "Integer")
        self._get_name, self._set_name = f"fmi2Get{prefix}", f"fmi2Set{prefix}"
        self._get_fn, self._set_fn = slave.raw_function(self._get_name), slave.raw_function(self._set_name)

    def index(self, name: str) -> int:
        """Position of ``name`` in :attr:`array`."""
        return self.names.index(name)

    def get(self) -> None:
        """Read all variables of the block into :attr:`array`."""
        if self.size:
            status = self._get_fn(self._component, self._vr, self._count, self._buffer)
            if status > fmi2Warning:
                raise FMICallException(function=self._get_name, status=status)

    def put(self) -> None:
        """Write :attr:`array` to all variables of the block."""
        if self.size:
            status = self._set_fn(self._component, self._vr, self._count, self._buffer)
            if status > fmi2Warning:
                raise FMICallException(function=self._set_name, status=status)


__all__ = ["FmuSlave", "ScalarValue", "ValueBlock"]
