"""The FMI 3.0 archives (``<id>-fmi3.fmu``) from Python: FMPy validates and
simulates each alone, the project's master runs the FMI 3.0 pair (and the
mixed pairs) bit-identically to the FMI 2.0 pair on the paper's fused
scenario and on a step at every sea-state code, an array variable set from
Python equals its FMI 2.0 scalars, and the enumerations read by item name.

Both versions are the same binary and the same model code, loaded in the same
process, so the trajectories must be identical to the bit (``np.array_equal``
and the bytes), not close.  Without the built archives the tests fail with
the build command (tests/conftest.py).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from auvsim import campaign, strategies
from auvsim.cosim import ClosedLoop, CoSimResult, CoSimulationError, Experiment
from auvsim.open_loop import run_plant
from auvsim.scenarios import step_experiment
from auvsim.slave import FmuSlave

#: The paper's sea-state codes.
CODES = range(10)

#: The controller's enumeration type and its items (the strategy codes).
STRATEGY_ITEMS = {"fusion": 0, "PID": 1, "ADRC": 2, "FOADRC": 3}

#: Hs per sea-state code (m) for the array test: every code other than the defaults.
WAVE_HEIGHTS = (0.05, 0.2, 0.45, 1.5, 2.25, 3.5, 5.0, 7.0, 10.0, 15.0)


def assert_bit_identical(reference: CoSimResult, other: CoSimResult, what: str) -> None:
    """Same columns, same dtypes, the same values to the bit."""
    assert other.names == reference.names, what
    assert np.array_equal(other.time, reference.time)
    for name in reference.names:
        a, b = reference[name], other[name]
        assert a.dtype == b.dtype, f"{what}: {name} is {b.dtype}, FMI 2.0 {a.dtype}"
        assert np.array_equal(a, b), f"{what}: {name} differs from the FMI 2.0 pair"
        assert a.tobytes() == b.tobytes(), f"{what}: {name} differs in its bits"


def unwrapped_turn(heading: np.ndarray) -> float:
    """Heading change (rad) over a [0, 2 pi) wrapped series."""
    return float(np.unwrap(heading)[-1] - heading[0])


# ------------------------------------------------------- FMPy on its own


@pytest.mark.parametrize("fixture", ["plant_fmu3", "controller_fmu3"])
def test_fmpy_validates(fixture: str, request: pytest.FixtureRequest) -> None:
    path: Path = request.getfixturevalue(fixture)
    assert read_model_description(str(path)).fmiVersion == "3.0"
    assert validate_fmu(str(path)) == []


def test_fmpy_simulates_the_plant_alone(plant_fmu3: Path, plant_fmu: Path) -> None:
    """Constant rudder command over the default experiment: finite outputs,
    one row per output interval, and the plant turns (starboard, heading up)."""
    md = read_model_description(str(plant_fmu3))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    stop, step = float(md.defaultExperiment.stopTime), float(md.defaultExperiment.stepSize)
    straight = simulate_fmu(str(plant_fmu3), start_values={"rudder_command": 0.0}, output=outputs, output_interval=step)
    turning = simulate_fmu(str(plant_fmu3), start_values={"rudder_command": 0.1}, output=outputs, output_interval=step)
    assert len(turning) == round(stop / step) + 1
    assert turning["time"][-1] == pytest.approx(stop)
    for name in outputs:
        assert np.all(np.isfinite(turning[name].astype(np.float64))), name
    assert abs(unwrapped_turn(straight["heading"])) < math.radians(1.0)
    assert unwrapped_turn(turning["heading"]) > math.radians(10.0)
    # The FMI 2.0 archive simulated the same way gives the same trajectory.
    fmi2 = simulate_fmu(str(plant_fmu), start_values={"rudder_command": 0.1}, output=outputs, output_interval=step)
    assert np.array_equal(fmi2["time"], turning["time"])
    for name in outputs:
        assert np.array_equal(fmi2[name], turning[name]), name


def test_fmpy_simulates_the_controller_alone(controller_fmu3: Path) -> None:
    """Constant measured heading 5 deg off the reference: finite outputs, a
    saturated or non-zero rudder command towards the reference, a valid strategy."""
    md = read_model_description(str(controller_fmu3))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    limit = float(next(v.start for v in md.modelVariables if v.name == "rudder_limit"))
    stop, step = float(md.defaultExperiment.stopTime), float(md.defaultExperiment.stepSize)
    result = simulate_fmu(
        str(controller_fmu3),
        start_values={"heading_reference": 0.0, "heading_measured": math.radians(5.0), "strategy": 1},
        output=outputs,
        output_interval=step,
    )
    assert len(result) == round(stop / step) + 1
    for name in outputs:
        assert np.all(np.isfinite(result[name].astype(np.float64))), name
    rudder = result["rudder_command"]
    assert np.all(np.abs(rudder) <= limit)
    assert rudder[-1] < 0.0, "heading 5 deg to starboard of the reference: the rudder turns to port"
    assert set(np.unique(result["active_strategy"])) == {STRATEGY_ITEMS["PID"]}


# ------------------------------------------------ closed loop, bit for bit


@pytest.fixture(scope="module")
def loops(fmu_pair: tuple[Path, Path], fmu3_pair: tuple[Path, Path]) -> Iterator[dict[str, ClosedLoop]]:
    """One master per pair, reused (reset) across the runs of this module."""
    pairs = {
        "2.0": fmu_pair,
        "3.0": fmu3_pair,
        "3.0 plant + 2.0 controller": (fmu3_pair[0], fmu_pair[1]),
        "2.0 plant + 3.0 controller": (fmu_pair[0], fmu3_pair[1]),
    }
    opened: dict[str, ClosedLoop] = {}
    try:
        for name, (plant, controller) in pairs.items():
            opened[name] = ClosedLoop(plant, controller)
        yield opened
    finally:
        for loop in opened.values():
            loop.close()


def test_fmi3_pair_runs_on_the_python_loop(loops: dict[str, ClosedLoop]) -> None:
    assert loops["3.0"].plant.fmi_version == loops["3.0"].controller.fmi_version == "3.0"
    assert "FMI 2.0 FMUs only" in loops["3.0"].compiled_unavailable
    assert loops["2.0"].compiled_unavailable == ""


def test_fused_scenario_is_bit_identical(loops: dict[str, ClosedLoop]) -> None:
    """Fig. 9: SS1 / SS3 / SS4 for 12 s each, the fusion, plant seed 1, for
    the FMI 3.0 pair and both mixed pairs."""
    experiment = campaign.experiment(campaign.Case("fused", "fusion"), seed=1)
    reference = loops["2.0"].run(experiment)
    assert loops["2.0"].last_loop == "compiled"
    assert set(np.unique(reference["plant.sea_state"])) == {1, 3, 4}
    assert len(np.unique(reference["controller.active_strategy"])) > 1, "the fusion switched"
    for name in ("3.0", "3.0 plant + 2.0 controller", "2.0 plant + 3.0 controller"):
        result = loops[name].run(experiment)
        assert loops[name].last_loop == "python"
        assert_bit_identical(reference, result, name)


@pytest.mark.parametrize("code", CODES)
def test_step_is_bit_identical_at_every_sea_state(code: int, loops: dict[str, ClosedLoop]) -> None:
    """The paper's 8 deg step from rest, 60 s, fusion, at sea-state code ``code``."""
    experiment = campaign.paper_step(code, "fusion", campaign.plant_parameters(seed=code + 1))
    reference = loops["2.0"].run(experiment)
    assert np.all(reference["plant.sea_state"] == code)
    assert_bit_identical(reference, loops["3.0"].run(experiment), f"FMI 3.0 pair at code {code}")


