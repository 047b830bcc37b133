"""Plant swap: the unchanged controller FMU drives a plant FMU
from another toolchain through a connection map file.

The second plant is ``interop/plant_swap/NomotoHeadingPlant.py``, a first-order
Nomoto heading model (K = 0.916 1/s, T = 3.91 s) with degree inputs and
outputs, its own names (``RudderAngleDeg``, ``HeadingDeg`` wrapped to
[0, 360), ``HeadingRateDegS``), no sea-state input and no sensor model, built
at test time with PyPI's pythonfmu into ``build/plant_swap/``.  Its map is
``interop/plant_swap/NomotoHeadingPlant.map.json``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from auvsim.angles import heading_error_deg
from auvsim.connection_map import (
    ConnectionMapError,
    connection_map_from_dict,
    default_connection_map,
    load_connection_map,
)
from auvsim.cosim import ClosedLoop, CoSimResult, Experiment, simulate_closed_loop
from auvsim.paths import repo_root
from auvsim.profiles import StepReference
from auvsim.scenarios import step_experiment

PLANT_SWAP = repo_root() / "interop" / "plant_swap"
NOMOTO_MAP = PLANT_SWAP / "NomotoHeadingPlant.map.json"
IDENTITY_MAP = PLANT_SWAP / "AuvHeadingPlant.map.json"
K, T = 0.916, 3.91  # Nomoto constants of the default AuvHeadingPlant


@pytest.fixture(scope="module")
def swapped(nomoto_fmu: Path, controller_fmu: Path) -> ClosedLoop:
    """The unchanged controller FMU in closed loop with the Nomoto plant, through the map file."""
    with ClosedLoop(nomoto_fmu, controller_fmu, connection_map=NOMOTO_MAP) as loop:
        yield loop


def error_deg(result: CoSimResult) -> np.ndarray:
    """ssa(reference - true heading), deg, from the canonical columns."""
    return heading_error_deg(result.reference, result.heading)


# ------------------------------------------------------------- the second plant


def test_pythonfmu_plant_runs_in_fmpy_and_integrates_nomoto_exactly(nomoto_fmu: Path) -> None:
    md = read_model_description(str(nomoto_fmu))
    assert md.generationTool.startswith("PythonFMU")
    assert md.coSimulation.modelIdentifier == "NomotoHeadingPlant"
    rudder = 5.0
    signals = np.array([(0.0, rudder), (20.0, rudder)], dtype=[("time", np.float64), ("RudderAngleDeg", np.float64)])
    result = simulate_fmu(
        str(nomoto_fmu), stop_time=20.0, output_interval=0.01, input=signals, start_values={"InitialHeadingDeg": 350.0}
    )
    t = result["time"]
    # psi = psi0 + K delta (t - T (1 - e^{-t/T})), r = K delta (1 - e^{-t/T}) (zero-order hold: exact).
    r = K * rudder * (1.0 - np.exp(-t / T))
    psi = (350.0 + K * rudder * (t - T * (1.0 - np.exp(-t / T)))) % 360.0
    assert np.allclose(result["HeadingRateDegS"], r, atol=1e-9)
    assert np.allclose(result["HeadingDeg"], psi, atol=1e-8)
    assert np.all((result["HeadingDeg"] >= 0.0) & (result["HeadingDeg"] < 360.0))
    assert result["HeadingDeg"].min() < 10.0 < 350.0 < result["HeadingDeg"].max()  # wrapped past 360


# ------------------------------------------------------------------ map files


def test_identity_map_file_is_the_default_map() -> None:
    shipped = load_connection_map(IDENTITY_MAP).to_dict()
    default = default_connection_map().to_dict()
    assert shipped == default
    assert load_connection_map(IDENTITY_MAP).is_identity


def test_nomoto_map_fits_the_nomoto_plant_and_not_ours(nomoto_fmu: Path, plant_fmu: Path) -> None:
    cmap = load_connection_map(NOMOTO_MAP)
    assert not cmap.is_identity
    assert cmap.rudder.variable == "RudderAngleDeg" and cmap.rudder.scale == pytest.approx(180.0 / math.pi)
    assert cmap.sea_state is None
    assert cmap.heading_measured.variable == "HeadingDeg"
    assert cmap.translate_parameters({"initial_heading": math.pi, "seed": 3, "NomotoGain": 1.0}) == {
        "InitialHeadingDeg": pytest.approx(180.0),
        "NomotoGain": 1.0,
    }
    variables = {v.name: v for v in read_model_description(str(nomoto_fmu)).modelVariables}
    cmap.check(variables, "NomotoHeadingPlant")
    ours = {v.name: v for v in read_model_description(str(plant_fmu)).modelVariables}
    with pytest.raises(ConnectionMapError, match="no variable 'RudderAngleDeg'"):
        cmap.check(ours, "AuvHeadingPlant")


def test_toml_map_reads_like_json(tmp_path: Path) -> None:
    toml = tmp_path / "nomoto.toml"
    toml.write_text(
        'format = "auvsim.connection_map"\nversion = 1\nmodel_identifier = "NomotoHeadingPlant"\n'
        '[inputs]\nrudder_command = { variable = "RudderAngleDeg", unit = "deg" }\nsea_state = false\n'
        '[outputs]\nheading = { variable = "HeadingDeg", unit = "deg", convention = "[0,360)" }\n'
        'heading_measured = { variable = "HeadingDeg", unit = "deg", convention = "[0,360)" }\n'
        'yaw_rate = { variable = "HeadingRateDegS", unit = "deg/s" }\n'
        '[parameters]\ninitial_heading = { variable = "InitialHeadingDeg", unit = "deg" }\n'
        'rudder_limit = { variable = "RudderLimitDeg", unit = "deg" }\nseed = false\n'
        "[fixed_parameters]\nNomotoGain = 0.916\nNomotoTimeConstant = 3.91\n"
    )
    from_toml, from_json = load_connection_map(toml).to_dict(), load_connection_map(NOMOTO_MAP).to_dict()
    from_json.pop("description")
    assert from_toml == from_json


def test_a_plant_that_does_not_fit_the_map_is_refused_before_running(
    nomoto_fmu: Path, controller_fmu: Path, plant_fmu: Path
) -> None:
    with pytest.raises(ConnectionMapError, match="no variable 'rudder_command'"):
        ClosedLoop(nomoto_fmu, controller_fmu)  # default map = AuvHeadingPlant's names
    wrong_unit = default_connection_map().to_dict()
    wrong_unit["inputs"]["rudder_command"] = {"variable": "rudder_command", "unit": "deg"}
    with pytest.raises(ConnectionMapError, match="declares rudder_command in 'rad'"):
        ClosedLoop(plant_fmu, controller_fmu, connection_map=connection_map_from_dict(wrong_unit))


# ------------------------------------------------------ the controller, unchanged


@pytest.mark.parametrize("strategy", ["fusion", "PID", "ADRC", "FOADRC"])
def test_controller_holds_the_8_degree_step_on_the_swapped_plant(swapped: ClosedLoop, strategy: str) -> None:
    """The paper's 8 deg step, no waves (the Nomoto plant has none); the fusion is
    the controller as shipped (PID at sea state 0)."""
    experiment, _ = step_experiment(step_deg=8.0, duration=60.0, strategy=strategy)
    result = swapped.run(experiment)
    e = error_deg(result)
    steady = np.abs(e[result.time >= 30.0])
    assert steady.max() < 1.0, f"strategy {strategy}: steady error {steady.max():.4f} deg"
    heading = np.degrees(result.heading)
    assert heading.max() < 8.0 * 1.1, f"overshoot {heading.max() - 8.0:.3f} deg"
    t95 = result.time[np.argmax(heading >= 0.95 * 8.0)]
    assert 4.0 < t95 < 15.0, f"response time {t95} s"
    # The vendor columns are in degrees; the canonical ones in radians.
    assert np.allclose(result["plant.RudderAngleDeg"], np.degrees(result["controller.rudder_command"]), atol=1e-12)
    assert np.allclose(result["plant.rudder_command"], result["controller.rudder_command"], atol=1e-15)
    assert np.allclose(result.heading, np.radians(result["plant.HeadingDeg"]), atol=1e-15)
    assert np.allclose(result["plant.yaw_rate"], np.radians(result["plant.HeadingRateDegS"]), atol=1e-15)
    assert np.array_equal(result["plant.heading_measured"], result.heading)  # no sensor model
    assert np.array_equal(result["controller.heading_measured"], result.heading)


@pytest.mark.parametrize("strategy", [0, 1, 2, 3])
def test_controller_holds_300_degrees_on_the_swapped_plant(swapped: ClosedLoop, strategy: int) -> None:
    """From 0 deg to the paper's sea-trial heading of 300 deg: the short way round
    (-60 deg, through the vendor's 0/360 wrap), then held."""
    result = swapped.run(
        Experiment(
            stop_time=60.0,
            reference=math.radians(300.0),
            controller_parameters={"strategy": strategy},
        )
    )
    e = error_deg(result)
    assert np.abs(e[result.time >= 40.0]).max() < 1.0
    travelled = np.degrees(np.unwrap(result.heading))
    assert travelled.max() < 1.0 and -62.0 < travelled.min(), (
        f"turned from {travelled.max():.1f} to {travelled.min():.1f} deg: not the short way"
    )
    raw = result["plant.HeadingDeg"]
    assert raw.max() > 359.0 and np.all((raw >= 0.0) & (raw < 360.0))  # the vendor wrapped it
    assert np.degrees(result.heading[-1]) == pytest.approx(300.0, abs=1.0)


def test_converted_initial_heading_and_a_step_across_360(swapped: ClosedLoop) -> None:
    """``initial_heading`` (rad) reaches the vendor as InitialHeadingDeg; 355 -> 3 deg crosses 360 upwards."""
    experiment, _ = step_experiment(step_deg=8.0, duration=60.0, initial_heading_deg=355.0, strategy="fusion")
    result = swapped.run(experiment)
    assert result["plant.HeadingDeg"][0] == pytest.approx(355.0, abs=1e-9)
    e = error_deg(result)
    assert np.abs(e[result.time >= 30.0]).max() < 1.0
    assert np.degrees(result.heading[-1]) == pytest.approx(3.0, abs=1.0)
    travelled = np.degrees(np.unwrap(result.heading))
    assert travelled.min() > 354.0 and travelled.max() < 364.0


def test_a_wrong_heading_convention_in_the_map_is_caught(nomoto_fmu: Path, controller_fmu: Path) -> None:
    spec = load_connection_map(NOMOTO_MAP).to_dict()
    for role in ("heading", "heading_measured"):
        spec["outputs"][role]["convention"] = "(-180,180]"
    experiment = Experiment(stop_time=30.0, reference=math.radians(300.0))
    with pytest.raises(ConnectionMapError, match=r"HeadingDeg = .* breaks the convention \(-180,180\]"):
        simulate_closed_loop(experiment, nomoto_fmu, controller_fmu, connection_map=connection_map_from_dict(spec))


def test_the_identity_map_file_changes_nothing_on_our_plant(fmu_pair: tuple[Path, Path]) -> None:
    experiment = Experiment(
        stop_time=5.0,
        reference=StepReference(0.0, math.radians(8.0)),
        sea_state=((0.0, 3),),
        plant_parameters={"seed": 7},
        controller_parameters={"strategy": 0},
    )
    default = simulate_closed_loop(experiment, *fmu_pair)
    mapped = simulate_closed_loop(experiment, *fmu_pair, connection_map=IDENTITY_MAP)
    assert default.names == mapped.names
    for name in default.names:
        assert np.array_equal(default[name], mapped[name]), name


def test_offset_and_sign_conversions_in_the_loop(nomoto_fmu: Path, controller_fmu: Path) -> None:
    """Linear maps beyond degrees: a vendor heading counted from another zero (offset 90 deg),
    and a vendor rudder positive to port (negative scale; emulated with K < 0)."""
    deg = 180.0 / math.pi
    spec = load_connection_map(NOMOTO_MAP).to_dict()
    for role in ("heading", "heading_measured"):
        spec["outputs"][role].update(scale=deg, offset=90.0)
    spec["parameters"]["initial_heading"].update(scale=deg, offset=90.0)
    spec["inputs"]["rudder_command"] = {"variable": "RudderAngleDeg", "unit": "deg", "scale": -deg}
    spec["fixed_parameters"]["NomotoGain"] = -K
    experiment, _ = step_experiment(step_deg=8.0, duration=60.0, strategy="fusion")
    result = simulate_closed_loop(experiment, nomoto_fmu, controller_fmu, connection_map=connection_map_from_dict(spec))
    raw = result["plant.HeadingDeg"]
    assert raw[0] == pytest.approx(90.0, abs=1e-9) and raw[-1] == pytest.approx(98.0, abs=0.01)
    assert np.abs(error_deg(result)[result.time >= 30.0]).max() < 1.0
    assert np.allclose(result["plant.RudderAngleDeg"], -np.degrees(result["controller.rudder_command"]), atol=1e-12)


def test_heading_conventions_and_wrap() -> None:
    from auvsim.angles import wrap_to_2pi
    from auvsim.connection_map import HeadingConvention

    values = np.array([-179.9, 180.0, 180.1, -180.5, 359.9, 360.5, np.nan])  # edges get 1e-9 turn of slack
    assert HeadingConvention.parse("(-180, 180]") is HeadingConvention.SIGNED
    assert HeadingConvention.parse("[0,2pi)") is HeadingConvention.POSITIVE
    assert HeadingConvention.SIGNED.violations(values, 360.0).tolist() == [False, False, True, True, True, True, False]
    assert HeadingConvention.POSITIVE.violations(values, 360.0).tolist() == [
        True,
        False,
        False,
        True,
        False,
        True,
        False,
    ]
    assert not HeadingConvention.UNWRAPPED.violations(values, 360.0).any()
    wrapped = wrap_to_2pi(np.array([-1e-18, -0.1, 2.0 * math.pi, 7.0, 3.0]))
    assert np.all((wrapped >= 0.0) & (wrapped < 2.0 * math.pi))
    assert wrapped[0] == 0.0 and wrapped[4] == 3.0
    with pytest.raises(ConnectionMapError, match="unknown heading convention"):
        HeadingConvention.parse("[0,400)")
