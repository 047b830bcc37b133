"""Unit tests of auvsim.metrics on synthetic signals with known answers (no FMU)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvsim.metrics import (
    WAVE_FREQUENCY,
    WAVE_PERIOD,
    HeadingStatistics,
    SteadyStateError,
    centered_moving_average,
    heading_statistics,
    low_frequency_heading,
    low_frequency_overshoot_percent,
    overshoot_percent,
    relative_heading,
    response_time,
    rms,
    rmse,
    segment_steady_errors,
    steady_state_error,
    step_response_metrics,
    switch_statistics,
    wave_window_samples,
)
from auvsim.profiles import StepReference, sea_state_series, validate_schedule


def test_relative_heading_unwraps_across_zero() -> None:
    # 350 deg -> 10 deg through 0: relative to 350 deg it is 0 -> +20 deg.
    psi_deg = np.concatenate([np.linspace(350.0, 359.9, 100), np.linspace(0.0, 10.0, 101)])
    rel = np.degrees(relative_heading(np.radians(psi_deg), math.radians(350.0)))
    assert rel[0] == pytest.approx(0.0, abs=1e-9)
    assert rel[-1] == pytest.approx(20.0, abs=1e-9)
    assert np.all(np.diff(rel) > 0.0)


# ---------------------------------------------------------- response time


def test_response_time_first_order_is_3_tau() -> None:
    # y = 1 - exp(-t/tau) reaches 95 % at tau * ln 20 = 2.9957 tau (the "3 tau" rule).
    tau, step = 2.0, math.radians(8.0)
    t = np.arange(0.0, 30.0, 0.01)
    y = step * (1.0 - np.exp(-t / tau))
    expected = tau * math.log(20.0)
    assert response_time(t, y, step) == pytest.approx(expected, abs=1e-4)
    assert response_time(t, y, step) == pytest.approx(3 * tau, rel=2e-3)


def test_response_time_interpolates_between_samples() -> None:
    # A ramp y = t sampled every 1 s crosses 0.95 * 10 = 9.5 between 9 and 10.
    t = np.arange(0.0, 20.0, 1.0)
    y = np.minimum(t, 10.0)
    assert response_time(t, y, 10.0) == pytest.approx(9.5, abs=1e-12)


def test_response_time_negative_step_and_delayed_step() -> None:
    tau, step, t_step = 1.5, -math.radians(20.0), 5.0
    t = np.arange(0.0, 40.0, 0.01)
    y = np.where(t >= t_step, step * (1.0 - np.exp(-(t - t_step) / tau)), 0.0)
    assert response_time(t, y, step, step_time=t_step) == pytest.approx(tau * math.log(20.0), abs=1e-4)


def test_response_time_never_reached_is_nan() -> None:
    t = np.linspace(0.0, 10.0, 101)
    assert math.isnan(response_time(t, 0.5 * np.ones_like(t), 1.0))


# --------------------------------------------------------------- overshoot


def test_overshoot_of_second_order_response() -> None:
    # Underdamped 2nd order: overshoot = exp(-zeta pi / sqrt(1 - zeta^2)).
    zeta, wn, step = 0.5, 1.0, 8.0
    t = np.arange(0.0, 60.0, 0.001)
    wd = wn * math.sqrt(1.0 - zeta**2)
    phi = math.acos(zeta)
    y = step * (1.0 - np.exp(-zeta * wn * t) * np.sin(wd * t + phi) / math.sqrt(1.0 - zeta**2))
    expected = 100.0 * math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta**2))  # 16.30 %
    assert overshoot_percent(y, step) == pytest.approx(expected, rel=1e-4)
    # Sign-aware: the mirrored response to a negative step has the same overshoot.
    assert overshoot_percent(-y, -step) == pytest.approx(expected, rel=1e-4)


def test_overshoot_known_peak_and_explicit_final() -> None:
    y = np.array([0.0, 4.0, 8.4, 8.1, 8.0, 8.0])
    assert overshoot_percent(y, 8.0) == pytest.approx(5.0)
    assert overshoot_percent(y, 8.0, final=8.2) == pytest.approx(2.5)


def test_no_overshoot_for_monotone_response() -> None:
    t = np.linspace(0.0, 20.0, 2001)
    assert overshoot_percent(1.0 - np.exp(-t), 1.0) == 0.0
    assert overshoot_percent(-(1.0 - np.exp(-t)), -1.0) == 0.0


# ------------------------------------------------------ steady-state error


def test_steady_state_error_statistics() -> None:
    t = np.arange(0.0, 100.0, 0.01)
    e = 0.1 + 0.2 * np.sin(2 * math.pi * t)  # bias 0.1, amplitude 0.2 (deg)
    e[t < 30.0] = 50.0  # the transient, outside the window
    sse = steady_state_error(t, e, (30.0, None))
    assert sse.peak_abs == pytest.approx(0.3, abs=1e-6)
    assert sse.abs_mean == pytest.approx(0.1, abs=1e-3)
    assert sse.rms == pytest.approx(math.sqrt(0.1**2 + 0.2**2 / 2), abs=1e-3)
    # mean |0.1 + 0.2 sin|: numerically, on a fine grid.
    phase = np.linspace(0.0, 2 * math.pi, 200001)
    assert sse.mean_abs == pytest.approx(float(np.mean(np.abs(0.1 + 0.2 * np.sin(phase)))), abs=1e-3)
    bounded = steady_state_error(t, e, (30.0, 40.0))
    assert bounded.peak_abs == pytest.approx(0.3, abs=1e-6)


def test_steady_state_error_empty_window() -> None:
    with pytest.raises(ValueError):
        steady_state_error(np.arange(10.0), np.zeros(10), (20.0, None))


def test_step_response_metrics_across_north() -> None:
    # First-order 20 deg step from 350 deg to 10 deg, crossing 0/360.
    tau = 2.0
    t = np.arange(0.0, 60.0, 0.01)
    psi = np.radians(350.0 + 20.0 * (1.0 - np.exp(-t / tau))) % (2 * math.pi)
    ref = StepReference(math.radians(350.0), math.radians(20.0))
    reference = np.array([ref(x) for x in t])
    m = step_response_metrics(t, psi, reference, ref.initial, ref.step, 0.0, (30.0, None))
    assert m.response_time == pytest.approx(tau * math.log(20.0), abs=1e-4)
    assert m.overshoot_percent == 0.0
    assert m.steady_state.peak_abs < 20.0 * math.exp(-30.0 / tau) * 1.01


# ----------------------------------------------------------------- profiles


def test_step_reference_wraps() -> None:
    ref = StepReference(math.radians(350.0), math.radians(20.0), time=1.0)
    assert ref(0.5) == pytest.approx(math.radians(350.0))
    assert ref(1.0) == pytest.approx(math.radians(10.0))
    assert 0.0 <= ref.final < 2 * math.pi


def test_sea_state_schedule() -> None:
    schedule = [(0.0, 1), (12.0, 3), (24.0, 4)]
    times = 0.0 + np.arange(3601) * 0.01
    codes = sea_state_series(schedule, times)
    assert codes[0] == 1 and codes[1199] == 1
    assert codes[1200] == 3 and codes[2399] == 3  # t = 12.0 exactly switches
    assert codes[2400] == 4 and codes[-1] == 4
    with pytest.raises(ValueError):
        validate_schedule([(0.0, 1), (0.0, 2)])
    with pytest.raises(ValueError):
        validate_schedule([(0.0, 10)])


# ------------------------------------------- centered moving average (Table 5)


def _second_order(t: np.ndarray, zeta: float, wn: float, step: float) -> np.ndarray:
    """Underdamped 2nd-order step response; its overshoot is exp(-zeta pi / sqrt(1 - zeta^2))."""
    wd = wn * math.sqrt(1.0 - zeta**2)
    phi = math.acos(zeta)
    return step * (1.0 - np.exp(-zeta * wn * t) * np.sin(wd * t + phi) / math.sqrt(1.0 - zeta**2))


def _second_order_overshoot(zeta: float) -> float:
    return 100.0 * math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta**2))


def test_centered_moving_average_known_values_and_shrinking_edges() -> None:
    x = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    np.testing.assert_allclose(centered_moving_average(x, 3), [1.5, 2.0, 3.0, 4.0, 4.5], atol=1e-12)
    # An even window is odd-ised: 4 -> 5 samples.
    np.testing.assert_allclose(centered_moving_average(x, 4), [2.0, 2.5, 3.0, 3.5, 4.0], atol=1e-12)
    np.testing.assert_allclose(centered_moving_average(x, 5), [2.0, 2.5, 3.0, 3.5, 4.0], atol=1e-12)
    # 0 and 1 are the identity; a window wider than the signal is the mean everywhere.
    np.testing.assert_array_equal(centered_moving_average(x, 0), x)
    np.testing.assert_array_equal(centered_moving_average(x, 1), x)
    np.testing.assert_allclose(centered_moving_average(x, 100), np.full(5, 3.0), atol=1e-12)
    assert centered_moving_average(np.array([]), 5).size == 0
    assert centered_moving_average(x, np.int64(3)).shape == x.shape
    with pytest.raises(ValueError):
        centered_moving_average(x, -1)
    with pytest.raises(ValueError):
        centered_moving_average(np.ones((2, 3)), 3)
    with pytest.raises(TypeError):
        centered_moving_average(x, 2.5)  # type: ignore[arg-type]


def test_centered_moving_average_is_zero_phase() -> None:
    # A ramp passes unchanged away from the ends (no lag); a causal average of
    # the same length would lag it by half a window (3.925 s).
    t = np.arange(0.0, 60.0, 0.01)
    w = wave_window_samples(t)
    m = w // 2
    ramp = 0.5 * t + 3.0
    y = centered_moving_average(ramp, w)
    np.testing.assert_allclose(y[m:-m], ramp[m:-m], atol=1e-9)
    # A symmetric bump keeps its peak where it was.
    bump = np.exp(-0.5 * ((t - 25.0) / 3.0) ** 2)
    assert t[int(np.argmax(centered_moving_average(bump, w)))] == pytest.approx(25.0, abs=1e-9)


def test_wave_window_is_one_wave_period() -> None:
    assert WAVE_FREQUENCY == 0.8
    assert WAVE_PERIOD == pytest.approx(7.853981634, abs=1e-9)
    assert wave_window_samples(np.arange(0.0, 36.0, 0.01)) == 785  # round(7.854 / 0.01)
    assert wave_window_samples(np.arange(0.0, 36.0, 0.05)) == 157
    assert wave_window_samples(np.arange(0.0, 36.0, 0.01), 0.0) == 0


def test_centered_moving_average_removes_the_wave_band() -> None:
    # An 8 deg step plus waves at w0 and its harmonic: away from the step and the
    # ends (half a window) the filter returns the step to < 1e-3 of the step.
    t = np.arange(0.0, 80.0, 0.01)
    step, t_step = 8.0, 30.0
    clean = np.where(t >= t_step, step, 0.0)
    waves = 1.5 * np.sin(WAVE_FREQUENCY * t + 0.3) + 0.5 * np.sin(2.0 * WAVE_FREQUENCY * t + 1.1)
    y = centered_moving_average(clean + waves, wave_window_samples(t))
    half = WAVE_PERIOD / 2.0
    interior = (np.abs(t - t_step) > half) & (t > half) & (t < t[-1] - half)
    assert np.max(np.abs(y - clean)[interior]) < 1e-3 * step
    # Without the filter the waves are 25 % of the step.
    assert np.max(np.abs(waves)[interior]) > 0.2 * step


# -------------------------------------------- overshoot under waves (Table 5)


def test_low_frequency_overshoot_of_one_clean_run_is_overshoot_percent() -> None:
    t = np.arange(0.0, 60.0, 0.01)
    zeta, wn, step = 0.5, 1.0, 8.0
    y = _second_order(t, zeta, wn, step)
    final = float(np.mean(y[t >= 30.0]))
    expected = overshoot_percent(y, step, final=final)
    assert expected == pytest.approx(_second_order_overshoot(zeta), rel=1e-3)
    # 1 x N with no filter (wave_period 0): exactly overshoot_percent.
    assert low_frequency_overshoot_percent(t, y[np.newaxis, :], step, wave_period=0.0) == pytest.approx(
        expected, rel=1e-12
    )
    assert low_frequency_overshoot_percent(t, y, step, wave_period=0.0) == pytest.approx(expected, rel=1e-12)
    assert low_frequency_overshoot_percent(t, -y[np.newaxis, :], -step, wave_period=0.0) == pytest.approx(
        expected, rel=1e-12
    )
    # The one-period filter rounds this narrow (3.6 s) peak: less, never more.
    filtered = low_frequency_overshoot_percent(t, y[np.newaxis, :], step)
    assert 0.0 < filtered < expected


def test_low_frequency_overshoot_of_a_plateau_is_unchanged_by_the_filter() -> None:
    # Up to 8.2 deg, 20 s there (longer than a wave period), then down to 8.0:
    # the filtered and raw overshoots are both 2.5 %.
    t = np.arange(0.0, 100.0, 0.01)
    y = np.interp(t, [0.0, 5.0, 25.0, 35.0, 100.0], [0.0, 8.2, 8.2, 8.0, 8.0])
    raw = overshoot_percent(y, 8.0, final=float(np.mean(y[t >= 50.0])))
    assert raw == pytest.approx(2.5, abs=1e-9)
    lf = low_frequency_overshoot_percent(t, y[np.newaxis, :], 8.0, final_window=(50.0, None))
    assert lf == pytest.approx(2.5, abs=1e-9)
    lf_neg = low_frequency_overshoot_percent(t, -y[np.newaxis, :], -8.0, final_window=(50.0, None))
    assert lf_neg == pytest.approx(2.5, abs=1e-9)


def test_low_frequency_overshoot_under_waves_over_40_seeds() -> None:
    # A slow 2nd-order response (zeta 0.6: 9.48 % overshoot, peak at 39 s) under
    # zero-mean waves at w0 and 2 w0 with random phases, one set per seed.
    t = np.arange(0.0, 200.0, 0.01)
    zeta, wn, step = 0.6, 0.1, 8.0
    clean = _second_order(t, zeta, wn, step)
    rng = np.random.default_rng(20240613)
    phases = rng.uniform(0.0, 2.0 * math.pi, size=(40, 2))
    waves = 2.0 * np.sin(WAVE_FREQUENCY * t[np.newaxis, :] + phases[:, :1]) + 0.7 * np.sin(
        2.0 * WAVE_FREQUENCY * t[np.newaxis, :] + phases[:, 1:]
    )
    headings = clean[np.newaxis, :] + waves
    # The final window stops half a wave period before the end: there the
    # one-sided window lets the waves through (checked at the end of the test).
    final_window = (150.0, 196.0)

    clean_lf = low_frequency_overshoot_percent(t, clean[np.newaxis, :], step, final_window=final_window)
    # The filter lowers this broad peak by only ~ psi'' T^2 / 24 (0.2 % of the step).
    assert clean_lf == pytest.approx(_second_order_overshoot(zeta), abs=0.3)
    assert clean_lf < _second_order_overshoot(zeta)

    lf = low_frequency_overshoot_percent(t, headings, step, final_window=final_window)
    assert lf == pytest.approx(clean_lf, abs=0.02)
    lf_neg = low_frequency_overshoot_percent(t, -headings, -step, final_window=final_window)
    assert lf_neg == pytest.approx(clean_lf, abs=0.02)
    # The seed mean alone, unfiltered, still carries the waves...
    seed_mean_raw = low_frequency_overshoot_percent(t, headings, step, wave_period=0.0, final_window=final_window)
    assert abs(seed_mean_raw - clean_lf) > 0.5
    # ...and one seed's raw overshoot is dominated by them.
    assert overshoot_percent(headings[0], step, final=float(np.mean(headings[0][t >= 150.0]))) > clean_lf + 20.0
    # To the end of the run the one-sided edge leaks some wave into psi_final.
    to_end = low_frequency_overshoot_percent(t, headings, step, final_window=(150.0, None))
    assert to_end == pytest.approx(clean_lf, abs=0.1)
    # Away from the ends the low-frequency heading is the filtered clean
    # response to < 1e-3 deg; within half a window of the ends it is not.
    m = wave_window_samples(t) // 2
    gap = np.abs(low_frequency_heading(t, headings) - centered_moving_average(clean, 2 * m + 1))
    assert np.max(gap[m:-m]) < 1e-3
    assert np.max(gap[-m:]) > 0.05


def test_low_frequency_overshoot_rejects_bad_input() -> None:
    t = np.arange(0.0, 10.0, 0.01)
    y = np.ones((2, t.size))
    with pytest.raises(ValueError):
        low_frequency_overshoot_percent(t, y, 0.0)
    with pytest.raises(ValueError):
        low_frequency_overshoot_percent(t, y, 1.0, final_window=(30.0, None))  # empty window
    with pytest.raises(ValueError):
        low_frequency_overshoot_percent(t[:-1], y, 1.0, final_window=(5.0, None))


# ------------------------------------------ RMS, RMSE, Max, Min, SSE (Tables 6-7)


def test_rms_and_rmse() -> None:
    t = np.arange(0.0, 10.0, 0.001)
    assert rms(3.0 * np.sin(2.0 * math.pi * t)) == pytest.approx(3.0 / math.sqrt(2.0), rel=1e-9)
    assert rms([-2.0, -2.0, -2.0]) == pytest.approx(2.0)
    assert rms([3.0, 4.0]) == pytest.approx(math.sqrt(12.5))
    with pytest.raises(ValueError):
        rms([])
    # The error is wrapped: 359 deg against 1 deg is 2 deg, not 358 deg.
    assert rmse(359.0, 1.0) == pytest.approx(2.0, abs=1e-12)
    assert rmse([359.0, 2.0], [1.0, 0.0]) == pytest.approx(2.0, abs=1e-12)
    assert rmse([10.0, 14.0], 12.0) == pytest.approx(2.0)


def test_heading_statistics_known_sine() -> None:
    # 10 + 2 sin(2 pi t / 10) over whole periods against a 10 deg reference.
    t = np.arange(0.0, 100.0, 0.01)
    psi = 10.0 + 2.0 * np.sin(2.0 * math.pi * t / 10.0)
    stats = heading_statistics(t, psi, 10.0, (50.0, None))
    assert isinstance(stats, HeadingStatistics)
    assert stats.max == pytest.approx(12.0, abs=1e-9)
    assert stats.min == pytest.approx(8.0, abs=1e-9)
    assert stats.rms == pytest.approx(math.sqrt(100.0 + 2.0), rel=1e-9)
    assert stats.rmse == pytest.approx(math.sqrt(2.0), rel=1e-9)
    assert stats.sse == pytest.approx(2.0, abs=1e-9)  # peak |e|, not a sum


def test_heading_statistics_sse_is_the_steady_window_peak() -> None:
    t = np.arange(0.0, 60.0, 0.01)
    ref = np.full_like(t, 8.0)
    psi = 8.0 * (1.0 - np.exp(-t / 2.0))
    psi[t >= 40.0] += 0.25 * np.sin(2.0 * math.pi * t[t >= 40.0])
    stats = heading_statistics(t, psi, ref, (40.0, None))
    assert stats.sse == pytest.approx(steady_state_error(t, ref - psi, (40.0, None)).peak_abs)
    assert stats.sse == pytest.approx(0.25, abs=1e-6)
    assert stats.min == 0.0
    assert stats.rmse == pytest.approx(rms(ref - psi))
    # Wrapped error: a 359 deg heading against 1 deg.
    wrapped = heading_statistics(t, np.full_like(t, 359.0), 1.0, (40.0, None))
    assert wrapped.rmse == pytest.approx(2.0) and wrapped.sse == pytest.approx(2.0)
    assert wrapped.max == 359.0 and wrapped.min == 359.0


# --------------------------------------------------------------- switching


def _ramp_with_jumps(t: np.ndarray, jumps: dict[int, float], slope: float = 0.5) -> np.ndarray:
    """``slope * t`` (deg) plus a jump of ``jumps[k]`` from sample ``k`` on."""
    r = slope * t
    for k, jump in jumps.items():
        r[k:] += jump
    return r


def test_switch_statistics_staircase() -> None:
    t = np.arange(3601) * 0.01  # 0 .. 36 s
    strategy = np.zeros(t.size, dtype=np.int64)
    strategy[1000:] = 1  # 10 s: 0 -> 1
    strategy[1600:] = 2  # 16 s: 1 -> 2
    strategy[3000:] = 1  # 30 s: 2 -> 1
    rudder = _ramp_with_jumps(t, {1000: 3.0, 1600: -5.0, 3000: 2.0})  # ramp steps are 0.005 deg
    stats = switch_statistics(t, strategy, rudder)
    assert stats.count == 3
    assert stats.times == pytest.approx((10.0, 16.0, 30.0))
    assert [(e.from_strategy, e.to_strategy) for e in stats.events] == [(0, 1), (1, 2), (2, 1)]
    assert [e.rudder_jump_deg for e in stats.events] == pytest.approx([3.005, 4.995, 2.005])
    assert [e.max_neighbour_change_deg for e in stats.events] == pytest.approx([0.005] * 3)
    assert stats.min_dwell_s == pytest.approx(6.0)  # dwells 10 (from the start), 6, 14
    assert stats.time_in_saturation_s == 0.0
    # The dwell from the start counts: an early first switch sets the minimum.
    early = strategy.copy()
    early[:150] = 5
    assert switch_statistics(t, early, rudder).min_dwell_s == pytest.approx(1.5)


def test_switch_statistics_chattering_shows_in_the_neighbourhood() -> None:
    t = np.arange(3601) * 0.01
    strategy = np.zeros(t.size, dtype=np.int64)
    strategy[3000:3050] = 1  # 30.0 s: 0 -> 1, 30.5 s: 1 -> 0
    rudder = _ramp_with_jumps(t, {3000: 2.0, 3050: -2.0})
    stats = switch_statistics(t, strategy, rudder, neighbourhood=1.0)
    assert stats.count == 2
    assert stats.times == pytest.approx((30.0, 30.5))
    assert stats.min_dwell_s == pytest.approx(0.5)
    assert [e.rudder_jump_deg for e in stats.events] == pytest.approx([2.005, 1.995])
    # Within +-1 s each switch sees the other one's jump.
    assert [e.max_neighbour_change_deg for e in stats.events] == pytest.approx([1.995, 2.005])
    # Within +-0.25 s only the ramp.
    narrow = switch_statistics(t, strategy, rudder, neighbourhood=0.25)
    assert [e.max_neighbour_change_deg for e in narrow.events] == pytest.approx([0.005, 0.005])
    # A neighbourhood shorter than a step holds no other step.
    assert math.isnan(switch_statistics(t, strategy, rudder, neighbourhood=0.0).events[0].max_neighbour_change_deg)


def test_switch_statistics_fewer_than_two_switches() -> None:
    t = np.arange(1001) * 0.01
    none = switch_statistics(t, np.zeros(t.size, dtype=np.int64), np.zeros(t.size))
    assert none.count == 0 and none.events == () and math.isinf(none.min_dwell_s)
    one = switch_statistics(t, (t >= 5.0).astype(np.int64), np.zeros(t.size))
    assert one.count == 1 and one.times == pytest.approx((5.0,)) and math.isinf(one.min_dwell_s)
    with pytest.raises(ValueError):
        switch_statistics(t, np.zeros(10, dtype=np.int64), np.zeros(t.size))


def test_time_in_saturation_of_a_clipped_ramp() -> None:
    # 10 t - 50 clipped to +-25 deg on 0..10 s: saturated for t <= 2.5 and
    # t >= 7.5, i.e. 251 + 251 samples of 0.01 s.
    t = np.arange(1001) * 0.01
    rudder = np.clip(10.0 * t - 50.0, -25.0, 25.0)
    strategy = np.zeros(t.size, dtype=np.int64)
    stats = switch_statistics(t, strategy, rudder)
    assert stats.time_in_saturation_s == pytest.approx(5.02, abs=1e-9)
    assert switch_statistics(t, strategy, rudder, rudder_limit_deg=30.0).time_in_saturation_s == 0.0
    # A limit of 20 deg: |10 t - 50| >= 20 for t <= 3 and t >= 7 (301 + 301 samples).
    assert switch_statistics(t, strategy, rudder, rudder_limit_deg=20.0).time_in_saturation_s == pytest.approx(
        6.02, abs=1e-9
    )


# ----------------------------------------------- steady-state error per segment


def test_segment_steady_errors_of_the_sea_state_schedule() -> None:
    t = np.arange(3601) * 0.01  # 0 .. 36 s: SS1 0-12, SS3 12-24, SS4 24-36
    segments = [(0.0, 12.0), (12.0, 24.0), (24.0, 36.0)]
    e = np.select([t < 12.0, t < 24.0], [0.1 * np.sin(2.0 * math.pi * t), 0.5], -1.0)
    transient = np.zeros_like(t, dtype=bool)
    for start, _ in segments:
        transient |= (t >= start) & (t < start + 4.0)
    settled = np.where(transient, 50.0, e)
    out = segment_steady_errors(t, settled, segments, settle=4.0)
    assert len(out) == 3 and all(isinstance(s, SteadyStateError) for s in out)
    assert out[0].peak_abs == pytest.approx(0.1, abs=1e-6)
    assert out[0].rms == pytest.approx(0.1 / math.sqrt(2.0), rel=1e-3)
    assert out[1].peak_abs == pytest.approx(0.5) and out[1].abs_mean == pytest.approx(0.5)
    assert out[2].peak_abs == pytest.approx(1.0) and out[2].abs_mean == pytest.approx(1.0)
    assert out[2].mean_abs == pytest.approx(1.0) and out[2].rms == pytest.approx(1.0)
    # The same numbers as steady_state_error on the window just before the end.
    assert out[1] == steady_state_error(t, settled, (16.0, 23.995))


def test_segment_steady_errors_end_is_excluded() -> None:
    t = np.arange(3601) * 0.01
    e = np.where(t < 12.0, 0.1, 0.5)
    e[-1] = 99.0  # the sample at 36 s is past the last segment
    out = segment_steady_errors(t, e, [(0.0, 12.0), (12.0, 36.0)], settle=0.0)
    assert out[0].peak_abs == pytest.approx(0.1)  # t = 12 s belongs to the next segment
    assert out[1].peak_abs == pytest.approx(0.5)
    with pytest.raises(ValueError):
        segment_steady_errors(t, e, [(30.0, 33.0)], settle=5.0)