# --------------------------------------------------- arrays, enumerations


def test_wave_height_array_equals_the_fmi2_scalars(
    fmu_pair: tuple[Path, Path], fmu3_pair: tuple[Path, Path], loops: dict[str, ClosedLoop]
) -> None:
    """``significant_wave_height_per_code`` (10 x Float64) on the FMI 3.0
    plant = ``significant_wave_height_code_0..9`` on the FMI 2.0 plant."""
    base = campaign.experiment(campaign.Case("fused", "ADRC"), seed=3)
    scalars = {f"significant_wave_height_code_{i}": h for i, h in enumerate(WAVE_HEIGHTS)}

    def with_plant(extra: dict[str, object]) -> Experiment:
        return dataclasses.replace(base, plant_parameters={**base.plant_parameters, **extra})

    fmi2 = loops["2.0"].run(with_plant(scalars))
    fmi3 = loops["3.0"].run(with_plant({"significant_wave_height_per_code": WAVE_HEIGHTS}))
    assert_bit_identical(fmi2, fmi3, "array vs. scalars")
    default = loops["3.0"].run(base)
    assert not np.array_equal(default["plant.heading"], fmi3["plant.heading"]), "the wave heights took effect"

    with FmuSlave(fmu3_pair[0]) as plant3, FmuSlave(fmu_pair[0]) as plant2:
        plant3.set_values({"significant_wave_height_per_code": np.array(WAVE_HEIGHTS)})
        assert plant3.get_values(["significant_wave_height_per_code"]) == {
            "significant_wave_height_per_code": list(WAVE_HEIGHTS)
        }
        plant2.set_values(scalars)
        assert plant2.get_values(list(scalars)) == scalars
        with pytest.raises(TypeError, match="array of 10"):
            plant3.set_values({"significant_wave_height_per_code": WAVE_HEIGHTS[:9]})
        with pytest.raises(TypeError, match="array of 10"):
            plant3.set_values({"significant_wave_height_per_code": 1.0})
        # The FMU itself refuses a value count that does not cover the array.
        vr = plant3.variable("significant_wave_height_per_code").valueReference
        assert plant3.fmu is not None
        with pytest.raises(FMICallException, match="fmi3SetFloat64"):
            plant3.fmu.setFloat64([vr], list(WAVE_HEIGHTS[:9]))
        assert plant3.get_values(["significant_wave_height_per_code"])["significant_wave_height_per_code"] == list(
            WAVE_HEIGHTS
        )


