"""Heading-control metrics, as docs/design.md (Scenarios and metrics) defines them.

Definitions (all pure numpy, no FMU needed):

* heading error ``e = ssa(psi_ref - psi)`` in degrees, computed from the TRUE
  heading (the plant's ``heading`` output, not ``heading_measured``);
* response time: time from the step until the heading, measured relative to the
  initial heading and unwrapped, first reaches 95 % of the step; linear
  interpolation between the two samples that bracket the crossing;
* overshoot: ``max(0, max(psi) - psi_final) / step`` in percent, with ``psi``
  relative to the initial heading and unwrapped; for a negative step the
  signal is normalised by the (negative) step, so "max" means "furthest past
  the target in the direction of the step";
* steady-state error over a window ``[start, end]``: peak ``|e|`` (the paper's
  Table 3 number) plus mean ``|e|``, ``|mean e|`` and RMS ``e``; per segment
  of a sea-state schedule over ``[start + settle, end)``;
* overshoot under waves (Table 5): on the low-frequency heading, i.e. the
  seed-mean heading through a centered (zero-phase) moving average over one
  wave period ``2 pi / w0``, ``w0 = 0.8 rad/s``;
* Max, Min, RMS of the heading, RMSE of the wrapped error and SSE (Tables
  6-7), SSE being the steady-state error (peak ``|e|``), not a sum;
* switching: number, times and rudder jumps of the switches, minimum dwell and
  time in saturation.

Angles are radians unless a name ends in ``_deg``.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .angles import heading_error_deg, ssa, ssa_deg

FloatArray = NDArray[np.float64]

#: Fraction of the step that defines the response time (Table 4).
RESPONSE_FRACTION: float = 0.95


def relative_heading(heading: ArrayLike, initial_heading: float) -> FloatArray:
    """Heading relative to ``initial_heading``, unwrapped (radians).

    The first sample is taken as ``ssa(heading[0] - initial_heading)``; the
    rest follows by unwrapping, so a turn across 0/360 deg is continuous and a
    turn the long way round shows up as a relative heading beyond +-180 deg.
    """
    psi = np.asarray(heading, dtype=np.float64)
    if psi.ndim != 1 or psi.size == 0:
        raise ValueError("heading must be a non-empty 1-D array")
    unwrapped = np.unwrap(psi)
    offset = float(ssa(psi[0] - initial_heading))
    return unwrapped - unwrapped[0] + offset


def response_time(
    time: ArrayLike,
    relative: ArrayLike,
    step: float,
    step_time: float = 0.0,
    fraction: float = RESPONSE_FRACTION,
) -> float:
    """Time from the step until ``relative`` first reaches ``fraction * step``.

    Parameters:
        time: sample times (s), increasing.
        relative: response relative to its pre-step value, in the unit of
            ``step`` (e.g. :func:`relative_heading`); may be negative for a
            negative step.
        step: the step size (non-zero), same unit as ``relative``.
        step_time: time of the step (s); earlier samples are ignored.
        fraction: the threshold as a fraction of the step (default 0.95).

    Returns:
        The response time in seconds, linearly interpolated between the two
        samples that bracket the first crossing; ``nan`` if never reached.
    """
    t = np.asarray(time, dtype=np.float64)
    y = np.asarray(relative, dtype=np.float64)
    if t.shape != y.shape or t.ndim != 1:
        raise ValueError("time and relative must be 1-D arrays of the same length")
    if step == 0.0:
        raise ValueError("step must be non-zero")
    z = y / step  # normalised: the target is 1 whatever the sign of the step
    after = np.flatnonzero(t >= step_time)
    if after.size == 0:
        return math.nan
    i0 = int(after[0])
    reached = np.flatnonzero(z[i0:] >= fraction)
    if reached.size == 0:
        return math.nan
    i = i0 + int(reached[0])
    if i == i0:
        return float(t[i] - step_time)
    z_prev, z_here = z[i - 1], z[i]
    t_cross = t[i - 1] + (fraction - z_prev) / (z_here - z_prev) * (t[i] - t[i - 1])
    return float(t_cross - step_time)


def overshoot_percent(relative: ArrayLike, step: float, final: float | None = None) -> float:
    """Overshoot ``max(0, max(psi) - psi_final) / step`` in percent.

    Parameters:
        relative: response relative to its pre-step value (unit of ``step``),
            samples from the step onwards.
        step: the step size (non-zero); a negative step flips the sign so the
            overshoot is always measured past the target.
        final: the final value ``psi_final`` (unit of ``step``); default: the
            last sample of ``relative``.
    """
    y = np.asarray(relative, dtype=np.float64)
    if y.ndim != 1 or y.size == 0:
        raise ValueError("relative must be a non-empty 1-D array")
    if step == 0.0:
        raise ValueError("step must be non-zero")
    z = y / step
    z_final = (final / step) if final is not None else float(z[-1])
    return float(max(0.0, float(np.max(z)) - z_final) * 100.0)


@dataclass(frozen=True)
class SteadyStateError:
    """Heading-error statistics over a steady window (degrees)."""

    peak_abs: float
    """Peak ``|e|``: the number that behaves like the paper's Table 3."""
    mean_abs: float
    """Mean ``|e|``."""
    abs_mean: float
    """``|mean e|``: the bias."""
    rms: float
    """RMS of ``e``."""


