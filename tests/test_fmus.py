"""Integration tests of the built FMUs with FMPy: validation, each FMU alone,
the closed loop (PID step, angle wrapping) and fmi2Reset reproducibility.

Metrics follow docs/design.md, Scenarios and metrics (auvsim.metrics); the closed loop is the
Gauss-Seidel master of auvsim.cosim at h = 0.01 s.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from auvsim.cosim import ClosedLoop, CoSimResult, CoSimulationError, Experiment, simulate_closed_loop
from auvsim.angles import heading_error_deg, ssa
from auvsim.metrics import relative_heading, step_response_metrics
from auvsim.profiles import StepReference
from auvsim.scenarios import step_experiment
from auvsim.strategies import CODES

TWO_PI = 2.0 * math.pi


def assert_heading_wrapped(result: CoSimResult) -> None:
    """The plant's heading outputs stay in [0, 2 pi)."""
    for name in ("plant.heading", "plant.heading_measured"):
        values = result[name]
        assert np.all(np.isfinite(values)), name
        assert np.all((values >= 0.0) & (values < TWO_PI)), f"{name} outside [0, 2 pi)"


# ---------------------------------------------------------------- (a) validation


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
def test_validate_fmu_reports_no_problems(which: str, request: pytest.FixtureRequest) -> None:
    path: Path = request.getfixturevalue(which)
    assert validate_fmu(str(path)) == []


# ------------------------------------------------------------- (b) each FMU alone


@pytest.mark.parametrize("rudder_deg", [5.0, -5.0])
def test_plant_alone_rudder_sign_gives_yaw_rate_sign(plant_fmu: Path, rudder_deg: float) -> None:
    rudder = math.radians(rudder_deg)
    signals = np.array([(0.0, rudder), (20.0, rudder)], dtype=[("time", np.float64), ("rudder_command", np.float64)])
    result = simulate_fmu(
        str(plant_fmu),
        stop_time=20.0,
        output_interval=0.01,
        input=signals,
        output=["yaw_rate", "rudder_angle", "heading"],
    )
    r_end = float(result["yaw_rate"][-1])
    # Nomoto gain K = 0.916 1/s of the default hull: r -> K delta after ~4 T.
    assert np.sign(r_end) == np.sign(rudder), f"yaw rate {r_end} rad/s for rudder {rudder_deg} deg"
    assert abs(r_end) > 0.5 * 0.916 * abs(rudder)
    assert float(result["rudder_angle"][-1]) == pytest.approx(rudder, abs=1e-6)
    heading = result["heading"]
    assert np.all((heading >= 0.0) & (heading < TWO_PI))
    # The heading turned the way of the yaw rate.
    assert np.sign(float(ssa(heading[-1] - heading[0]))) == np.sign(rudder)


@pytest.mark.parametrize(
    ("reference_deg", "heading_deg"),
    [(10.0, 0.0), (0.0, 10.0), (10.0, 350.0), (350.0, 10.0), (300.0, 0.0)],
)
def test_controller_alone_rudder_sign_matches_error(
    controller_fmu: Path, reference_deg: float, heading_deg: float
) -> None:
    signals = np.array(
        [
            (0.0, math.radians(reference_deg), math.radians(heading_deg)),
            (2.0, math.radians(reference_deg), math.radians(heading_deg)),
        ],
        dtype=[("time", np.float64), ("heading_reference", np.float64), ("heading_measured", np.float64)],
    )
    result = simulate_fmu(
        str(controller_fmu),
        stop_time=2.0,
        output_interval=0.01,
        input=signals,
        start_values={"strategy": CODES["PID"]},
        output=["rudder_command", "heading_error", "active_strategy"],
    )
    expected_error = float(heading_error_deg(math.radians(reference_deg), math.radians(heading_deg)))
    assert math.degrees(float(result["heading_error"][-1])) == pytest.approx(expected_error, abs=1e-9)
    command = float(result["rudder_command"][-1])
    assert np.sign(command) == np.sign(expected_error), (
        f"rudder_command {math.degrees(command):.3f} deg for error {expected_error} deg"
    )
    assert int(result["active_strategy"][-1]) == 1


def test_plant_outputs_in_initialization_mode_reflect_initial_heading(plant_fmu: Path) -> None:
    """FMI 2.0: outputs read in Initialization Mode are computed from the parameters.

    A master (libcosim, OMSimulator, auvsim.cosim) reads the plant's initial
    heading in Initialization Mode and hands it to the controller before
    either leaves it.
    """
    from auvsim.slave import FmuSlave

    initial = math.radians(20.0)
    with FmuSlave(plant_fmu, "plant") as plant:
        plant.set_values({"initial_heading": initial})
        plant.setup_experiment(0.0, 10.0)
        plant.enter_initialization_mode()
        in_init = plant.get_values(["heading", "heading_measured"])
        plant.exit_initialization_mode()
        after = plant.get_values(["heading", "heading_measured"])
    assert after["heading"] == pytest.approx(initial, abs=1e-12)
    assert in_init["heading"] == pytest.approx(initial, abs=1e-12), (
        f"heading in Initialization Mode {math.degrees(in_init['heading']):.3f} deg, "
        f"expected initial_heading = 20 deg (it is {math.degrees(after['heading']):.3f} deg after exit)"
    )
    # The first sensor reading (seeded noise, 0.05 deg std) is the same one
    # whether it is read in Initialization Mode or after it.
    assert in_init["heading_measured"] == after["heading_measured"]
    assert in_init["heading_measured"] == pytest.approx(initial, abs=math.radians(0.3))


