"""One FMI 2.0 or FMI 3.0 co-simulation instance, addressed by variable name.

:class:`FmuSlave` wraps :class:`fmpy.fmi2.FMU2Slave` or
:class:`fmpy.fmi3.FMU3Slave`, whichever the modelDescription's ``fmiVersion``
asks for: it reads the modelDescription, extracts the ``.fmu`` (or uses an
already extracted directory), loads the binary, instantiates it, and offers
typed access by variable name (the declared type decides the accessor: FMI 2.0
``fmi2SetReal``, ``fmi2SetInteger``, ``fmi2SetBoolean``, ``fmi2SetString``;
FMI 3.0 ``Float64`` -> ``fmi3SetFloat64``, ``Int32`` -> ``fmi3SetInt32``,
``Enumeration`` -> ``fmi3SetInt64``, ``Boolean`` -> ``fmi3SetBoolean``; an
FMI 3.0 array variable takes and gives a sequence of values).  Value
references always come from the modelDescription, never from constants.
What differs between the versions is one :class:`~auvsim.fmi_api.FmiApi`
table (:attr:`FmuSlave.api`); everything else is this one class.

:class:`ValueBlock` is the hot-loop counterpart: a fixed list of scalar
variables of one kind (``Real``, ``Integer``, ``Boolean``: the FMI 2.0 type
names, which also cover FMI 3.0 ``Float64``, ``Int32`` with ``Enumeration``,
``Boolean``) with their value references and a value buffer resolved once, so
a co-simulation step makes one FMI call per block and accessor and no
dictionary look-ups.  :meth:`FmuSlave.step_function` is the hot-loop doStep.
Their calls, and :meth:`FmuSlave.raw_function`'s, go to the C function of the
library FMPy loaded with every argument pre-built and the status checked
inline (as FMPy's wrapper does: above a warning raises ``FMICallException``),
which takes FMPy's two Python frames and ctypes' argument conversion out of
the loop.
"""

from __future__ import annotations

import contextlib
import ctypes
import math
import shutil
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, Callable, Union

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2ValueReference
from fmpy.model_description import ModelDescription, ScalarVariable

from .fmi_api import KINDS, Accessor, FmiApi, SimulationTerminated, StepFunction, api_for, kind_of

#: A value that can be assigned to a parameter, start value or input.
ScalarValue = Union[float, int, bool, str]

#: A value of a scalar or of an FMI 3.0 array variable (its elements, row-major).
Value = Union[ScalarValue, Sequence[ScalarValue]]

#: The kinds a :class:`ValueBlock` handles.
_BLOCK_KINDS: tuple[str, ...] = ("Real", "Integer", "Boolean")


def element_count(variable: ScalarVariable) -> int:
    """Number of values of ``variable``: 1 for a scalar, the product of the dimensions for an array."""
    return math.prod(variable.shape) if getattr(variable, "shape", None) else 1