def window_mask(time: ArrayLike, window: tuple[float, float | None]) -> NDArray[np.bool_]:
    """Boolean mask of samples with ``start <= t <= end`` (``end`` None: to the last sample)."""
    t = np.asarray(time, dtype=np.float64)
    start, end = window
    mask = t >= start
    if end is not None:
        mask &= t <= end
    return mask


def steady_state_error(time: ArrayLike, error_deg: ArrayLike, window: tuple[float, float | None]) -> SteadyStateError:
    """Steady-state error statistics of ``error_deg`` over ``window = (start, end)``.

    Raises:
        ValueError: if the window holds no sample.
    """
    e = np.asarray(error_deg, dtype=np.float64)
    mask = window_mask(time, window)
    if mask.shape != e.shape:
        raise ValueError("time and error_deg must have the same shape")
    w = e[mask]
    if w.size == 0:
        raise ValueError(f"steady window {window} contains no samples")
    return _error_statistics(w)


@dataclass(frozen=True)
class StepMetrics:
    """The step-response metrics of one run."""

    response_time: float
    """Seconds from the step to 95 % of the step (``nan`` if never reached)."""
    overshoot_percent: float
    """Overshoot in percent of the step."""
    steady_state: SteadyStateError
    """Error statistics (deg) over the steady window."""


def step_response_metrics(
    time: ArrayLike,
    heading: ArrayLike,
    reference: ArrayLike,
    initial_heading: float,
    step: float,
    step_time: float,
    steady_window: tuple[float, float | None],
) -> StepMetrics:
    """All step metrics (response time, overshoot, steady-state error) from a run.

    Parameters:
        time: sample times (s).
        heading: TRUE heading (rad, wrapped or not).
        reference: heading reference (rad) at the same samples.
        initial_heading: heading before the step (rad).
        step: step size (rad, signed).
        step_time: time of the step (s).
        steady_window: ``(start, end)`` of the steady window (s); ``end`` None
            means to the end of the run.
    """
    t = np.asarray(time, dtype=np.float64)
    rel = relative_heading(heading, initial_heading)
    after = t >= step_time
    return StepMetrics(
        response_time=response_time(t, rel, step, step_time),
        overshoot_percent=overshoot_percent(rel[after], step),
        steady_state=steady_state_error(t, heading_error_deg(reference, heading), steady_window),
    )


# ------------------------------------------------------------------------
# Shared helpers
# ------------------------------------------------------------------------

#: Peak frequency of the wave band used to filter headings (rad/s).
WAVE_FREQUENCY: float = 0.8