# --------------------------------------------------------- (c) closed-loop step


@pytest.fixture(scope="module")
def pid_step(fmu_pair: tuple[Path, Path]) -> tuple[CoSimResult, StepReference]:
    """The disturbance-free 8 deg PID step, 60 s, h = 0.01 s."""
    experiment, reference = step_experiment(step_deg=8.0, duration=60.0, strategy="PID")
    return simulate_closed_loop(experiment, *fmu_pair), reference


def test_closed_loop_pid_step_metrics(pid_step: tuple[CoSimResult, StepReference]) -> None:
    result, ref = pid_step
    m = step_response_metrics(
        result.time, result.heading, result.reference, ref.initial, ref.step, ref.time, (30.0, None)
    )
    assert 8.0 <= m.response_time <= 12.0, f"response time {m.response_time:.3f} s"
    assert m.overshoot_percent < 1.0, f"overshoot {m.overshoot_percent:.3f} %"
    assert m.steady_state.peak_abs < 0.05, f"steady-state peak |e| {m.steady_state.peak_abs:.4f} deg"
    assert_heading_wrapped(result)
    assert np.all(result["controller.active_strategy"] == 1)


def test_closed_loop_negative_step_mirrors_positive(
    fmu_pair: tuple[Path, Path], pid_step: tuple[CoSimResult, StepReference]
) -> None:
    positive, ref_pos = pid_step
    experiment, ref_neg = step_experiment(step_deg=-8.0, duration=60.0, initial_heading_deg=20.0)
    negative = simulate_closed_loop(experiment, *fmu_pair)
    m_pos = step_response_metrics(
        positive.time, positive.heading, positive.reference, ref_pos.initial, ref_pos.step, 0.0, (30.0, None)
    )
    m_neg = step_response_metrics(
        negative.time, negative.heading, negative.reference, ref_neg.initial, ref_neg.step, 0.0, (30.0, None)
    )
    assert m_neg.response_time == pytest.approx(m_pos.response_time, abs=0.02)
    assert m_neg.overshoot_percent == pytest.approx(m_pos.overshoot_percent, abs=0.05)
    assert m_neg.steady_state.peak_abs < 0.05


@pytest.mark.parametrize("heading_deg", [0.0, 100.0, 350.0])
def test_closed_loop_holding_course_away_from_north_is_quiet(fmu_pair: tuple[Path, Path], heading_deg: float) -> None:
    """Reference = initial heading: no rudder activity, whatever the heading (no derivative kick)."""
    experiment, _ = step_experiment(step_deg=0.0, duration=5.0, initial_heading_deg=heading_deg)
    result = simulate_closed_loop(experiment, *fmu_pair)
    peak_rudder = float(np.max(np.abs(np.degrees(result["controller.rudder_command"]))))
    peak_error = float(np.max(np.abs(heading_error_deg(result.reference, result.heading))))
    assert peak_rudder < 1e-6, f"rudder command up to {peak_rudder:.3f} deg holding {heading_deg} deg"
    assert peak_error < 1e-6, f"heading error up to {peak_error:.4f} deg holding {heading_deg} deg"


# ------------------------------------------------------- (d) angle wrapping


def _run_heading_change(
    fmu_pair: tuple[Path, Path], initial_deg: float, step_deg: float, duration: float
) -> tuple[CoSimResult, StepReference]:
    experiment, reference = step_experiment(
        step_deg=step_deg, duration=duration, initial_heading_deg=initial_deg, strategy="PID"
    )
    return simulate_closed_loop(experiment, *fmu_pair), reference


def test_300_deg_reference_turns_the_short_way(fmu_pair: tuple[Path, Path]) -> None:
    # Reference 300 deg from heading 0: the short way is 60 deg to port.
    result, ref = _run_heading_change(fmu_pair, 0.0, 300.0, 60.0)
    assert math.degrees(ref.final) == pytest.approx(300.0)
    heading_deg = np.degrees(result.heading)
    e_end = float(heading_error_deg(ref.final, result.heading[-1]))
    assert abs(e_end) < 1.0, f"final heading {heading_deg[-1]:.3f} deg, error {e_end:.3f} deg"
    through_south = (heading_deg > 90.0) & (heading_deg < 270.0)
    assert not np.any(through_south), (
        f"heading passed through 180 deg (first at t = {result.time[np.argmax(through_south)]:.2f} s)"
    )
    rel_deg = np.degrees(relative_heading(result.heading, ref.initial))
    assert rel_deg.min() > -90.0 and rel_deg.max() < 1.0, (
        f"relative heading {rel_deg.min():.2f}..{rel_deg.max():.2f} deg"
    )
    assert_heading_wrapped(result)


