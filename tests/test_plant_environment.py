"""The plant's disturbance environment on the built FMU: paper-mode
wave moment, sea-state changes, calculated parameters, seeds and FMU state."""

from __future__ import annotations

import math
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

from auvsim.open_loop import run_plant
from auvsim.slave import FmuSlave

#: Plant defaults: G_N = 3.7 N m per metre of Hs; Hs 0.1 / 1.0 / 2.0 m for codes 1 / 3 / 4.
WAVE_GAIN = 3.7
CODE_HS = {1: 0.1, 3: 1.0, 4: 2.0}
#: Seeds per code: one 600 s record's RMS scatters by about 7 % (a narrow-band
#: process with a 12.5 s correlation time), so the mean of 8 records is used.
SEEDS = range(1, 9)


def rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


@pytest.mark.parametrize("code", sorted(CODE_HS))
def test_rms_wave_moment_is_gain_times_hs(plant_fmu: Path, code: int) -> None:
    values = []
    for seed in SEEDS:
        run = run_plant(
            plant_fmu,
            ["wave_yaw_moment", "significant_wave_height"],
            600.0,
            parameters={"seed": seed},
            sea_state=((0.0, code),),
        )
        assert run["significant_wave_height"][-1] == CODE_HS[code]
        values.append(rms(run["wave_yaw_moment"]))
    expected = WAVE_GAIN * CODE_HS[code]
    mean = float(np.mean(values))
    assert abs(mean / expected - 1.0) < 0.10, f"code {code}: RMS {mean:.4f} vs {expected:.4f} ({values})"


def test_rms_wave_moment_does_not_depend_on_the_communication_step(plant_fmu: Path) -> None:
    values = {
        h: rms(
            run_plant(
                plant_fmu, ["wave_yaw_moment"], 600.0, step_size=h, parameters={"seed": 3}, sea_state=((0.0, 3),)
            )["wave_yaw_moment"]
        )
        for h in (0.005, 0.01, 0.05)
    }
    for h, value in values.items():
        assert abs(value / values[0.01] - 1.0) < 0.05, values


def test_sea_state_changes_do_not_step_the_moment(plant_fmu: Path) -> None:
    h = 0.01
    run = run_plant(
        plant_fmu,
        ["wave_yaw_moment"],
        36.0,
        step_size=h,
        parameters={"seed": 5},
        sea_state=((0.0, 1), (12.0, 3), (24.0, 4)),
    )
    jumps = np.abs(np.diff(run["wave_yaw_moment"]))  # jumps[k]: from t_k to t_k+1
    for switch in (12.0, 24.0):
        k = int(round(switch / h))
        at_switch = jumps[k - 1 : k + 2].max()
        around = np.concatenate([jumps[k - 200 : k - 1], jumps[k + 2 : k + 200]]).max()
        assert at_switch <= around, f"at {switch} s: {at_switch:.4f} > {around:.4f} N m"


def test_calculated_parameters_match_the_design_check_values(plant_fmu: Path) -> None:
    expected = {
        "tf_A1": 4.176e4,
        "tf_A0": 2.694e4,
        "tf_B2": 1.511e5,
        "tf_B1": 1.606e5,
        "tf_B0": 2.940e4,
        "nomoto_K": 0.916,
        "nomoto_T": 3.91,
    }
    with FmuSlave(plant_fmu) as plant:
        plant.setup_experiment(0.0, None)
        plant.enter_initialization_mode()
        values = plant.get_values(list(expected))
    for name, value in expected.items():
        assert values[name] == pytest.approx(value, rel=1e-3), name


OUTPUTS = ["heading", "heading_measured", "yaw_rate", "wave_yaw_moment", "current_speed", "north", "east"]


def _record(plant_fmu: Path, seed: int) -> np.ndarray:
    run = run_plant(
        plant_fmu, OUTPUTS, 30.0, parameters={"seed": seed}, rudder_command=math.radians(3.0), sea_state=((0.0, 4),)
    )
    return np.column_stack([run[n] for n in OUTPUTS])


def test_same_seed_is_bit_identical_and_seeds_differ(plant_fmu: Path) -> None:
    first, second, other = _record(plant_fmu, 11), _record(plant_fmu, 11), _record(plant_fmu, 12)
    assert np.array_equal(first, second)
    assert not np.array_equal(first[:, 1], other[:, 1])


def _step(slave: FmuSlave, t0: float, n: int, h: float = 0.01) -> np.ndarray:
    block = slave.block(OUTPUTS, "Real")
    out = np.empty((n, len(OUTPUTS)))
    for k in range(n):
        slave.fmu.doStep(t0 + k * h, h)
        block.get()
        out[k] = block.array
    return out


def test_restoring_a_saved_and_a_serialized_state_reproduces_the_run(plant_fmu: Path) -> None:
    settings = {"seed": 21, "rudder_command": math.radians(3.0), "sea_state": 4}
    with FmuSlave(plant_fmu, "original") as plant, FmuSlave(plant_fmu, "copy") as copy:
        for slave in (plant, copy):
            slave.set_values(settings)
            slave.setup_experiment(0.0, None)
            slave.enter_initialization_mode()
            slave.exit_initialization_mode()
        _step(plant, 0.0, 500)
        state = plant.fmu.getFMUstate()
        blob = plant.fmu.serializeFMUstate(state)
        continued = _step(plant, 5.0, 1000)
        plant.fmu.setFMUstate(state)
        replayed = _step(plant, 5.0, 1000)
        plant.fmu.freeFMUstate(state)
        restored = copy.fmu.deSerializeFMUstate(blob)
        copy.fmu.setFMUstate(restored)
        copy.fmu.freeFMUstate(restored)
        from_blob = _step(copy, 5.0, 1000)
    assert np.array_equal(continued, replayed)
    assert np.array_equal(continued, from_blob)


def test_documentation_lists_every_variable(plant_fmu: Path) -> None:
    names = [v.name for v in read_model_description(str(plant_fmu)).modelVariables]
    with zipfile.ZipFile(plant_fmu) as archive:
        html = archive.read("documentation/index.html").decode()
    missing = [n for n in names if f"<code>{n}</code>" not in html]
    assert not missing
    for name in ("wave_yaw_moment", "wave_elevation", "current_speed", "north", "east", "tf_A1", "nomoto_T", "seed"):
        assert name in names
