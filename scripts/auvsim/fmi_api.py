"""What differs between the FMI 2.0 and the FMI 3.0 co-simulation calls.

:class:`~auvsim.slave.FmuSlave` is one class for both versions; everything it
does differently per version is behind one :class:`FmiApi` object chosen from
the modelDescription's ``fmiVersion`` (:func:`api_for`):

* the FMPy class (:class:`fmpy.fmi2.FMU2Slave` / :class:`fmpy.fmi3.FMU3Slave`)
  and how it is instantiated;
* the declared types and their accessors (:attr:`FmiApi.accessors`):
  FMI 2.0 ``Real``/``Integer``/``Enumeration``/``Boolean``/``String`` ->
  ``fmi2{Get,Set}{Real,Integer,Integer,Boolean,String}``; FMI 3.0
  ``Float64``/``Int32``/``Enumeration``/``Boolean``/``String`` ->
  ``fmi3{Get,Set}{Float64,Int32,Int64,Boolean,String}``, whose C functions
  also take the number of values (``nValues``: array variables count their
  elements);
* where the experiment goes: ``fmi2SetupExperiment`` vs. the arguments of
  ``fmi3EnterInitializationMode``;
* ``fmi2DoStep`` vs. ``fmi3DoStep`` with its four output arguments
  (:meth:`FmiApi.step_function`).

Types are grouped into version-neutral *kinds*, named after the FMI 2.0
types: ``Real`` (``Real``, ``Float64``), ``Integer`` (``Integer``, ``Int32``
and both versions' ``Enumeration``), ``Boolean`` and ``String``
(:func:`kind_of`).  The master asks for value blocks by kind, so it wires an
FMI 2.0 and an FMI 3.0 FMU with the same code.
"""

from __future__ import annotations

import ctypes
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Boolean, fmi2False, fmi2Integer, fmi2Real, fmi2String, fmi2True, fmi2Warning
from fmpy.fmi3 import (
    FMU3Slave,
    fmi3Boolean,
    fmi3Float64,
    fmi3Int32,
    fmi3Int64,
    fmi3String,
    fmi3Warning,
)
from fmpy.model_description import ModelDescription

#: The version-neutral kinds of variable (the FMI 2.0 type names).
KINDS: tuple[str, ...] = ("Real", "Integer", "Boolean", "String")

#: A doStep of one instance with a fixed step size: ``step(t)`` steps from ``t``
#: to ``t + h``, raises :class:`FMICallException` above a warning and
#: :class:`SimulationTerminated` when the FMU asks to stop.
StepFunction = Callable[[float], None]


class SimulationTerminated(FMICallException):
    """``fmi3DoStep`` returned with ``terminateSimulation`` set: the FMU asks
    to stop (the step itself succeeded; only terminate, reset, getters and
    FMU-state calls remain legal)."""

    def __init__(self, function: str, time: float) -> None:
        Exception.__init__(self, f"{function} set terminateSimulation: the FMU asks to stop at t = {time:.6g} s")
        self.function = function
        self.status = 0
        self.time = time


@dataclass(frozen=True)
class Accessor:
    """How the values of one declared type are read and written.

    Attributes:
        suffix: the FMPy method and C function suffix (``get<suffix>``,
            ``fmi2Get<suffix>`` / ``fmi3Get<suffix>``).
        ctype: the C element type of the value arrays.
        kind: the version-neutral kind (:data:`KINDS`).
    """

    suffix: str
    ctype: type
    kind: str

    @property
    def dtype(self) -> np.dtype:
        """The numpy type of :attr:`ctype` (the strings have none: ``object``)."""
        if self.kind == "String":
            return np.dtype(object)
        return np.dtype(self.ctype)


