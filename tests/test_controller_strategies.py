"""ADRC, FOADRC and the hysteresis-switched fusion in closed loop with the
built plant FMU."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auvsim.cosim import ClosedLoop, CoSimResult, Experiment
from auvsim.profiles import StepReference

STEP = StepReference(initial=0.0, step=math.radians(8.0), time=0.0)
FUSED_SCHEDULE = ((0.0, 1), (12.0, 3), (24.0, 4))
PID, ADRC, FOADRC = 1, 2, 3


@pytest.fixture(scope="module")
def loop(fmu_pair: tuple[Path, Path]) -> ClosedLoop:
    with ClosedLoop(*fmu_pair) as closed_loop:
        yield closed_loop


def heading_error_deg(result: CoSimResult) -> np.ndarray:
    return np.degrees(result["controller.heading_error"])


def switches(result: CoSimResult) -> list[tuple[float, int, int]]:
    active = result["controller.active_strategy"]
    at = np.nonzero(np.diff(active))[0] + 1
    return [(float(result.time[k]), int(active[k - 1]), int(active[k])) for k in at]


@pytest.mark.parametrize("strategy", [PID, ADRC, FOADRC])
@pytest.mark.parametrize("code", [1, 3, 4])
def test_each_strategy_holds_an_8_degree_step(loop: ClosedLoop, strategy: int, code: int) -> None:
    for seed in (1, 2, 3):
        result = loop.run(
            Experiment(
                stop_time=60.0,
                reference=STEP,
                sea_state=((0.0, code),),
                plant_parameters={"seed": seed},
                controller_parameters={"strategy": strategy},
            )
        )
        e = heading_error_deg(result)[result.time >= 30.0]
        assert np.all(np.isfinite(e))
        assert np.max(np.abs(e)) < 6.0, f"strategy {strategy}, SS{code}, seed {seed}: peak {np.max(np.abs(e)):.2f} deg"
        assert abs(np.mean(e)) < 1.0
        assert np.all(result["controller.active_strategy"] == strategy)


def fused(loop: ClosedLoop, seed: int, **controller: float) -> CoSimResult:
    return loop.run(
        Experiment(
            stop_time=36.0,
            reference=STEP,
            sea_state=FUSED_SCHEDULE,
            plant_parameters={"seed": seed},
            controller_parameters={"strategy": 0, **controller},
        )
    )


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
def test_fusion_switches_twice_after_the_code_changes_without_a_rudder_jump(loop: ClosedLoop, seed: int) -> None:
    result = fused(loop, seed)
    events = switches(result)
    assert [(a, b) for _, a, b in events] == [(PID, ADRC), (ADRC, FOADRC)], events
    for (t, _, _), change in zip(events, (12.0, 24.0)):
        assert change < t <= change + 4.0, f"switch at {t} s for a code change at {change} s"
    assert int(result["controller.switch_count"][-1]) == 2
    rudder = np.degrees(result["controller.rudder_command"])
    steps = np.abs(np.diff(rudder))  # steps[k]: from t_k to t_k+1
    for t, _, _ in events:
        k = int(round(t / 0.01))
        at_switch = steps[k - 1]
        around = np.concatenate([steps[k - 101 : k - 1], steps[k : k + 100]]).max()
        assert at_switch <= around, f"rudder jump {at_switch:.3f} deg at {t} s > {around:.3f} deg around it"


def test_without_hysteresis_the_costs_alone_make_the_fusion_chatter(loop: ClosedLoop) -> None:
    """Pure objective-based switching (no schedule bias) at sea state 3: with
    rho = 0, no dwell time and no wait for the laws' commands to agree, the
    nearly equal J of ADRC and FOADRC swap the strategy again and again; the
    hysteresis and dwell time prevent it."""

    def count(**controller: float) -> int:
        result = loop.run(
            Experiment(
                stop_time=300.0,
                reference=math.radians(8.0),
                sea_state=((0.0, 3),),
                plant_parameters={"seed": 1, "initial_heading": math.radians(8.0)},
                controller_parameters={"strategy": 0, "schedule_bias": 0.0, **controller},
            )
        )
        return int(result["controller.switch_count"][-1])

    with_hysteresis = count()
    without = count(switch_hysteresis=0.0, dwell_time=0.0, switch_agreement=1.0e3)
    assert with_hysteresis <= 2, with_hysteresis
    # The shadows score disturbance rejection only, whose costs order the laws
    # steadily (FOADRC < ADRC < PID), so the swaps come from wave groups alone.
    assert without >= 5, without


def test_sea_state_estimate_matches_the_true_code_most_of_the_time(loop: ClosedLoop) -> None:
    """The estimated code follows a sea that changes during a hold (1 -> 3 ->
    4), judged from 60 s after each change. Pooled over seeds and phases it
    is right at least 90 % of the time; a single seed may read the
    neighbouring code while its realized sea sits at a boundary (seed 3's
    last 100 s have a wave moment of 0.78 of the nominal RMS, Hs 1.4 m
    against the 1.41 m boundary), so each seed is held to 75 %."""
    schedule = ((0.0, 1), (200.0, 3), (400.0, 4))
    ends = (200.0, 400.0, 600.0)
    pooled_hits = pooled_total = 0
    for seed in (1, 2, 3, 4, 5):
        result = loop.run(
            Experiment(
                stop_time=600.0,
                reference=math.radians(8.0),
                sea_state=schedule,
                plant_parameters={"seed": seed, "initial_heading": math.radians(8.0)},
                controller_parameters={"strategy": 0},
                controller_knows_sea_state=False,
            )
        )
        assert np.all(result["controller.sea_state"] == -1)
        used, t = result["controller.sea_state_used"], result.time
        hits = total = 0
        for (start, code), end in zip(schedule, ends):
            window = (t >= start + 60.0) & (t < end)
            hits += int(np.sum(used[window] == code))
            total += int(np.sum(window))
        assert hits / total >= 0.75, f"seed {seed}: {100 * hits / total:.1f} % correct"
        pooled_hits, pooled_total = pooled_hits + hits, pooled_total + total
    assert pooled_hits / pooled_total >= 0.9, f"{100 * pooled_hits / pooled_total:.1f} % correct"


def test_each_switch_is_a_log_events_line(fmu_pair: tuple[Path, Path], capfd: pytest.CaptureFixture[str]) -> None:
    with ClosedLoop(*fmu_pair, logging_on=True) as logged:
        fused(logged, 1)
    lines = [line for line in capfd.readouterr().out.splitlines() if "strategy switch" in line]
    assert len(lines) == 2, lines
    assert "PID -> ADRC" in lines[0] and "ADRC -> FOADRC" in lines[1]
    assert all("J_PID" in line and "sea state" in line for line in lines)