@pytest.mark.parametrize("name", ["strategy", "active_strategy"])
def test_strategy_enumeration_items(name: str, controller_fmu3: Path) -> None:
    """FMPy reads the Strategy type from the TypeDefinitions: the items are
    the tooling's strategy codes."""
    md = read_model_description(str(controller_fmu3))
    var = next(v for v in md.modelVariables if v.name == name)
    assert var.type == "Enumeration"
    assert var.declaredType is not None and var.declaredType.name == "Strategy"
    assert {item.name: int(item.value) for item in var.declaredType.items} == STRATEGY_ITEMS
    assert STRATEGY_ITEMS == strategies.CODES


def test_enumerations_by_item_name(controller_fmu3: Path, controller_fmu: Path, plant_fmu3: Path) -> None:
    """Set ``strategy`` by item name, read ``active_strategy`` back as an item,
    and the per-code schedule (10 x Strategy) as the FMI 2.0 scalars declare it."""
    with FmuSlave(controller_fmu3) as controller:
        items = controller.enumeration_items("active_strategy")
        by_value = {value: item for item, value in items.items()}
        assert controller.get_values(["schedule_per_code"])["schedule_per_code"] == [
            strategies.declared_schedule(controller_fmu)[code] for code in CODES
        ]
        with pytest.raises(ValueError, match="no item 'LQR'"):
            controller.set_values({"strategy": "LQR"})
    experiment, _ = step_experiment(duration=5.0, controller_parameters={"strategy": "FOADRC"})
    with ClosedLoop(plant_fmu3, controller_fmu3) as loop:
        result = loop.run(experiment)
    assert {by_value[int(v)] for v in result["controller.active_strategy"]} == {"FOADRC"}