class FmiApi(ABC):
    """The version-specific calls of one FMI version (a stateless table)."""

    #: ``fmiVersion`` of the modelDescription.
    version: ClassVar[str]
    #: Prefix of the C function names (``fmi2``, ``fmi3``).
    prefix: ClassVar[str]
    #: Declared type (``ModelVariable.type``) -> its accessor.
    accessors: ClassVar[dict[str, Accessor]]
    #: Kind -> the declared type whose C type a value block of that kind uses.
    main_types: ClassVar[dict[str, str]]
    #: The C getters and setters take the number of values after the buffer.
    passes_value_count: ClassVar[bool]
    #: Status values above this one raise (FMPy's rule).
    warning: ClassVar[int]

    @property
    def do_step_name(self) -> str:
        """The C function of a communication step."""
        return f"{self.prefix}DoStep"

    def accessor(self, declared_type: str, name: str = "") -> Accessor:
        """The accessor of ``declared_type``; ``TypeError`` if this version's layer has none."""
        try:
            return self.accessors[declared_type]
        except KeyError:
            what = f"{name}: " if name else ""
            raise TypeError(f"{what}unsupported FMI {self.version} type {declared_type}") from None

    def kind_dtype(self, kind: str) -> np.dtype:
        """The numpy type of a value block of ``kind``: that of the kind's
        main type (FMI 3.0 ``Integer``: ``Int32``; enumerations are copied)."""
        return self.accessors[self.main_types[kind]].dtype

    @abstractmethod
    def encode_boolean(self, value: bool) -> Any:
        """A Python bool as FMPy's setter of this version wants it."""

    @abstractmethod
    def create(
        self,
        model_description: ModelDescription,
        unzipdir: Path,
        model_identifier: str,
        instance_name: str,
        fmi_call_logger: Callable[[str], None] | None,
    ) -> Any:
        """The FMPy object (library loaded, not yet instantiated)."""

    @abstractmethod
    def instantiate(self, fmu: Any, logging_on: bool) -> None:
        """Instantiate a co-simulation instance."""

    @abstractmethod
    def setup_experiment(self, fmu: Any, start: float, stop: float | None, tolerance: float | None) -> None:
        """``fmi2SetupExperiment``; nothing in FMI 3.0 (the values go to :meth:`enter_initialization_mode`)."""

    @abstractmethod
    def enter_initialization_mode(self, fmu: Any, start: float, stop: float | None, tolerance: float | None) -> None:
        """Enter Initialization Mode (FMI 3.0 passes the experiment here)."""

    @abstractmethod
    def step_function(self, function: ctypes._CFuncPtr, component: ctypes.c_void_p, h: float) -> StepFunction:
        """``step(t)`` calling the C ``doStep`` ``function`` of ``component`` with step size ``h``."""

    def read(self, fmu: Any, accessor: Accessor, vrs: list[int], n_values: int) -> list[Any]:
        """Read ``n_values`` values of ``vrs`` (all of one accessor) with FMPy's getter."""
        getter = getattr(fmu, f"get{accessor.suffix}")
        return list(getter(vrs, n_values) if self.passes_value_count else getter(vrs))


