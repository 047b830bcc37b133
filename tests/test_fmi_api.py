"""The per-version FMI call table (:mod:`auvsim.fmi_api`) without an FMU:
the kinds and both doStep wrappers against stand-in C
functions (ctypes callbacks with the FMI signatures), including
``fmi3DoStep``'s ``terminateSimulation`` output."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from auvsim.fmi_api import APIS, SimulationTerminated, api_for, kind_of

FMI2_DO_STEP = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int)
FMI3_DO_STEP = ctypes.CFUNCTYPE(
    ctypes.c_int,
    ctypes.c_void_p,
    ctypes.c_double,
    ctypes.c_double,
    ctypes.c_bool,
    ctypes.POINTER(ctypes.c_bool),
    ctypes.POINTER(ctypes.c_bool),
    ctypes.POINTER(ctypes.c_bool),
    ctypes.POINTER(ctypes.c_double),
)


def test_kinds_cover_both_versions() -> None:
    assert {t: kind_of(t) for t in ("Real", "Float64")} == {"Real": "Real", "Float64": "Real"}
    assert {kind_of(t) for t in ("Integer", "Int32", "Enumeration")} == {"Integer"}
    assert kind_of("Boolean") == "Boolean"
    assert kind_of("Binary") == "Binary"  # no supported version reads it
    fmi3 = api_for("3.0")
    assert fmi3.accessor("Enumeration").suffix == "Int64"
    assert fmi3.accessor("Int32").suffix == "Int32"
    assert fmi3.kind_dtype("Integer") == np.int32
    assert fmi3.kind_dtype("Boolean") == np.bool_
    assert api_for("2.0").kind_dtype("Boolean") == np.int32
    with pytest.raises(TypeError, match="Float32"):
        fmi3.accessor("Float32", "x")


def test_unknown_version_is_refused() -> None:
    assert set(APIS) == {"2.0", "3.0"}
    with pytest.raises(ValueError, match="1.0"):
        api_for("1.0")


def test_fmi2_step_passes_time_and_checks_status() -> None:
    calls: list[tuple[float, float, int]] = []
    status = [0]

    @FMI2_DO_STEP
    def do_step(component, t, h, no_prior):
        calls.append((t, h, no_prior))
        return status[0]

    step = api_for("2.0").step_function(do_step, ctypes.c_void_p(1), 0.25)
    step(0.5)
    assert calls == [(0.5, 0.25, 1)]
    status[0] = 1  # a warning passes
    step(0.75)
    status[0] = 2  # fmi2Discard raises
    with pytest.raises(FMICallException, match="fmi2DoStep"):
        step(1.0)


def test_fmi3_step_reports_terminate_simulation() -> None:
    state = {"status": 0, "terminate": False}
    seen: list[tuple[float, float, bool]] = []

    @FMI3_DO_STEP
    def do_step(instance, t, h, no_prior, event, terminate, early, last):
        seen.append((t, h, no_prior))
        event[0], early[0] = False, False
        terminate[0] = state["terminate"]
        last[0] = t + h
        return state["status"]

    step = api_for("3.0").step_function(do_step, ctypes.c_void_p(1), 0.125)
    step(1.0)
    assert seen == [(1.0, 0.125, True)]
    state["terminate"] = True
    with pytest.raises(SimulationTerminated, match=r"terminateSimulation.*t = 1\.25") as info:
        step(1.125)
    assert info.value.time == 1.25 and info.value.function == "fmi3DoStep"
    assert isinstance(info.value, FMICallException)  # the master's error handling catches it
    state.update(status=3, terminate=False)
    with pytest.raises(FMICallException, match="fmi3DoStep failed with status 3"):
        step(1.25)
