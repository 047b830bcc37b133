"""Time-dependent inputs of a run: the heading reference and the sea-state schedule.

A reference profile is any callable ``t -> heading_reference`` (radians);
:class:`StepReference` is the usual step.  A sea-state schedule is a list of
``(time, code)`` pairs: the code applies from its time until the next pair's.
The co-simulation master evaluates both once per communication point *before*
the loop, so they may be plain Python without slowing the stepping down; the
profiles here also give the whole series at once (``series``), with the
values their call gives, so a campaign's runs do not spend their time in a
per-sample Python call.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .angles import wrap_to_2pi

#: A heading reference as a function of time: ``t`` (s) -> reference (rad).
ReferenceProfile = Callable[[float], float]

#: A sea-state schedule: ``(start time in s, WMO sea state code 0..9)`` pairs.
SeaStateSchedule = Sequence[tuple[float, int]]

#: Tolerance (s) when comparing a communication point with a switching time:
#: ``t_k = start + k h`` may land a few ulps below a nominal switching time.
TIME_TOLERANCE: float = 1e-9

#: Sea state code the controller reads as "unknown, estimate it".
SEA_STATE_UNKNOWN: int = -1


@dataclass(frozen=True)
class StepReference:
    """A heading step: ``initial`` before ``time``, ``initial + step`` from ``time`` on.

    Attributes:
        initial: heading before the step (rad).
        step: signed step size (rad).
        time: time of the step (s).
        wrap: wrap the reference to [0, 2 pi) (the plant's heading convention).
    """

    initial: float
    step: float
    time: float = 0.0
    wrap: bool = True

    def __call__(self, t: float) -> float:
        value = self.initial + (self.step if t >= self.time - TIME_TOLERANCE else 0.0)
        return wrap_to_2pi(value) if self.wrap else value

    @property
    def final(self) -> float:
        """The reference after the step (rad, wrapped if :attr:`wrap`)."""
        return self(math.inf)

    def series(self, times: NDArray[np.float64]) -> NDArray[np.float64]:
        """The reference at each of `times`: the values of the call, vectorised."""
        after = np.asarray(times, dtype=np.float64) >= self.time - TIME_TOLERANCE
        return np.where(after, self(math.inf), self(-math.inf))


@dataclass(frozen=True)
class PiecewiseReference:
    """A piecewise-constant heading reference: ``headings[i]`` from ``times[i]``
    until ``times[i + 1]`` (``headings[0]`` also before ``times[0]``), wrapped
    to [0, 2 pi) like :class:`StepReference`. Picklable, for campaign workers.

    Attributes:
        times: change times (s), increasing.
        headings: the reference from each time on (rad).
    """

    times: tuple[float, ...]
    headings: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.times) != len(self.headings) or not self.times:
            raise ValueError("times and headings must be non-empty and of one length")
        if any(b <= a for a, b in zip(self.times, self.times[1:])):
            raise ValueError(f"reference change times must increase: {self.times}")

    def __call__(self, t: float) -> float:
        value = self.headings[0]
        for start, heading in zip(self.times, self.headings):
            if t >= start - TIME_TOLERANCE:
                value = heading
        return wrap_to_2pi(value)

    @property
    def last_change(self) -> float:
        """Time of the last reference change (s)."""
        return self.times[-1]

    def series(self, times: NDArray[np.float64]) -> NDArray[np.float64]:
        """The reference at each of `times`: the values of the call, vectorised
        (the same comparison with each change time, the same wrapped constants)."""
        thresholds = np.array([start - TIME_TOLERANCE for start in self.times], dtype=np.float64)
        index = np.searchsorted(thresholds, np.asarray(times, dtype=np.float64), side="right") - 1
        wrapped = np.array([wrap_to_2pi(h) for h in self.headings], dtype=np.float64)
        return wrapped[np.clip(index, 0, len(wrapped) - 1)]


def constant_reference(value: float) -> ReferenceProfile:
    """A constant heading reference (rad)."""

    def profile(t: float) -> float:  # noqa: ARG001 - a profile takes time
        return value

    return profile


def validate_schedule(schedule: SeaStateSchedule) -> list[tuple[float, int]]:
    """Check a sea-state schedule and return it as a list of ``(float, int)``.

    Raises:
        ValueError: empty schedule, times not strictly increasing, or a code
            outside 0..9.
    """
    pairs = [(float(t), int(c)) for t, c in schedule]
    if not pairs:
        raise ValueError("the sea-state schedule is empty")
    for (t_prev, _), (t_next, _) in zip(pairs, pairs[1:]):
        if not t_next > t_prev:
            raise ValueError(f"sea-state schedule times must increase: {t_prev} then {t_next}")
    for t, code in pairs:
        if not 0 <= code <= 9:
            raise ValueError(f"sea state code {code} at t={t} is outside 0..9")
    return pairs


def sea_state_series(schedule: SeaStateSchedule, times: NDArray[np.float64]) -> NDArray[np.int32]:
    """Sea state code at each of ``times``.

    The code of pair ``i`` holds for ``t_i <= t < t_{i+1}``; before the first
    pair's time the first code applies.
    """
    pairs = validate_schedule(schedule)
    starts = np.array([t for t, _ in pairs], dtype=np.float64)
    codes = np.array([c for _, c in pairs], dtype=np.int32)
    idx = np.searchsorted(starts, np.asarray(times, dtype=np.float64) + TIME_TOLERANCE, side="right") - 1
    return codes[np.clip(idx, 0, len(codes) - 1)]


def reference_series(profile: ReferenceProfile | float, times: NDArray[np.float64]) -> NDArray[np.float64]:
    """The reference (rad) at each of ``times``; a number means a constant
    reference; a profile with a ``series`` method gives the series itself."""
    series = getattr(profile, "series", None)
    if callable(series):
        return np.asarray(series(times), dtype=np.float64)
    if callable(profile):
        return np.array([float(profile(float(t))) for t in times], dtype=np.float64)
    return np.full(len(times), float(profile), dtype=np.float64)