class Fmi2Api(FmiApi):
    """FMI 2.0 co-simulation."""

    version = "2.0"
    prefix = "fmi2"
    accessors = {
        "Real": Accessor("Real", fmi2Real, "Real"),
        "Integer": Accessor("Integer", fmi2Integer, "Integer"),
        "Enumeration": Accessor("Integer", fmi2Integer, "Integer"),
        "Boolean": Accessor("Boolean", fmi2Boolean, "Boolean"),
        "String": Accessor("String", fmi2String, "String"),
    }
    main_types = {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean", "String": "String"}
    passes_value_count = False
    warning = fmi2Warning

    def encode_boolean(self, value: bool) -> Any:
        return fmi2True if value else fmi2False

    def create(
        self,
        model_description: ModelDescription,
        unzipdir: Path,
        model_identifier: str,
        instance_name: str,
        fmi_call_logger: Callable[[str], None] | None,
    ) -> Any:
        return FMU2Slave(
            guid=model_description.guid,
            unzipDirectory=str(unzipdir),
            modelIdentifier=model_identifier,
            instanceName=instance_name,
            fmiCallLogger=fmi_call_logger,
        )

    def instantiate(self, fmu: Any, logging_on: bool) -> None:
        fmu.instantiate(loggingOn=logging_on)

    def setup_experiment(self, fmu: Any, start: float, stop: float | None, tolerance: float | None) -> None:
        fmu.setupExperiment(tolerance=tolerance, startTime=start, stopTime=stop)

    def enter_initialization_mode(self, fmu: Any, start: float, stop: float | None, tolerance: float | None) -> None:
        fmu.enterInitializationMode()

    def step_function(self, function: ctypes._CFuncPtr, component: ctypes.c_void_p, h: float) -> StepFunction:
        step_size, no_prior_state = ctypes.c_double(h), ctypes.c_int(fmi2True)
        name, warning, c_double = self.do_step_name, self.warning, ctypes.c_double

        def step(t: float) -> None:
            status = function(component, c_double(t), step_size, no_prior_state)
            if status > warning:
                raise FMICallException(function=name, status=status)

        return step


class Fmi3Api(FmiApi):
    """FMI 3.0 co-simulation (no event mode, no early return)."""

    version = "3.0"
    prefix = "fmi3"
    accessors = {
        "Float64": Accessor("Float64", fmi3Float64, "Real"),
        "Int32": Accessor("Int32", fmi3Int32, "Integer"),
        "Enumeration": Accessor("Int64", fmi3Int64, "Integer"),
        "Boolean": Accessor("Boolean", fmi3Boolean, "Boolean"),
        "String": Accessor("String", fmi3String, "String"),
    }
    main_types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
    passes_value_count = True
    warning = fmi3Warning

    def encode_boolean(self, value: bool) -> Any:
        return bool(value)

    def create(
        self,
        model_description: ModelDescription,
        unzipdir: Path,
        model_identifier: str,
        instance_name: str,
        fmi_call_logger: Callable[[str], None] | None,
    ) -> Any:
        return FMU3Slave(
            guid=model_description.instantiationToken,
            unzipDirectory=str(unzipdir),
            modelIdentifier=model_identifier,
            instanceName=instance_name,
            fmiCallLogger=fmi_call_logger,
        )

    def instantiate(self, fmu: Any, logging_on: bool) -> None:
        fmu.instantiate(loggingOn=logging_on, eventModeUsed=False, earlyReturnAllowed=False)

    def setup_experiment(self, fmu: Any, start: float, stop: float | None, tolerance: float | None) -> None:
        pass

    def enter_initialization_mode(self, fmu: Any, start: float, stop: float | None, tolerance: float | None) -> None:
        fmu.enterInitializationMode(tolerance=tolerance, startTime=start, stopTime=stop)

    def step_function(self, function: ctypes._CFuncPtr, component: ctypes.c_void_p, h: float) -> StepFunction:
        step_size, no_prior_state = ctypes.c_double(h), fmi3Boolean(True)
        event, terminate, early, last = fmi3Boolean(), fmi3Boolean(), fmi3Boolean(), fmi3Float64()
        outputs = (ctypes.byref(event), ctypes.byref(terminate), ctypes.byref(early), ctypes.byref(last))
        name, warning, c_double = self.do_step_name, self.warning, ctypes.c_double

        def step(t: float) -> None:
            status = function(component, c_double(t), step_size, no_prior_state, *outputs)
            if status > warning:
                raise FMICallException(function=name, status=status)
            if terminate.value:
                raise SimulationTerminated(name, last.value)

        return step


#: The supported versions by ``fmiVersion``.
APIS: dict[str, FmiApi] = {api.version: api for api in (Fmi2Api(), Fmi3Api())}


def api_for(fmi_version: str) -> FmiApi:
    """The calls of ``fmi_version`` (``"2.0"``, ``"3.0"``); ``ValueError`` otherwise."""
    try:
        return APIS[fmi_version]
    except KeyError:
        raise ValueError(f"FMI version {fmi_version} is not supported (supported: {', '.join(APIS)})") from None


def kind_of(declared_type: str) -> str:
    """The version-neutral kind of a declared type of either version
    (:data:`KINDS`), or the type itself if no supported version has it."""
    for api in APIS.values():
        if declared_type in api.accessors:
            return api.accessors[declared_type].kind
    return declared_type


__all__ = [
    "APIS",
    "KINDS",
    "Accessor",
    "Fmi2Api",
    "Fmi3Api",
    "FmiApi",
    "SimulationTerminated",
    "StepFunction",
    "api_for",
    "kind_of",
]