def test_a_refused_call_names_the_fmi3_function_and_the_step(fmu3_pair: tuple[Path, Path]) -> None:
    """A NaN reference from t = 1 s: the FMI 3.0 controller refuses
    fmi3SetFloat64, the master says where, and a reset pair runs again."""

    def reference(t: float) -> float:
        return math.nan if t >= 1.0 else 0.1

    with ClosedLoop(*fmu3_pair) as loop:
        with pytest.raises(
            CoSimulationError,
            match=r"setting the controller inputs failed at step 100 \(t = 1 s\): fmi3SetFloat64 failed with status 3",
        ):
            loop.run(Experiment(stop_time=2.0, reference=reference))
        after = loop.run(Experiment(stop_time=2.0, reference=0.1))
    assert np.all(np.isfinite(after.heading))


def test_open_loop_plant_is_bit_identical(plant_fmu: Path, plant_fmu3: Path) -> None:
    """``auvsim.open_loop.run_plant`` (FmuSlave's own doStep, no master) on
    either archive: a constant rudder under a changing sea state."""
    outputs = ["heading", "yaw_rate", "wave_yaw_moment", "current_speed"]
    runs = [
        run_plant(path, outputs, 10.0, parameters={"seed": 4}, rudder_command=0.05, sea_state=((0.0, 2), (5.0, 4)))
        for path in (plant_fmu, plant_fmu3)
    ]
    for name in ("time", *outputs):
        assert np.array_equal(runs[0][name], runs[1][name]), name
    assert np.any(runs[1]["wave_yaw_moment"] != 0.0), "the sea state reached the plant"


def test_boolean_parameters_are_bit_identical(loops: dict[str, ClosedLoop], controller_fmu3: Path) -> None:
    """Boolean parameters (fmi3SetBoolean with C bools) switch the ESO as in FMI 2.0."""
    experiment, _ = step_experiment(duration=20.0, strategy="ADRC", sea_state=3, disturbance_free=False)
    switched = dataclasses.replace(
        experiment,
        controller_parameters={**experiment.controller_parameters, "eso_model_assisted": False, "feed_forward": False},
    )
    fmi2, fmi3 = loops["2.0"].run(switched), loops["3.0"].run(switched)
    assert_bit_identical(fmi2, fmi3, "Boolean parameters")
    assert not np.array_equal(loops["3.0"].run(experiment)["plant.heading"], fmi3["plant.heading"])
    with FmuSlave(controller_fmu3) as controller:
        assert controller.get_values(["eso_model_assisted", "eso_nonlinear"]) == {
            "eso_model_assisted": True,
            "eso_nonlinear": False,
        }
        controller.set_values({"eso_model_assisted": False, "eso_nonlinear": True})
        assert controller.get_values(["eso_model_assisted", "eso_nonlinear"]) == {
            "eso_model_assisted": False,
            "eso_nonlinear": True,
        }


def test_independent_variable_time(plant_fmu3: Path) -> None:
    """FMI 3.0 declares ``time`` (causality independent): readable as the FMU
    time through the slave, never settable."""
    with FmuSlave(plant_fmu3) as plant:
        assert plant.variable("time").causality == "independent"
        plant.setup_experiment(0.0, None)
        plant.enter_initialization_mode()
        plant.exit_initialization_mode()
        for k in range(3):
            plant.do_step(k * 0.01, 0.01)
        assert plant.get_values(["time"])["time"] == pytest.approx(0.03, abs=1e-12)
        with pytest.raises(FMICallException, match="fmi3SetFloat64"):
            plant.set_values({"time": 1.0})
