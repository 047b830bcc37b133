"""The paper's sea trials (Section 4.2, Tables 6-7) in simulation: auvsim.sea_trials.

Fast unit tests of the window metrics on synthetic signals, then both
scenarios on the built FMUs with seeds 1-6 (a few seconds on 2 cores): the
turn goes the short way, the law switches once at the intended time between
the intended laws, the later law holds the heading better (RMSE and SSE
reduced on the seed mean), the heading stays near 300 deg, and the report
section and figures are written.

The bands come from 60 seeds (1-60) measured on the FMUs, i.e. ten blocks of
6 seeds, the size of this test; each bound is stated with its margin below.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auvsim import sea_trials as st
from auvsim import strategies

#: Seeds of the FMU tests: 6 per scenario keep the test to a few seconds.
SEEDS = range(1, 7)
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

# Lower bounds (%) of the reductions of the seed means (earlier law -> later law).
# Measured, 6-seed blocks of seeds 1-60 (min-max of the ten blocks; 60-seed value):
#   SS3 RMSE PID -> ADRC      50.9-65.8 % (58.9 %)   SS3 SSE 72.7-92.8 % (85.3 %)
#   SS4 RMSE ADRC -> FOADRC   48.4-58.8 % (52.6 %)   SS4 SSE 23.3-65.1 % (52.2 %)
# The RMSE is the wave-band oscillation, a robust property of each law: a
# bound of 25 % is half the lowest block, room for the controller's tuning to
# move while the paper's ordering still holds. SS3's SSE (PID's |mean e| is
# ~7x ADRC's) gets 30 %, under half its lowest block. SS4's SSE is the
# residue of averaging a small oscillation over 40 s (0.023 vs 0.011 deg,
# per-seed std as large as the mean); its blocks span 23-65 %, so only the
# paper's direction (> 0) is asserted; seeds 1-6 give the lowest block, 23 %.
MIN_REDUCTION: dict[tuple[str, str], float] = {
    ("ss3", "RMSE"): 25.0,
    ("ss3", "SSE"): 30.0,
    ("ss4", "RMSE"): 25.0,
    ("ss4", "SSE"): 0.0,
}
#: Largest |heading - 300 deg| (deg) in either window: the waves' swing about
#: the held heading, with room; a lost heading is tens of degrees.
MAX_WINDOW_DEVIATION_DEG = 5.0
#: Largest |seed-mean RMS heading - 300 deg| (deg): a standing offset like the
#: trial's (3-10 deg) fails it.
MAX_RMS_OFFSET_DEG = 0.5
#: The switch shows at the controller sample after the told code changes;
#: 2 s allows the supervisor to wait until the vehicle holds its heading.
SWITCH_TOLERANCE_S = 2.0


# ------------------------------------------------------------ synthetic signals


def _synthetic(offset: float, amplitude: float, period: float = 10.0, n: int = 40_001):
    """Unwrapped heading -60 deg + offset + amplitude sin over 4 whole periods."""
    time = np.linspace(0.0, 4.0 * period, n)
    heading = -60.0 + offset + amplitude * np.sin(2.0 * np.pi * time / period)
    return time, heading


@pytest.mark.parametrize("offset", [-2.0, 0.0, 1.5])
def test_window_metrics_on_a_known_signal(offset: float) -> None:
    amplitude = 3.0
    time, heading = _synthetic(offset, amplitude)
    m = st.window_metrics(time, heading, (0.0, 40.0))
    # Expressed around 300 deg: 300 + offset + a sin; e = -(offset + a sin).
    assert m.max == pytest.approx(300.0 + offset + amplitude, abs=1e-6)
    assert m.min == pytest.approx(300.0 + offset - amplitude, abs=1e-6)
    assert m.rms == pytest.approx(math.sqrt((300.0 + offset) ** 2 + amplitude**2 / 2.0), abs=1e-3)
    assert m.rmse == pytest.approx(math.sqrt(offset**2 + amplitude**2 / 2.0), abs=1e-3)
    assert m.sse == pytest.approx(abs(offset), abs=1e-3)


def test_window_metrics_reproduce_the_trials_sse_definition() -> None:
    """A standing offset with a small oscillation: SSE = 300 - RMS, as in Tables 6-7."""
    time, heading = _synthetic(-4.3, 1.6)
    m = st.window_metrics(time, heading, (0.0, 40.0))
    assert m.sse == pytest.approx(4.3, abs=1e-3)
    assert 300.0 - m.rms == pytest.approx(m.sse, abs=0.01)


def test_window_metrics_use_only_the_window() -> None:
    time = np.linspace(0.0, 100.0, 10_001)
    heading = np.where(time < 50.0, 0.0, -61.0)  # the turn happens outside the window
    m = st.window_metrics(time, heading, (60.0, 100.0))
    assert (m.max, m.min, m.rmse, m.sse) == pytest.approx((299.0, 299.0, 1.0, 1.0))
    with pytest.raises(ValueError):
        st.window_metrics(time, heading, (200.0, 300.0))


def test_heading_around_and_reductions() -> None:
    assert st.heading_around(np.array([-60.5, -59.5])) == pytest.approx([299.5, 300.5])
    assert st.heading_around(np.array([660.0])) == pytest.approx([300.0])
    assert st.reduction_percent(4.30, 3.00) == pytest.approx(30.23, abs=0.01)
    assert math.isnan(st.reduction_percent(0.0, 1.0))
    # The paper's stated reductions follow from its tables.
    for scenario in st.SCENARIOS:
        for metric in st.REDUCED_METRICS:
            table = st.PAPER_METRICS[scenario.key]
            derived = st.reduction_percent(table[scenario.earlier].get(metric), table[scenario.later].get(metric))
            published, _ = st.paper_reduction(scenario, metric)
            assert derived == pytest.approx(published, abs=0.15)


def _record(scenario: st.Scenario, heading_deg: np.ndarray, strategy: np.ndarray) -> st.TrialRecord:
    time = np.linspace(0.0, st.STOP_TIME, heading_deg.size)
    return st.TrialRecord(scenario.key, 1, time, heading_deg, np.zeros_like(time), strategy.astype(np.int8))


def test_analysis_rejects_the_long_way_round_and_a_wrong_law() -> None:
    scenario = st.scenario_by_key("ss3")
    n = 15_001
    time = np.linspace(0.0, st.STOP_TIME, n)
    laws = np.where(time < st.SWITCH_TIME + 0.005, 1, 2)
    short = _record(scenario, np.full(n, -60.0), laws)
    run = st.analyse_run(scenario, short)
    assert run.switches == ((pytest.approx(100.01), 1, 2),)
    assert run.earlier.sse == pytest.approx(0.0) and run.later.rms == pytest.approx(300.0)
    with pytest.raises(st.SeaTrialError, match="long way"):
        st.analyse_run(scenario, _record(scenario, np.linspace(0.0, 300.0, n), laws))
    with pytest.raises(st.SeaTrialError, match="not ADRC alone"):
        st.analyse_run(scenario, _record(scenario, np.full(n, -60.0), np.where(time < 120.0, 1, 2)))


def test_experiment_is_the_trials_setting() -> None:
    for scenario in st.SCENARIOS:
        exp = st.experiment(scenario, 7)
        assert exp.reference == pytest.approx(math.radians(300.0))
        assert exp.plant_parameters["initial_heading"] == 0.0
        assert exp.plant_parameters["speed"] == 1.5
        assert exp.plant_parameters["seed"] == 7
        assert exp.plant_parameters["wave_gain"] == st.CALIBRATION["wave_gain"][0]
        assert list(exp.sea_state) == [(0.0, scenario.sea_state)]
        assert list(exp.controller_sea_state) == [(0.0, scenario.code_before), (st.SWITCH_TIME, scenario.code_after)]
        assert exp.controller_parameters["strategy"] == 0
        assert exp.stop_time == st.STOP_TIME
    assert st.EARLIER_WINDOW == (60.0, 100.0) and st.LATER_WINDOW == (110.0, 150.0)


# ------------------------------------------------------------ on the FMUs


@pytest.fixture(scope="module")
def trials(fmu_pair) -> st.SeaTrialResults:
    plant, controller = fmu_pair
    return st.run_sea_trials(SEEDS, plant, controller, progress=False)


def test_both_scenarios_ran_for_every_seed(trials: st.SeaTrialResults) -> None:
    assert list(trials.summaries) == ["ss3", "ss4"]
    for summary in trials.summaries.values():
        assert [r.seed for r in summary.runs] == list(SEEDS)


def test_the_turn_goes_the_short_way(trials: st.SeaTrialResults) -> None:
    for key, runs in trials.records.items():
        for run in runs:
            assert np.max(run.heading_deg) < st.SHORT_TURN_LIMIT_DEG, (key, run.seed)
            # Arrived at 300 deg as -60 deg unwrapped, not +300 deg.
            settled = run.heading_deg[run.time >= st.EARLIER_WINDOW[0]]
            assert np.all(np.abs(settled + 60.0) < MAX_WINDOW_DEVIATION_DEG), (key, run.seed)


def test_the_law_switches_once_at_the_intended_time(trials: st.SeaTrialResults) -> None:
    codes = strategies.CODES
    for summary in trials.summaries.values():
        sc = summary.scenario
        for run in summary.runs:
            assert len(run.switches) == 1, (sc.key, run.seed, run.switches)
            ((time, before, after),) = run.switches
            assert (before, after) == (codes[sc.earlier], codes[sc.later]), (sc.key, run.seed)
            assert st.SWITCH_TIME <= time <= st.SWITCH_TIME + SWITCH_TOLERANCE_S, (sc.key, run.seed, time)


def test_the_later_law_holds_the_heading_better(trials: st.SeaTrialResults) -> None:
    for summary in trials.summaries.values():
        sc = summary.scenario
        for metric in st.REDUCED_METRICS:
            earlier, later = summary.earlier(metric).mean, summary.later(metric).mean
            assert later < earlier, (sc.key, metric, earlier, later)
            reduction = summary.reduction_of_means(metric)
            assert reduction > MIN_REDUCTION[(sc.key, metric)], (sc.key, metric, reduction)


def test_the_heading_stays_near_300_deg_in_the_windows(trials: st.SeaTrialResults) -> None:
    for summary in trials.summaries.values():
        for run in summary.runs:
            assert max(run.peak_error_earlier, run.peak_error_later) < MAX_WINDOW_DEVIATION_DEG
            for window in (run.earlier, run.later):
                assert 300.0 - MAX_WINDOW_DEVIATION_DEG < window.min <= window.max < 300.0 + MAX_WINDOW_DEVIATION_DEG
        for rms in (summary.earlier("RMS"), summary.later("RMS")):
            assert abs(rms.mean - 300.0) < MAX_RMS_OFFSET_DEG


def test_report_section_has_both_tables_and_the_papers_numbers(trials: st.SeaTrialResults) -> None:
    text = st.report_section(trials)
    assert text.startswith("## Sea trials in simulation (Section 4.2, Tables 6-7)")
    for heading in ("Table 6", "Table 7", "| Method |", "Max (deg)", "RMSE (deg)", "SSE (deg)"):
        assert heading in text
    assert text.count("| Method |") == 2
    for published in (
        "297.83",
        "292.67",
        "295.69",
        "4.46",
        "298.76",
        "3.12",
        "290.18",
        "10.63",
        "295.7",
        "4.52",
        "30.2 %",
        "57.5 %",
        "56.1 %",
    ):
        assert published in text, published
    assert "ours / paper" in text and "|mean e|" in text
    assert f"exactly one switch in {len(SEEDS)} of {len(SEEDS)} runs" in text
    assert "±" in text and "6 seeds" in text
    summary = st.format_summary(trials)
    assert "ss3" in summary and "ss4" in summary


def test_figures_are_written(trials: st.SeaTrialResults, tmp_path) -> None:
    paths = st.plot_sea_trials(trials, tmp_path)
    assert [p.name for p in paths] == [
        "fig10_sea_trial_overview.png",
        "fig11_sea_trial_ss3.png",
        "fig12_sea_trial_ss4.png",
    ]
    for path in paths:
        assert path.read_bytes()[:8] == PNG_SIGNATURE
    text = st.report_section(trials, paths, relative_to=tmp_path)
    assert "](fig11_sea_trial_ss3.png)" in text


def test_summary_values_are_per_seed_spreads(trials: st.SeaTrialResults) -> None:
    summary = trials.summaries["ss3"]
    rmse = [r.earlier.rmse for r in summary.runs]
    assert summary.earlier("RMSE").mean == pytest.approx(np.mean(rmse))
    assert summary.earlier("RMSE").std == pytest.approx(np.std(rmse))
    per_seed = [r.reduction("SSE") for r in summary.runs]
    assert summary.reduction_per_seed("SSE").mean == pytest.approx(np.mean(per_seed))
    assert dataclasses.is_dataclass(summary.runs[0].earlier)