#: One wave period ``2 pi / w0`` (s): the centered moving-average span (7.85 s).
WAVE_PERIOD: float = 2.0 * math.pi / WAVE_FREQUENCY

#: Slack on the saturation test ``|rudder| >= limit - SATURATION_TOLERANCE`` (deg).
SATURATION_TOLERANCE: float = 1e-9


def _error_statistics(w: FloatArray) -> SteadyStateError:
    """:class:`SteadyStateError` of the (non-empty) error samples ``w`` (degrees)."""
    return SteadyStateError(
        peak_abs=float(np.max(np.abs(w))),
        mean_abs=float(np.mean(np.abs(w))),
        abs_mean=float(abs(np.mean(w))),
        rms=float(np.sqrt(np.mean(w * w))),
    )


def _time_vector(time: ArrayLike, n: int, name: str) -> FloatArray:
    """``time`` as a 1-D float array of length ``n``, checked to be increasing."""
    t = np.asarray(time, dtype=np.float64)
    if t.ndim != 1 or t.size != n:
        raise ValueError(f"time must be a 1-D array with as many samples as {name}")
    if n > 1 and np.any(np.diff(t) <= 0.0):
        raise ValueError("time must be strictly increasing")
    return t


def _sample_durations(t: FloatArray) -> FloatArray:
    """Duration each sample stands for: ``t[k+1] - t[k]``, the last one repeating the previous step.

    A single sample stands for no time (0 s).
    """
    if t.size < 2:
        return np.zeros_like(t)
    h = np.diff(t)
    return np.append(h, h[-1])


# ------------------------------------------------------------------------
# Low-frequency heading and overshoot under waves (Table 5)
# ------------------------------------------------------------------------


def centered_moving_average(x: ArrayLike, window: int) -> FloatArray:
    """Centered moving average of ``x`` over ``window`` samples.

    The window is made odd, ``2 * (window // 2) + 1`` samples (so 0 and 1 both
    mean "no filtering"), and centered on each sample: ``y[i]`` is the mean of
    ``x[i - m : i + m + 1]`` with ``m = window // 2``. Near the ends the window
    is cut to the samples available (a shrinking window, like MATLAB's
    ``movmean`` default), so ``y`` has the length of ``x``.

    The overshoot under waves removes the wave band from a heading with a window of
    one wave period, ``round(2 pi / w0 / h)`` samples with ``w0 = 0.8 rad/s``
    (7.85 s): its gain is zero at ``w0`` and its harmonics. Away from the ends
    the filter is symmetric, hence zero-phase: it delays nothing (a ramp passes
    unchanged), unlike a causal average, which lags by half a window, or a
    forward-backward average, which adds 1.3-2.7 s to a 6-14 s
    response time. It still rounds sharp features (a peak is lowered by
    about ``x'' * T**2 / 24`` for a window span ``T``) and, at the ends where
    the window is one-sided, it is neither zero-phase nor a full wave period.

    Parameters:
        x: the 1-D signal.
        window: the window length in samples (``>= 0``).
    """
    y = np.asarray(x, dtype=np.float64)
    if y.ndim != 1:
        raise ValueError("x must be a 1-D array")
    w = operator.index(window)
    if w < 0:
        raise ValueError("window must be >= 0")
    m = w // 2
    n = y.size
    if n == 0 or m == 0:
        return y.copy()
    offset = float(np.mean(y))  # sum deviations: keeps the running sum small
    c = np.concatenate(([0.0], np.cumsum(y - offset)))
    i = np.arange(n)
    lo = np.maximum(i - m, 0)
    hi = np.minimum(i + m + 1, n)
    return (c[hi] - c[lo]) / (hi - lo) + offset


def wave_window_samples(time: ArrayLike, wave_period: float = WAVE_PERIOD) -> int:
    """Moving-average window (samples) spanning one wave period: ``round(wave_period / h)``.

    ``h`` is the mean sample step of ``time``. ``wave_period = 0`` gives 0
    (no filtering).
    """
    t = np.asarray(time, dtype=np.float64)
    if wave_period < 0.0:
        raise ValueError("wave_period must be >= 0")
    if t.size < 2 or wave_period == 0.0:
        return 0
    h = float(t[-1] - t[0]) / (t.size - 1)
    return int(round(wave_period / h))


