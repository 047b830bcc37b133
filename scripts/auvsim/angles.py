"""Angles: the one place that wraps headings and takes angle differences.

Two conventions, both for headings in radians unless named ``_deg``:

* a heading lies in [0, 2 pi) (:func:`wrap_to_2pi`), the plant's output
  convention, which the master also applies to a vendor plant's heading;
* an error or a difference is the smallest signed angle in (-pi, pi]
  (:func:`ssa`, :func:`ssa_deg`), so a turn through north is 20 deg, not 340.

:func:`wrap_to_2pi` of a Python float uses the float ``%`` operator, which
computes exactly what ``np.mod`` does (a floored ``fmod``), so the master's
scalar path and its array path agree bit for bit with the compiled loop.
"""

from __future__ import annotations

import math
from typing import overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

TWO_PI: float = 2.0 * math.pi


@overload
def wrap_to_2pi(angle: float) -> float: ...
@overload
def wrap_to_2pi(angle: np.ndarray) -> FloatArray: ...


def wrap_to_2pi(angle: float | ArrayLike) -> float | FloatArray:
    """Map radians to [0, 2 pi), never 2 pi itself (the modulo of a tiny
    negative number rounds up to exactly 2 pi). A float gives a float, an
    array an array."""
    if isinstance(angle, (float, int, np.floating, np.integer)):
        wrapped = float(angle) % TWO_PI
        return 0.0 if wrapped >= TWO_PI else wrapped
    a = np.mod(np.asarray(angle, dtype=np.float64), TWO_PI)
    return np.where(a >= TWO_PI, 0.0, a)


def ssa(angle: ArrayLike) -> FloatArray:
    """Smallest signed angle: map radians to the interval (-pi, pi].

    ``ssa(pi)`` is ``pi`` and ``ssa(-pi)`` is ``pi`` as well.
    """
    a = np.asarray(angle, dtype=np.float64)
    return np.pi - np.mod(np.pi - a, TWO_PI)


def ssa_deg(angle_deg: ArrayLike) -> FloatArray:
    """Smallest signed angle in degrees: map degrees to (-180, 180]."""
    a = np.asarray(angle_deg, dtype=np.float64)
    return 180.0 - np.mod(180.0 - a, 360.0)


def heading_error_deg(reference: ArrayLike, heading: ArrayLike) -> FloatArray:
    """Heading error ``e = ssa(reference - heading)`` in degrees (inputs in radians)."""
    ref = np.asarray(reference, dtype=np.float64)
    psi = np.asarray(heading, dtype=np.float64)
    return np.degrees(ssa(ref - psi))


__all__ = ["TWO_PI", "heading_error_deg", "ssa", "ssa_deg", "wrap_to_2pi"]
