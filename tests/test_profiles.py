"""Reference profiles: the vectorised series is the per-sample call, sample for sample."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvsim.profiles import PiecewiseReference, StepReference, constant_reference, reference_series

TIMES = np.arange(0, 6001, dtype=np.float64) * 0.01  # t_k = k h, as the master makes them


@pytest.mark.parametrize(
    "profile",
    [
        StepReference(0.0, math.radians(8.0)),
        StepReference(math.radians(350.0), math.radians(20.0), time=1.0),
        StepReference(0.1, -0.3, time=0.07, wrap=False),
        PiecewiseReference((0.0,), (math.radians(170.0),)),
        PiecewiseReference((0.0, 25.0), (math.radians(20.0), math.radians(-20.0))),
        PiecewiseReference((0.3, 0.31, 40.0), (-1e-17, 2.0 * math.pi, 7.0)),
    ],
    ids=["step", "step-through-north", "step-unwrapped", "piecewise-one", "zigzag", "edges"],
)
def test_series_equals_the_call(profile: StepReference | PiecewiseReference) -> None:
    expected = np.array([profile(float(t)) for t in TIMES])
    series = reference_series(profile, TIMES)
    assert series.dtype == np.float64
    assert np.array_equal(series, expected)
    assert np.all((series >= 0.0) & (series < 2.0 * math.pi)) or not getattr(profile, "wrap", True)


def test_series_switches_on_the_tolerant_time() -> None:
    # A communication point a few ulps below the change time already sees the change.
    profile = PiecewiseReference((0.0, 25.0), (0.5, 1.5))
    times = np.array([24.99, 25.0 - 1e-12, 25.0, 25.01])
    assert reference_series(profile, times).tolist() == [0.5, 1.5, 1.5, 1.5]


def test_plain_callables_and_constants() -> None:
    assert np.array_equal(reference_series(constant_reference(0.25), TIMES[:5]), np.full(5, 0.25))
    assert np.array_equal(reference_series(0.5, TIMES[:3]), np.full(3, 0.5))
    assert np.array_equal(reference_series(lambda t: 2.0 * t, TIMES[:4]), 2.0 * TIMES[:4])
