"""The paper's scenarios (Section 4.1; docs/design.md, Scenarios and metrics) run over many
seeds on the built FMUs, in parallel worker processes.

A :class:`Case` is a scenario and a strategy; :func:`run_paper_cases` runs every
case for every seed and returns one :class:`RunRecord` per run with the
signals the metrics, tables and figures need (degrees, unwrapped headings).

Scenarios:

* ``no_disturbance``: 8 deg step at t = 0, no waves, no current, no sensor noise;
* ``ss1``, ``ss3``, ``ss4``: the same step under sea state 1, 3 or 4 with waves,
  current and sensor noise on;
* ``fused``: heading hold at 8 deg for 36 s under SS1 (0-12 s), SS3 (12-24 s)
  and SS4 (24-36 s), the case of Fig. 9. It starts on the reference so that
  the segments compare disturbance rejection, not the step transient (which
  the step cases cover).
* ``fused`` with a switching *variant*: the fusion with other supervisor
  settings (:data:`SWITCHING_VARIANTS`), to show what the costs alone choose
  when the sea-state schedule does not decide.

Step cases last 60 s: every controller has settled by 30 s, leaving a 30 s
steady window.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import paper
from .angles import ssa_deg
from .cosim import CoSimResult, Experiment
from .engine import MASTERS
from .runners import run_jobs
from .scenarios import hold_experiment, step_experiment
from .slave import ScalarValue

#: Sea-state code of each step scenario.
SCENARIO_CODES: dict[str, int] = {"no_disturbance": 0, "ss1": 1, "ss3": 3, "ss4": 4}
#: Parameters tuned for the reproduction, with the reason; the report lists
#: them. The paper does not publish its disturbance; one factor on the wave
#: yaw moment moves all Table 3 cells alike. ``scripts/calibrate_wave_gain.py``
#: derives it on seeds 1001-1200, which the report and the tests (seeds
#: 1-100) do not use, so the tables are an out-of-sample check.
CALIBRATION: dict[str, tuple[float, str]] = {
    "wave_gain": (
        3.91,
        "RMS wave yaw moment per metre of Hs (plant default 3.7), from scripts/calibrate_wave_gain.py on seeds "
        "1001-1200 (not the report's): ADRC's and FOADRC's SS3/SS4 errors stand 1.8x apart relative to the "
        "paper, so no gain puts both on it; 3.91 centres the lowest (ADRC, 0.68 x the paper) and the highest "
        "(FOADRC, 1.23 x) cell in the +-40 % band",
    ),
}

#: FMU defaults that differ from the paper's stated values, or that the
#: paper does not give, and why (docs/design.md, Controller defaults and their sources).
#: They are not overridden by the scenarios; the report lists them.
TUNED_DEFAULTS: dict[str, tuple[float, str]] = {
    "pid_kp / pid_ki / pid_kd": (
        0.6,
        "Kp 0.6, Ki 0.2 (inside a 3 deg gate, not while the heading closes on the reference), "
        "Kd 1.8 s on a filtered rate (paper gives no gains): 10.9 s response, 0.2 % overshoot; "
        "the integral removes a current's standing offset without charging on the approach",
    ),
    "eso_b0": (0.276, "the plant's N_delta / (I_z - N_rdot) in deg/deg; the paper's 0.01 makes the loop fail"),
    "eso_bandwidth": (
        4.0,
        "linear ESO w0 = 4 rad/s; the paper's nonlinear ESO (beta 100/300/500, eps 0.0025 deg) "
        "turns 0.05 deg sensor noise into 4.3 deg rudder noise",
    ),
    "adrc_td_acceleration": (
        0.27,
        "deg/s^2: the 95 % response time of the TD alone is 4.76 / sqrt(r), so 0.27 aims at "
        "the paper's 10 s (the closed loop reaches 95 % in 9.4 s; the paper's r = 5 would give 2 s)",
    ),
    "adrc_k1 / adrc_k2 / adrc_epsilon": (
        3.0,
        "k1 = 1.316/b0, k2 = 1.155/b0 (both small-signal poles at -1 rad/s), "
        "eps = 3 deg: eps = 0.0025 deg leaves no small-signal damping (6-30 % "
        "overshoot); the earlier k1 = 0.02/b0 left a 136 s slow mode",
    ),
    "feed_forward": (
        1.0,
        "u = u0 + (v2_dot - z3)/b0: without the TD acceleration the loop zero gives 5-17 % overshoot",
    ),
    "foadrc_td_acceleration / kfp / kfi / kfd": (
        0.6,
        "r = 0.6 deg/s^2 (6 s response), Kfp 6/b0, Kfi 0.5/b0 (lambda 0.5), Kfd 2.5/b0 (mu 0.3), L = 1000",
    ),
    "schedule_bias": (
        100.0,
        "deg^2 added to the strategies the sea-state code does not prefer, so the paper's "
        "schedule decides and the costs only override it for a law that fails outright (at 10 deg^2 "
        "the fusion chattered between ADRC and FOADRC at sea state 5)",
    ),
}

#: Supervisor settings the fused scenario is also run with (controller
#: parameters over the FMU defaults). The defaults (schedule_bias 100 deg^2,
#: switch_hysteresis 0.1 deg^2) let the sea-state schedule decide; these let
#: the Eq. 26 costs alone decide, with the paper's hysteresis and with less.
SWITCHING_VARIANTS: dict[str, dict[str, float]] = {
    "costs_only": {"schedule_bias": 0.0},
    "costs_only_rho0.01": {"schedule_bias": 0.0, "switch_hysteresis": 0.01},
    "costs_only_rho0.001": {"schedule_bias": 0.0, "switch_hysteresis": 0.001},
}

#: Length of the step scenarios and start of their steady window, s.
STEP_DURATION: float = 60.0
STEADY_START: float = 30.0


@dataclass(frozen=True)
class Case:
    """One scenario run with one strategy (and, for the fusion, optionally a
    key of :data:`SWITCHING_VARIANTS`)."""

    scenario: str
    strategy: str
    variant: str = ""

    @property
    def label(self) -> str:
        return f"{self.scenario}/{self.strategy}" + (f"/{self.variant}" if self.variant else "")


@dataclass
class RunRecord:
    """The signals of one run, in degrees (headings unwrapped, continuous)."""

    case: Case
    seed: int
    time: np.ndarray
    heading_deg: np.ndarray
    reference_deg: np.ndarray
    rudder_deg: np.ndarray
    active_strategy: np.ndarray
    sea_state: np.ndarray
    wave_yaw_moment: np.ndarray
    significant_wave_height: np.ndarray
    wave_elevation: np.ndarray

    @property
    def error_deg(self) -> np.ndarray:
        """e = ssa(psi_ref - psi) with the true heading."""
        return ssa_deg(self.reference_deg - self.heading_deg)


def step_cases() -> list[Case]:
    """Fig. 8 (a-d): the four step scenarios for each of PID, ADRC, FOADRC."""
    return [Case(s, c) for s in paper.STEP_CASES for c in paper.STRATEGIES]


def fused_cases() -> list[Case]:
    """Fig. 9: the fused 36 s scenario for each fixed strategy and for fusion."""
    return [Case("fused", c) for c in (*paper.STRATEGIES, "fusion")]


def switching_variant_cases() -> list[Case]:
    """The fused scenario for the fusion with each of :data:`SWITCHING_VARIANTS`."""
    return [Case("fused", "fusion", variant) for variant in SWITCHING_VARIANTS]


def experiment(case: Case, seed: int, calibration: Mapping[str, float] | None = None) -> Experiment:
    """The co-simulation of `case` with plant seed `seed`; `calibration`
    replaces the values of :data:`CALIBRATION` (scripts/calibrate_wave_gain.py)."""
    variant = SWITCHING_VARIANTS[case.variant] if case.variant else {}
    plant = plant_parameters(seed, calibration)
    if case.scenario == "fused":
        return hold_experiment(
            paper.STEP_DEG, paper.FUSED_SCHEDULE, paper.FUSED_DURATION, case.strategy, plant, variant
        )
    return paper_step(SCENARIO_CODES[case.scenario], case.strategy, plant, variant)


def plant_parameters(seed: int, calibration: Mapping[str, float] | None = None) -> dict[str, float]:
    """The plant parameters of every paper run: the seed and the calibration
    (:data:`CALIBRATION`, with the values of `calibration` instead)."""
    return {"seed": seed, **{name: value for name, (value, _) in CALIBRATION.items()}, **(calibration or {})}


def paper_step(
    code: int,
    strategy: str,
    plant: Mapping[str, ScalarValue],
    controller: Mapping[str, ScalarValue] | None = None,
) -> Experiment:
    """The paper's 8 deg step from rest at sea-state code `code`, 60 s; code 0
    also switches the current and the sensor noise off (no disturbance)."""
    experiment, _ = step_experiment(
        paper.STEP_DEG,
        STEP_DURATION,
        strategy=strategy,
        sea_state=code,
        disturbance_free=code == 0,
        plant_parameters=plant,
        controller_parameters=controller,
    )
    return experiment


def record(case: Case, seed: int, result: CoSimResult) -> RunRecord:
    """Keep what the analysis needs, in degrees."""
    heading = np.degrees(np.unwrap(result.heading))
    reference = np.degrees(np.unwrap(result.reference))
    return RunRecord(
        case=case,
        seed=seed,
        time=result.time,
        heading_deg=heading,
        reference_deg=reference,
        rudder_deg=np.degrees(result["controller.rudder_command"]),
        active_strategy=result["controller.active_strategy"].astype(np.int32),
        sea_state=result["plant.sea_state"].astype(np.int32),
        wave_yaw_moment=result["plant.wave_yaw_moment"],
        significant_wave_height=result["plant.significant_wave_height"],
        wave_elevation=result["plant.wave_elevation"],
    )


def run_paper_cases(
    cases: Sequence[Case],
    seeds: Iterable[int],
    plant_fmu: str | Path,
    controller_fmu: str | Path,
    workers: int | None = None,
    progress: bool = True,
    calibration: Mapping[str, float] | None = None,
    master: str = MASTERS[0],
) -> list[RunRecord]:
    """Run every paper case for every seed (:func:`auvsim.runners.run_jobs`
    with :func:`experiment` and :func:`record`) on `master`. `calibration`
    replaces values of :data:`CALIBRATION`."""
    build = functools.partial(experiment, calibration=calibration)
    return run_jobs(cases, seeds, build, record, plant_fmu, controller_fmu, workers, progress, master=master)


def by_case(records: Iterable[RunRecord]) -> dict[Case, list[RunRecord]]:
    """Group runs by case, seeds in order."""
    grouped: dict[Case, list[RunRecord]] = {}
    for r in records:
        grouped.setdefault(r.case, []).append(r)
    for runs in grouped.values():
        runs.sort(key=lambda r: r.seed)
    return grouped


__all__ = [
    "CALIBRATION",
    "SWITCHING_VARIANTS",
    "TUNED_DEFAULTS",
    "Case",
    "RunRecord",
    "STEADY_START",
    "STEP_DURATION",
    "by_case",
    "experiment",
    "fused_cases",
    "record",
    "run_paper_cases",
    "step_cases",
    "switching_variant_cases",
]