class FmuSlave:
    """A loaded and instantiated FMI 2.0 or FMI 3.0 co-simulation FMU.

    Life cycle: ``__init__`` (extract, load, instantiate) ->
    :meth:`set_values` (parameters, start values) -> :meth:`setup_experiment`
    -> :meth:`enter_initialization_mode` -> :meth:`exit_initialization_mode`
    -> :meth:`do_step` (or :meth:`step_function`) ... -> :meth:`terminate` ->
    (:meth:`reset` and again, or) :meth:`close` (free the instance, unload,
    delete the extraction).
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
            fmu: path of a ``.fmu`` file or of an extracted FMU directory
                (FMI 2.0 or 3.0, co-simulation).
            instance_name: the ``instanceName`` (default: the modelIdentifier).
            logging_on: the ``loggingOn`` argument of the instantiation.
            fmi_call_logger: FMPy call logger, for debugging: it sees the calls made
                through FMPy's methods, not those of :class:`ValueBlock`,
                :meth:`step_function` or :meth:`raw_function` (the co-simulation loop's).
        """
        path = Path(fmu)
        if not path.exists():
            raise FileNotFoundError(f"FMU not found: {path}")
        self.path: Path = path
        self.model_description: ModelDescription = read_model_description(str(path))
        try:
            #: The version-specific calls.
            self.api: FmiApi = api_for(self.model_description.fmiVersion)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None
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
        self.fmu: Any | None = None
        self._state = "loaded"
        self._experiment: tuple[float, float | None, float | None] = (0.0, None, None)
        try:
            self.fmu = self.api.create(
                self.model_description,
                unzipdir,
                self.model_identifier,
                instance_name or self.model_identifier,
                fmi_call_logger,
            )
            self.api.instantiate(self.fmu, logging_on)
            self._state = "instantiated"
        except BaseException:
            self.close()
            raise

    @property
    def fmi_version(self) -> str:
        """The modelDescription's ``fmiVersion`` (``"2.0"`` or ``"3.0"``)."""
        return self.api.version

    # ------------------------------------------------------------------ lookup

    def variable(self, name: str) -> ScalarVariable:
        """Return the declared variable ``name``; ``KeyError`` lists the known names."""
        try:
            return self.variables[name]
        except KeyError:
            known = ", ".join(sorted(self.variables))
            raise KeyError(f"{self.model_identifier} has no variable {name!r}; known: {known}") from None

    def names(self, causality: str, types: Iterable[str] | None = None) -> list[str]:
        """Names with the given causality (in modelDescription order), optionally
        filtered by type: a declared type (``Float64``, ``Enumeration``, ...) or
        a kind (``Real``, ``Integer``, ``Boolean``, ``String``, see
        :func:`auvsim.fmi_api.kind_of`)."""
        wanted = set(types) if types is not None else None
        return [
            v.name
            for v in self.model_description.modelVariables
            if v.causality == causality and (wanted is None or v.type in wanted or kind_of(v.type) in wanted)
        ]

    def enumeration_items(self, name: str) -> dict[str, int]:
        """Item name -> value of the enumeration type of variable ``name``
        (its ``declaredType`` in the modelDescription's TypeDefinitions);
        ``TypeError`` if the variable is not declared with an enumeration type."""
        var = self.variable(name)
        declared = getattr(var, "declaredType", None)
        if var.type != "Enumeration" or declared is None or not declared.items:
            raise TypeError(f"{self.model_identifier}.{name} is {var.type}, not an enumeration with items")
        return {item.name: int(item.value) for item in declared.items}

    # ------------------------------------------------------- typed get and set

    def _encode(self, name: str, var: ScalarVariable, kind: str, value: ScalarValue) -> ScalarValue:
        """``value`` as the setter of ``kind`` takes it (an enumeration also takes an item name)."""
        if kind == "Real":
            if isinstance(value, str):
                raise TypeError(f"{name} is a {var.type}, got {value!r}")
            return float(value)
        if kind == "Integer":
            if isinstance(value, str) and var.type == "Enumeration":
                items = self.enumeration_items(name)
                if value not in items:
                    raise ValueError(f"{name}: no item {value!r}; items: {', '.join(items)}")
                return items[value]
            if isinstance(value, str) or (isinstance(value, float) and not value.is_integer()):
                raise TypeError(f"{name} is an {var.type}, got {value!r}")
            return int(value)
        if kind == "Boolean":
            return self.api.encode_boolean(bool(value))
        return str(value)

    def set_values(self, values: Mapping[str, Value]) -> None:
        """Set variables by name, each with the setter of its declared type.

        An array variable (FMI 3.0) takes a sequence with one value per
        element; an enumeration also takes an item name.  One FMI call per
        type.  Raises ``KeyError`` for an unknown name and ``TypeError`` for a
        value that does not fit the declared type or shape.
        """
        grouped: dict[str, tuple[Accessor, list[int], list[ScalarValue]]] = {}
        for name, value in values.items():
            var = self.variable(name)
            accessor = self.api.accessor(var.type, name)
            count = element_count(var)
            if getattr(var, "shape", None):
                if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
                    raise TypeError(f"{name} is an array of {count} {var.type} values, got {value!r}")
                elements = list(value)
                if len(elements) != count:
                    raise TypeError(f"{name} is an array of {count} {var.type} values, got {len(elements)}")
            elif isinstance(value, (Sequence, np.ndarray)) and not isinstance(value, str):
                raise TypeError(f"{name} is a scalar {var.type}, got a sequence")
            else:
                elements = [value]
            _, vrs, vals = grouped.setdefault(accessor.suffix, (accessor, [], []))
            vrs.append(var.valueReference)
            vals.extend(self._encode(name, var, accessor.kind, v) for v in elements)
        fmu = self._require_fmu()
        for accessor, vrs, vals in grouped.values():
            getattr(fmu, f"set{accessor.suffix}")(vrs, vals)

    def get_values(self, names: Sequence[str]) -> dict[str, Value]:
        """Read variables by name with the getter of their declared type
        (an array variable gives a list of its elements)."""
        fmu = self._require_fmu()
        out: dict[str, Value] = {}
        for name in names:
            var = self.variable(name)
            accessor = self.api.accessor(var.type, name)
            raw = self.api.read(fmu, accessor, [var.valueReference], element_count(var))
            if accessor.kind == "Boolean":
                values: list[ScalarValue] = [bool(v) for v in raw]
            elif accessor.kind == "String":
                values = [v.decode("utf-8") if isinstance(v, bytes) else v for v in raw]
            else:
                values = raw
            out[name] = values if getattr(var, "shape", None) else values[0]
        return out

    def raw_function(self, name: str) -> ctypes._CFuncPtr:
        """The C function ``name`` of the loaded binary as a fresh ctypes
        object without argument types (pass ctypes objects) returning the
        status as an int. FMPy's own function objects keep their
        argument types."""
        function = self._require_fmu().dll[name]
        function.restype = ctypes.c_int
        return function

    @property
    def component_pointer(self) -> ctypes.c_void_p:
        """The instance (``fmi2Component`` / ``fmi3Instance``) as a ctypes pointer (for :meth:`raw_function`)."""
        return ctypes.c_void_p(self._require_fmu().component)

    def block(self, names: Sequence[str], type_name: str) -> "ValueBlock":
        """A pre-resolved :class:`ValueBlock` for ``names``, all of kind (or declared type) ``type_name``."""
        return ValueBlock(self, names, type_name)

    def step_function(self, step_size: float) -> StepFunction:
        """The hot-loop doStep: ``step(t)`` calls the C ``doStep`` from ``t``
        with ``step_size`` (``noSetFMUStatePriorToCurrentPoint`` true), raises
        ``FMICallException`` above a warning and
        :class:`~auvsim.fmi_api.SimulationTerminated` when an FMI 3.0 FMU sets
        ``terminateSimulation``."""
        return self.api.step_function(self.raw_function(self.api.do_step_name), self.component_pointer, step_size)

    def do_step(self, time: float, step_size: float) -> None:
        """One communication step from ``time`` (see :meth:`step_function`)."""
        self.step_function(step_size)(time)

    # ------------------------------------------------------------- life cycle

    def setup_experiment(self, start_time: float, stop_time: float | None, tolerance: float | None = None) -> None:
        """The experiment: ``fmi2SetupExperiment`` now (FMI 2.0), or kept for
        ``fmi3EnterInitializationMode`` (FMI 3.0); ``stop_time`` and
        ``tolerance`` None: not defined."""
        fmu = self._require_fmu()
        self._experiment = (start_time, stop_time, tolerance)
        self.api.setup_experiment(fmu, start_time, stop_time, tolerance)

    def enter_initialization_mode(self) -> None:
        """Enter Initialization Mode (FMI 3.0: with the experiment of :meth:`setup_experiment`)."""
        self.api.enter_initialization_mode(self._require_fmu(), *self._experiment)
        self._state = "initialization"

    def exit_initialization_mode(self) -> None:
        """Exit Initialization Mode; the instance can step afterwards."""
        self._require_fmu().exitInitializationMode()
        self._state = "stepping"

    @property
    def is_initialized(self) -> bool:
        """True between entering Initialization Mode and terminating."""
        return self._state in ("initialization", "stepping")

    def terminate(self) -> None:
        """``fmi2Terminate`` / ``fmi3Terminate``."""
        self._require_fmu().terminate()
        self._state = "terminated"

    def reset(self) -> None:
        """``fmi2Reset`` / ``fmi3Reset``: back to the Instantiated state with the start values."""
        self._require_fmu().reset()
        self._state = "instantiated"
        self._experiment = (0.0, None, None)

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
                        fmu.freeInstance()  # free the instance + unload the library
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

    def _require_fmu(self) -> Any:
        if self.fmu is None:
            raise RuntimeError(f"{self.model_identifier}: instance is closed")
        return self.fmu