def low_frequency_heading(time: ArrayLike, headings_deg: ArrayLike, wave_period: float = WAVE_PERIOD) -> FloatArray:
    """Seed-mean heading with the wave band removed (Table 5).

    Averages ``headings_deg`` (seeds x samples, or one 1-D run) over the seeds,
    then applies :func:`centered_moving_average` over one wave period
    (:func:`wave_window_samples`). ``wave_period = 0`` skips the filter.
    """
    psi = np.atleast_2d(np.asarray(headings_deg, dtype=np.float64))
    if psi.ndim != 2 or psi.shape[0] == 0 or psi.shape[1] == 0:
        raise ValueError("headings_deg must be a non-empty (seeds x samples) array")
    t = _time_vector(time, psi.shape[1], "headings_deg has columns")
    return centered_moving_average(np.mean(psi, axis=0), wave_window_samples(t, wave_period))


def low_frequency_overshoot_percent(
    time: ArrayLike,
    headings_deg: ArrayLike,
    step_deg: float,
    wave_period: float = WAVE_PERIOD,
    final_window: tuple[float, float | None] = (30.0, None),
) -> float:
    """Overshoot (%) of the low-frequency heading under waves (Table 5).

    ``psi_f`` is :func:`low_frequency_heading`: the heading averaged over the
    seeds, then a centered moving average over one wave period. The overshoot
    is ``max(0, max(psi_f) - psi_final) / |step| * 100`` with ``psi_final`` the
    mean of ``psi_f`` over ``final_window``; for a negative step the signal is
    normalised by the step, as in :func:`overshoot_percent`, so the overshoot is
    always measured past the target.

    A single disturbance-free run passed as a 1 x N array with
    ``wave_period = 0`` (no filter) gives exactly
    ``overshoot_percent(run, step_deg, final=mean of run over final_window)``.
    With the default one-period filter it gives the same only where the
    overshoot is a plateau longer than a wave period; a narrower peak is
    lowered by the filter (about ``psi'' * T**2 / 24``): a 2nd-order response
    with 1.5 % overshoot reads 0.8 % at a 6 s response time and 1.2 % at 10 s.
    Within half a window of the last sample the average is one-sided and lets
    some wave through, which biases ``psi_final`` slightly when
    ``final_window`` runs to the end (about 0.03 % of the step with 40 seeds
    of 2 deg waves over a 50 s window).

    Parameters:
        time: sample times (s), from the step onwards (as for
            :func:`overshoot_percent`, the max is taken over every sample).
        headings_deg: seeds x samples array of TRUE headings relative to the
            initial heading, unwrapped, in degrees (a 1-D array is one seed).
        step_deg: the step (deg, non-zero, signed).
        wave_period: span of the moving average (s); default ``2 pi / 0.8``.
        final_window: ``(start, end)`` (s) of the final-value window, ends
            included; ``end`` None means to the last sample.

    Raises:
        ValueError: if the step is zero or the final window holds no sample.
    """
    if step_deg == 0.0:
        raise ValueError("step_deg must be non-zero")
    psi_f = low_frequency_heading(time, headings_deg, wave_period)
    mask = window_mask(time, final_window)
    if not np.any(mask):
        raise ValueError(f"final window {final_window} contains no samples")
    return overshoot_percent(psi_f, step_deg, final=float(np.mean(psi_f[mask])))


# ------------------------------------------------------------------------
# RMS, RMSE, Max, Min, SSE (Tables 6-7)
# ------------------------------------------------------------------------


def rms(x: ArrayLike) -> float:
    """Root mean square ``sqrt(mean(x**2))`` of a non-empty array."""
    a = np.asarray(x, dtype=np.float64)
    if a.size == 0:
        raise ValueError("rms of an empty array")
    return float(np.sqrt(np.mean(a * a)))