def test_crossing_north_350_to_10_deg(fmu_pair: tuple[Path, Path]) -> None:
    result, ref = _run_heading_change(fmu_pair, 350.0, 20.0, 40.0)
    assert math.degrees(ref.final) == pytest.approx(10.0)
    e_end = float(heading_error_deg(ref.final, result.heading[-1]))
    assert abs(e_end) < 1.0, f"final heading {math.degrees(result.heading[-1]):.3f} deg, error {e_end:.3f} deg"
    heading_deg = np.degrees(result.heading)
    assert not np.any((heading_deg > 90.0) & (heading_deg < 270.0)), "heading went the long way round"
    rel_deg = np.degrees(relative_heading(result.heading, ref.initial))
    assert rel_deg.min() > -1.0 and rel_deg.max() < 21.0, (
        f"relative heading {rel_deg.min():.2f}..{rel_deg.max():.2f} deg"
    )
    # A 20 deg step behaves like a step: it reaches 95 % and settles.
    m = step_response_metrics(result.time, result.heading, result.reference, ref.initial, ref.step, 0.0, (30.0, None))
    assert not math.isnan(m.response_time)
    assert m.steady_state.peak_abs < 0.05
    assert_heading_wrapped(result)


# ------------------------------------------------------------- (e) fmi2Reset


def _reset_experiment(initial_deg: float, step_deg: float, sea_state: int, seed: int) -> Experiment:
    """A short run; ``seed`` (and noise parameters) only where the plant declares them."""
    experiment, _ = step_experiment(
        step_deg=step_deg, duration=15.0, initial_heading_deg=initial_deg, sea_state=sea_state, disturbance_free=False
    )
    return Experiment(
        stop_time=experiment.stop_time,
        step_size=experiment.step_size,
        reference=experiment.reference,
        sea_state=experiment.sea_state,
        plant_parameters=experiment.plant_parameters,
        controller_parameters=experiment.controller_parameters,
        plant_parameters_if_declared={"seed": seed},
    )


def _assert_identical(a: CoSimResult, b: CoSimResult) -> None:
    assert a.names == b.names
    assert np.array_equal(a.time, b.time)
    for name in a.names:
        assert np.array_equal(a[name], b[name]), f"{name} differs after fmi2Reset"


def test_reset_between_runs_reproduces_results(fmu_pair: tuple[Path, Path]) -> None:
    run_a = _reset_experiment(0.0, 8.0, sea_state=3, seed=7)
    run_b = _reset_experiment(100.0, -30.0, sea_state=4, seed=11)
    with ClosedLoop(*fmu_pair) as loop:
        first = loop.run(run_a)
        other = loop.run(run_b)  # fmi2Reset before it
        again = loop.run(run_a)  # and before this one
    _assert_identical(first, again)
    assert not np.array_equal(first.heading, other.heading)
    # A fresh instance gives the same numbers as a reset one.
    _assert_identical(first, simulate_closed_loop(run_a, *fmu_pair))


def test_back_to_back_runs_at_the_same_sea_state_after_reset(fmu_pair: tuple[Path, Path]) -> None:
    """What every campaign worker does: fmi2Reset restores the sea_state start
    values (0), so the master must set the unchanged code again."""
    run = _reset_experiment(0.0, 8.0, sea_state=3, seed=7)
    with ClosedLoop(*fmu_pair) as loop:
        first, second = loop.run(run), loop.run(run)
    _assert_identical(first, second)
    assert np.all(second["plant.sea_state"] == 3) and np.all(second["controller.sea_state_used"] == 3)


def test_a_refused_call_in_the_loop_names_the_call_and_the_step(fmu_pair: tuple[Path, Path]) -> None:
    """The loop calls the C functions directly; a refused call still raises,
    naming the phase, the function and the step, and the pair stays usable."""

    def reference(t: float) -> float:
        return math.nan if t >= 1.0 else 0.1

    with ClosedLoop(*fmu_pair) as loop:
        with pytest.raises(
            CoSimulationError,
            match=r"setting the controller inputs failed at step 100 "
            r"\(t = 1 s\): fmi2SetReal failed with status 3",
        ):
            loop.run(Experiment(stop_time=2.0, reference=reference))
        after = loop.run(Experiment(stop_time=2.0, reference=0.1))
    assert np.all(np.isfinite(after.heading))