class _Segment:
    """The variables of a block that share one C getter/setter: their value
    references, buffer and pre-built arguments."""

    def __init__(self, slave: FmuSlave, accessor: Accessor, positions: list[int], vrs: list[int]) -> None:
        api = slave.api
        self.positions = np.array(positions, dtype=np.intp)
        self.vr = (fmi2ValueReference * len(vrs))(*vrs)
        self.buffer = (accessor.ctype * len(vrs))()
        self.view: np.ndarray = np.ctypeslib.as_array(self.buffer)
        count = ctypes.c_size_t(len(vrs))
        extra = (count,) if api.passes_value_count else ()
        self.args = (slave.component_pointer, self.vr, count, self.buffer, *extra)
        self.get_name = f"{api.prefix}Get{accessor.suffix}"
        self.set_name = f"{api.prefix}Set{accessor.suffix}"
        self.get_fn = slave.raw_function(self.get_name)
        self.set_fn = slave.raw_function(self.set_name)


class ValueBlock:
    """Scalar variables of one kind with value references and buffers resolved once.

    ``array`` is a numpy array of the values (dtype :attr:`dtype`): write
    inputs into it and call :meth:`put`, or call :meth:`get` and read outputs
    from it.  When the whole block has one accessor of the block's C type (all
    FMI 2.0 blocks; FMI 3.0 ``Float64``, ``Int32``, ``Boolean``) ``array`` is
    a view of the ctypes buffer and each call is one ``Get``/``Set`` C call
    (:meth:`FmuSlave.raw_function`).  An FMI 3.0 ``Integer`` block with
    enumerations makes one ``fmi3GetInt32`` and one ``fmi3GetInt64`` call and
    copies between the buffers and ``array``.  Status checked as FMPy does:
    ``FMICallException`` above a warning.
    """

    def __init__(self, slave: FmuSlave, names: Sequence[str], type_name: str) -> None:
        api = slave.api
        kind = kind_of(type_name)
        if kind not in _BLOCK_KINDS:
            raise ValueError(f"unsupported block type {type_name} (kinds: {', '.join(KINDS[:3])})")
        exact = type_name not in KINDS  # a declared type: only that one
        groups: dict[str, tuple[Accessor, list[int], list[int]]] = {}
        for position, name in enumerate(names):
            var = slave.variable(name)
            declared = var.type
            if (exact and declared != type_name) or (not exact and kind_of(declared) != kind):
                raise TypeError(f"{slave.model_identifier}.{name} is declared {declared}, expected {type_name}")
            if element_count(var) != 1 or getattr(var, "shape", None):
                raise TypeError(f"{slave.model_identifier}.{name} is an array; value blocks hold scalars")
            accessor = api.accessor(declared, name)
            _, positions, vrs = groups.setdefault(accessor.suffix, (accessor, [], []))
            positions.append(position)
            vrs.append(var.valueReference)
        slave._require_fmu()  # a closed slave cannot have value blocks
        self.names: tuple[str, ...] = tuple(names)
        self.type_name: str = type_name
        self.dtype: type = api.kind_dtype(kind).type
        self.size: int = len(self.names)
        self.value_references: tuple[int, ...] = tuple(slave.variable(n).valueReference for n in names)
        #: One per C getter/setter, in order of first appearance.
        self._segments = [_Segment(slave, a, p, v) for a, p, v in groups.values()]
        self._component = slave.component_pointer
        #: The only segment when ``array`` is its buffer (one C call, no copy):
        #: every FMI 2.0 block, and the buffers the compiled loop writes through.
        self._direct: _Segment | None = None
        if len(self._segments) == 1 and self._segments[0].view.dtype == np.dtype(self.dtype):
            self._direct = self._segments[0]
            self.array: np.ndarray = self._direct.view
        else:
            self.array = np.zeros(self.size, dtype=self.dtype)
        self._warning = api.warning

    def index(self, name: str) -> int:
        """Position of ``name`` in :attr:`array`."""
        return self.names.index(name)

    def get(self) -> None:
        """Read all variables of the block into :attr:`array`."""
        direct = self._direct
        if direct is not None:
            status = direct.get_fn(*direct.args)
            if status > self._warning:
                raise FMICallException(function=direct.get_name, status=status)
            return
        for segment in self._segments:
            status = segment.get_fn(*segment.args)
            if status > self._warning:
                raise FMICallException(function=segment.get_name, status=status)
            self.array[segment.positions] = segment.view

    def put(self) -> None:
        """Write :attr:`array` to all variables of the block."""
        direct = self._direct
        if direct is not None:
            status = direct.set_fn(*direct.args)
            if status > self._warning:
                raise FMICallException(function=direct.set_name, status=status)
            return
        for segment in self._segments:
            segment.view[:] = self.array[segment.positions]
            status = segment.set_fn(*segment.args)
            if status > self._warning:
                raise FMICallException(function=segment.set_name, status=status)


__all__ = [
    "FmuSlave",
    "ScalarValue",
    "SimulationTerminated",
    "Value",
    "ValueBlock",
    "element_count",
]