def rmse(heading_deg: ArrayLike, reference_deg: ArrayLike) -> float:
    """RMS of the heading error ``e = ssa(reference - heading)`` in degrees.

    The error is wrapped, so a heading of 359 deg
    against a reference of 1 deg is a 2 deg error.
    """
    psi = np.asarray(heading_deg, dtype=np.float64)
    ref = np.asarray(reference_deg, dtype=np.float64)
    return rms(ssa_deg(ref - psi))


@dataclass(frozen=True)
class HeadingStatistics:
    """The Tables 6-7 statistics of one run (degrees)."""

    max: float
    """Largest heading over the run."""
    min: float
    """Smallest heading over the run."""
    rms: float
    """RMS of the heading over the run."""
    rmse: float
    """RMS of the wrapped heading error over the run."""
    sse: float
    """Steady-state error: peak ``|e|`` over the steady window (not a sum of squares)."""


def heading_statistics(
    time: ArrayLike,
    heading_deg: ArrayLike,
    reference_deg: ArrayLike,
    window: tuple[float, float | None],
) -> HeadingStatistics:
    """Max, Min, RMS, RMSE and SSE of a run (Tables 6-7).

    Max, Min and RMS are of the heading as given (pass it relative and
    unwrapped if it may cross 0/360 deg) over the whole run; RMSE is of the
    wrapped error ``ssa(reference - heading)`` over the whole run; SSE is the
    steady-state error, "not a sum": the peak ``|e|`` over ``window``
    (ends included, ``end`` None: to the last sample), as in
    :func:`steady_state_error`.
    """
    psi = np.asarray(heading_deg, dtype=np.float64)
    ref = np.broadcast_to(np.asarray(reference_deg, dtype=np.float64), psi.shape)
    if psi.ndim != 1 or psi.size == 0:
        raise ValueError("heading_deg must be a non-empty 1-D array")
    t = _time_vector(time, psi.size, "heading_deg")
    e = ssa_deg(ref - psi)
    return HeadingStatistics(
        max=float(np.max(psi)),
        min=float(np.min(psi)),
        rms=rms(psi),
        rmse=rms(e),
        sse=steady_state_error(t, e, window).peak_abs,
    )


# ------------------------------------------------------------------------
# Switching
# ------------------------------------------------------------------------


@dataclass(frozen=True)
class SwitchEvent:
    """One change of the active strategy, between samples ``k - 1`` and ``k``."""

    time: float
    """``time[k]`` (s): the first sample with the new strategy."""
    from_strategy: int
    """Active strategy at sample ``k - 1``."""
    to_strategy: int
    """Active strategy at sample ``k``."""
    rudder_jump_deg: float
    """``|rudder[k] - rudder[k - 1]|`` (deg)."""
    max_neighbour_change_deg: float
    """Largest ``|rudder[i] - rudder[i - 1]|`` (deg) among the steps between
    samples within the neighbourhood of ``time[k]``, the switch step excluded
    (``nan`` if there is none): the rudder activity to compare the jump with."""


@dataclass(frozen=True)
class SwitchStatistics:
    """Switching statistics of a run."""

    count: int
    """Number of switches."""
    events: tuple[SwitchEvent, ...]
    """The switches in time order."""
    min_dwell_s: float
    """Shortest time spent in one strategy: the smallest of first switch -
    start and the gaps between consecutive switches (s); ``inf`` with fewer
    than 2 switches."""
    time_in_saturation_s: float
    """Time with ``|rudder| >= limit`` (s)."""

    @property
    def times(self) -> tuple[float, ...]:
        """The switch times (s)."""
        return tuple(ev.time for ev in self.events)


