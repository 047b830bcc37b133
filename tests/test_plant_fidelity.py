"""Spectral waves and the nonlinear hull on the built plant FMU."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auvsim.open_loop import run_plant

CALM = {"wave_model": 0, "current_model": 0, "heading_noise_std": 0.0}


def norsok_peak_period(hs: float) -> float:
    """NORSOK: Tp = 4.883 + 2.68 Hs^0.54."""
    return 4.883 + 2.68 * hs**0.54


@pytest.mark.parametrize("code,hs", [(3, 1.0), (4, 2.0)])
def test_spectral_record_has_the_requested_hs_and_peak_and_does_not_repeat(
    plant_fmu: Path, code: int, hs: float
) -> None:
    h = 0.1
    run = run_plant(
        plant_fmu,
        ["wave_elevation", "significant_wave_height"],
        3600.0,
        step_size=h,
        # Beam seas: the encounter frequency equals the wave frequency.
        parameters={"wave_model": 2, "wave_direction": math.pi / 2, "current_model": 0, "seed": 4},
        sea_state=((0.0, code),),
    )
    eta = run["wave_elevation"][1:]
    assert run["significant_wave_height"][-1] == hs
    hs_estimate = 4.0 * float(np.std(eta))
    assert abs(hs_estimate / hs - 1.0) < 0.05, f"4 sqrt(m0) = {hs_estimate:.3f} m for Hs {hs} m"

    # Welch periodogram, 600 s Hann segments with 50 % overlap.
    segment = int(600.0 / h)
    window = np.hanning(segment)
    spectra = [
        np.abs(np.fft.rfft(window * eta[i : i + segment])) ** 2 for i in range(0, len(eta) - segment + 1, segment // 2)
    ]
    omega = 2 * math.pi * np.fft.rfftfreq(segment, h)
    peak = omega[int(np.argmax(np.mean(spectra, axis=0)))]
    expected = 2 * math.pi / norsok_peak_period(hs)
    assert abs(peak / expected - 1.0) < 0.10, f"peak {peak:.3f} rad/s vs {expected:.3f} rad/s"

    # No repeat: the normalised autocorrelation stays far from 1 at every lag
    # from 60 s to 3540 s (a periodic record reaches 1; 100 random-phase
    # components with jittered frequencies stay near 0.6 at worst).
    x = eta - eta.mean()
    n = len(x)
    spectrum = np.fft.rfft(x, 2 * n)
    acf = np.fft.irfft(spectrum * np.conj(spectrum))[:n]
    acf /= acf[0] * (n - np.arange(n)) / n  # unbiased, normalised
    lags = slice(int(60 / h), int(3540 / h))
    assert np.max(np.abs(acf[lags])) < 0.7


def _yaw_rate(
    plant_fmu: Path, hull_model: int, rudder_deg: float, duration: float, **extra: float
) -> dict[str, np.ndarray]:
    return run_plant(
        plant_fmu,
        ["yaw_rate", "surge_velocity", "sway_velocity", "heading", "north", "east"],
        duration,
        parameters={**CALM, "hull_model": hull_model, **extra},
        rudder_command=math.radians(rudder_deg),
    )


@pytest.mark.parametrize("surge_mode", [0, 1])
def test_nonlinear_hull_follows_the_linear_one_for_a_2_degree_rudder_step(plant_fmu: Path, surge_mode: int) -> None:
    linear = _yaw_rate(plant_fmu, 0, 2.0, 60.0)["yaw_rate"]
    nonlinear = _yaw_rate(plant_fmu, 1, 2.0, 60.0, surge_mode=surge_mode)["yaw_rate"]
    scale = abs(linear[-1])
    deviation = np.max(np.abs(nonlinear[100:] - linear[100:])) / scale
    assert deviation < 0.05, f"surge mode {surge_mode}: max deviation {100 * deviation:.2f} %"


@pytest.mark.parametrize("surge_mode", [0, 1])
def test_nonlinear_hull_runs_stably_at_full_rudder(plant_fmu: Path, surge_mode: int) -> None:
    run = _yaw_rate(plant_fmu, 1, 25.0, 300.0, surge_mode=surge_mode)
    for name, values in run.items():
        assert np.all(np.isfinite(values)), name
    r = run["yaw_rate"]
    assert np.all(run["surge_velocity"] > 0.5)
    assert abs(r[-1] - r[-1000]) < 1e-4, "the turn settles"
    assert 0.05 < r[-1] < 0.4, f"steady turn rate {r[-1]:.4f} rad/s"
