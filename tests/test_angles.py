"""Unit tests of auvsim.angles: the wrap and the smallest signed angle (no FMU)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvsim.angles import TWO_PI, heading_error_deg, ssa, ssa_deg, wrap_to_2pi


@pytest.mark.parametrize(
    ("angle_deg", "expected_deg"),
    [
        (0.0, 0.0),
        (179.0, 179.0),
        (180.0, 180.0),  # the interval is (-180, 180]
        (-180.0, 180.0),
        (181.0, -179.0),
        (-181.0, 179.0),
        (359.0, -1.0),
        (-359.0, 1.0),
        (720.0 + 10.0, 10.0),
        (-720.0 - 10.0, -10.0),
    ],
)
def test_ssa_deg_and_rad(angle_deg: float, expected_deg: float) -> None:
    assert float(ssa_deg(angle_deg)) == pytest.approx(expected_deg, abs=1e-12)
    assert math.degrees(float(ssa(math.radians(angle_deg)))) == pytest.approx(expected_deg, abs=1e-9)


def test_heading_error_wraps_359_vs_1_deg() -> None:
    # reference 1 deg, heading 359 deg: the error is +2 deg, not -358 deg.
    assert float(heading_error_deg(math.radians(1.0), math.radians(359.0))) == pytest.approx(2.0, abs=1e-9)
    # reference 359 deg, heading 1 deg: -2 deg.
    assert float(heading_error_deg(math.radians(359.0), math.radians(1.0))) == pytest.approx(-2.0, abs=1e-9)
    # 300 deg reference from 0 deg: -60 deg (turn to port, the short way).
    assert float(heading_error_deg(math.radians(300.0), 0.0)) == pytest.approx(-60.0, abs=1e-9)


def test_wrap_to_2pi() -> None:
    values = wrap_to_2pi(np.array([-1e-18, -0.1, 2 * math.pi, 7.0, 0.0]))
    assert np.all(values >= 0.0) and np.all(values < 2 * math.pi)
    assert values[1] == pytest.approx(2 * math.pi - 0.1)
    assert values[2] == pytest.approx(0.0)


def test_wrap_of_a_float_is_the_arrays_wrap_bit_for_bit() -> None:
    """The master wraps a vendor heading one float at a time; the recorded
    columns are wrapped as arrays. Both must give the same bits."""
    rng = np.random.default_rng(7)
    values = np.concatenate([rng.uniform(-50.0, 50.0, 10_000), [-1e-18, -0.0, TWO_PI, -TWO_PI, 3 * TWO_PI]])
    as_array = wrap_to_2pi(values)
    as_floats = np.array([wrap_to_2pi(float(v)) for v in values])
    assert isinstance(wrap_to_2pi(1.0), float)
    assert np.array_equal(as_array, as_floats)
