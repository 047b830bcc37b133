"""The compiled stepping loop (``cosim-loop``, ``libcosim_loop.so``) against
the Python loop it mirrors (``ClosedLoop._loop``).

Both loops make the same FMI calls in the same order with the same values,
so every recorded column must be bit-identical, errors must read the same,
and a connection map that converts units must fall back to the Python loop.
The library is built by ``scripts/setup.sh``; if it is missing these tests
FAIL with the build command (a green run must mean it was exercised).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auvsim import cosim
from auvsim.cosim import REQUIRE_COMPILED_LOOP_ENV, ClosedLoop, CoSimResult, CoSimulationError, Experiment
from auvsim.paths import COSIM_LOOP_BUILD_COMMAND, cosim_loop_library_path, repo_root
from auvsim.scenarios import step_experiment

PLANT_SWAP = repo_root() / "interop" / "plant_swap"
NOMOTO_MAP = PLANT_SWAP / "NomotoHeadingPlant.map.json"
IDENTITY_MAP = PLANT_SWAP / "AuvHeadingPlant.map.json"

STEP = math.radians(8.0)

#: The fused 36 s scenario, fusion strategy, plant seed 1.
FUSED = Experiment(
    stop_time=36.0,
    reference=STEP,
    sea_state=((0.0, 1), (12.0, 3), (24.0, 4)),
    plant_parameters={"initial_heading": STEP, "seed": 1},
    controller_parameters={"strategy": 0},
)


@pytest.fixture(scope="session", autouse=True)
def compiled_library() -> Path:
    """The built library; fail (never skip) without it."""
    path = cosim_loop_library_path()
    library, reason = cosim.compiled_loop_library()
    if library is None:
        pytest.fail(
            f"compiled loop unavailable: {reason}\nBuild it from the repository root:\n    {COSIM_LOOP_BUILD_COMMAND}",
            pytrace=False,
        )
    return path


def run_both(
    fmu_pair: tuple[Path, Path], *experiments: Experiment
) -> tuple[list[CoSimResult], list[CoSimResult], ClosedLoop]:
    """Run ``experiments`` back to back (fmi2Reset between them) with each loop;
    also returns the (closed) compiled ClosedLoop."""
    results = {}
    for loop in ("python", "compiled"):
        with ClosedLoop(*fmu_pair, loop=loop) as closed_loop:
            results[loop] = [closed_loop.run(e) for e in experiments]
            assert closed_loop.last_loop == loop
    return results["python"], results["compiled"], closed_loop


def assert_bit_identical(python: CoSimResult, compiled: CoSimResult) -> None:
    assert python.names == compiled.names
    assert np.array_equal(python.time, compiled.time)
    for name in python.names:
        a, b = python[name], compiled[name]
        assert a.dtype == b.dtype, name
        assert np.array_equal(a, b), f"{name} differs between the Python and the compiled loop"
        # Byte for byte (NaN payloads, signed zeros).
        assert a.tobytes() == b.tobytes(), f"{name} differs in its bits"


def test_fused_scenario_is_bit_identical(fmu_pair: tuple[Path, Path]) -> None:
    (python,), (compiled,), loop = run_both(fmu_pair, FUSED)
    assert loop.last_loop == "compiled"
    assert_bit_identical(python, compiled)
    # The run did something worth comparing: three sea states, strategies switched.
    assert set(np.unique(compiled["plant.sea_state"])) == {1, 3, 4}
    assert len(np.unique(compiled["controller.active_strategy"])) > 1


def test_step_at_sea_state_3_back_to_back_is_bit_identical(fmu_pair: tuple[Path, Path]) -> None:
    """ADRC, 8 deg step from 0 at sea state 3 for 60 s, twice in one pair:
    after fmi2Reset the unchanged sea-state code must be set again."""
    experiment, _ = step_experiment(step_deg=8.0, duration=60.0, strategy="ADRC", sea_state=3, disturbance_free=False)
    python, compiled, _ = run_both(fmu_pair, experiment, experiment)
    for a, b in zip(python, compiled):
        assert_bit_identical(a, b)
    assert_bit_identical(compiled[0], compiled[1])
    assert np.all(compiled[1]["plant.sea_state"] == 3)


def test_controller_not_told_the_sea_state_is_bit_identical(fmu_pair: tuple[Path, Path]) -> None:
    experiment = Experiment(
        stop_time=20.0,
        reference=STEP,
        sea_state=((0.0, 2), (10.0, 4)),
        plant_parameters={"seed": 5},
        controller_parameters={"strategy": 0},
        controller_knows_sea_state=False,
    )
    (python,), (compiled,), _ = run_both(fmu_pair, experiment)
    assert_bit_identical(python, compiled)
    assert np.all(compiled["controller.sea_state"] == -1)


def test_identity_map_file_runs_compiled(fmu_pair: tuple[Path, Path]) -> None:
    experiment, _ = step_experiment(step_deg=8.0, duration=10.0, strategy="PID")
    with ClosedLoop(*fmu_pair, connection_map=IDENTITY_MAP) as loop:
        assert loop.compiled_unavailable == ""
        result = loop.run(experiment)
        assert loop.last_loop == "compiled"
    with ClosedLoop(*fmu_pair, loop="python") as loop:
        assert_bit_identical(loop.run(experiment), result)
        assert loop.last_loop == "python"


def test_a_converting_connection_map_falls_back_to_python(nomoto_fmu: Path, controller_fmu: Path) -> None:
    experiment, _ = step_experiment(step_deg=8.0, duration=10.0, strategy="fusion")
    results = {}
    for loop in ("python", "compiled"):
        with ClosedLoop(nomoto_fmu, controller_fmu, connection_map=NOMOTO_MAP, loop=loop) as closed_loop:
            results[loop] = closed_loop.run(experiment)
            assert closed_loop.last_loop == "python"
            if loop == "compiled":
                assert "converts" in closed_loop.compiled_unavailable
    assert_bit_identical(results["python"], results["compiled"])
    assert "plant.HeadingDeg" in results["compiled"] and "plant.heading" in results["compiled"]


@pytest.mark.parametrize("loop", ["python", "compiled"])
def test_a_refused_call_names_the_phase_the_step_and_the_time(fmu_pair: tuple[Path, Path], loop: str) -> None:
    """A NaN reference from t = 1 s on: the controller refuses fmi2SetReal at
    step 100; the message is the same in both loops and the pair stays usable."""

    def reference(t: float) -> float:
        return math.nan if t >= 1.0 else 0.1

    with ClosedLoop(*fmu_pair, loop=loop) as closed_loop:
        with pytest.raises(CoSimulationError) as info:
            closed_loop.run(Experiment(stop_time=2.0, reference=reference))
        assert closed_loop.last_loop == loop
        assert str(info.value) == (
            "setting the controller inputs failed at step 100 (t = 1 s): fmi2SetReal failed with status 3 (error)."
        )
        assert type(info.value.__cause__).__name__ == "FMICallException"
        after = closed_loop.run(Experiment(stop_time=2.0, reference=0.1))
        assert closed_loop.last_loop == loop
    assert np.all(np.isfinite(after.heading))


def test_a_missing_library_falls_back_unless_required(
    fmu_pair: tuple[Path, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(cosim, "cosim_loop_library_path", lambda: tmp_path / "libcosim_loop.so")
    monkeypatch.delenv(REQUIRE_COMPILED_LOOP_ENV, raising=False)
    experiment = Experiment(stop_time=1.0, reference=0.1)
    with ClosedLoop(*fmu_pair) as loop:
        assert "not found" in loop.compiled_unavailable
        loop.run(experiment)
        assert loop.last_loop == "python"
    monkeypatch.setenv(REQUIRE_COMPILED_LOOP_ENV, "1")
    with pytest.raises(RuntimeError, match=REQUIRE_COMPILED_LOOP_ENV):
        ClosedLoop(*fmu_pair)
    with ClosedLoop(*fmu_pair, loop="python") as loop:  # asking for Python needs no library
        loop.run(experiment)
        assert loop.last_loop == "python"


def test_an_unknown_loop_is_refused(fmu_pair: tuple[Path, Path]) -> None:
    with pytest.raises(ValueError, match="loop must be one of"):
        ClosedLoop(*fmu_pair, loop="fortran")