def _max_neighbour_change(t: FloatArray, step_change: FloatArray, k: int, neighbourhood: float) -> float:
    """Largest ``step_change[i - 1] = |r[i] - r[i-1]|`` with both samples within
    ``neighbourhood`` of ``t[k]``, the switch step ``i = k`` excluded; ``nan`` if none."""
    inside = np.abs(t - t[k]) <= neighbourhood + 1e-9 * max(1.0, abs(float(t[k])))
    both = inside[1:] & inside[:-1]  # step i-1 -> i, indexed i - 1
    both[k - 1] = False
    return float(np.max(step_change[both])) if np.any(both) else math.nan


def switch_statistics(
    time: ArrayLike,
    active_strategy: ArrayLike,
    rudder_deg: ArrayLike,
    rudder_limit_deg: float = 25.0,
    neighbourhood: float = 1.0,
) -> SwitchStatistics:
    """Number, times and rudder jumps of the strategy switches, minimum dwell
    and time in saturation.

    A switch is a change of ``active_strategy`` between samples ``k - 1`` and
    ``k``; its time is ``time[k]``. The neighbourhood test takes samples with
    ``|time[i] - time[k]| <= neighbourhood`` (s). The time in saturation sums
    the duration of each sample (``time[k+1] - time[k]``, the last sample
    repeating the previous step) with ``|rudder| >= rudder_limit_deg - 1e-9``.

    Parameters:
        time: sample times (s), strictly increasing.
        active_strategy: integer code of the active strategy at each sample.
        rudder_deg: rudder command (deg) at each sample.
        rudder_limit_deg: saturation limit (deg).
        neighbourhood: half-width (s) of the window for
            :attr:`SwitchEvent.max_neighbour_change_deg`.
    """
    s = np.asarray(active_strategy)
    r = np.asarray(rudder_deg, dtype=np.float64)
    if s.ndim != 1 or s.shape != r.shape or s.size == 0:
        raise ValueError("active_strategy and rudder_deg must be non-empty 1-D arrays of the same length")
    t = _time_vector(time, s.size, "active_strategy")
    step_change = np.abs(np.diff(r))
    ks = np.flatnonzero(s[1:] != s[:-1]) + 1
    events = tuple(
        SwitchEvent(
            time=float(t[k]),
            from_strategy=int(s[k - 1]),
            to_strategy=int(s[k]),
            rudder_jump_deg=float(step_change[k - 1]),
            max_neighbour_change_deg=_max_neighbour_change(t, step_change, int(k), neighbourhood),
        )
        for k in ks
    )
    if len(events) < 2:
        min_dwell = math.inf
    else:
        switch_times = t[ks]
        min_dwell = float(np.min(np.diff(np.concatenate(([t[0]], switch_times)))))
    saturated = np.abs(r) >= rudder_limit_deg - SATURATION_TOLERANCE
    return SwitchStatistics(
        count=len(events),
        events=events,
        min_dwell_s=min_dwell,
        time_in_saturation_s=float(np.sum(_sample_durations(t)[saturated])),
    )


# ------------------------------------------------------------------------
# Steady-state error per segment (the 36 s SS1/SS3/SS4 run)
# ------------------------------------------------------------------------


def segment_steady_errors(
    time: ArrayLike,
    error_deg: ArrayLike,
    segments: Sequence[tuple[float, float]],
    settle: float,
) -> list[SteadyStateError]:
    """:class:`SteadyStateError` of each segment over ``[start + settle, end)``.

    For the 36 s run (SS1 0-12 s, SS3 12-24 s, SS4 24-36 s) pass
    ``segments = [(0, 12), (12, 24), (24, 36)]``; the end is excluded so a
    sample on a boundary belongs to the next segment.

    Raises:
        ValueError: if a segment's window holds no sample.
    """
    e = np.asarray(error_deg, dtype=np.float64)
    if e.ndim != 1:
        raise ValueError("error_deg must be a 1-D array")
    t = _time_vector(time, e.size, "error_deg")
    out: list[SteadyStateError] = []
    for start, end in segments:
        mask = (t >= start + settle) & (t < end)
        if not np.any(mask):
            raise ValueError(f"segment ({start}, {end}) with settle {settle} contains no samples")
        out.append(_error_statistics(e[mask]))
    return out
