"""The manoeuvre matrix: the controller in the situations a user puts it in.

Heading steps of 8, 30, 90 and 170 deg from rest, a turn through north
(350 -> 10 deg), a 20/20 deg zig-zag and a sea-state change in the middle of a
90 deg turn, at sea-state codes 0-5, for each fixed strategy and for the
fusion with the code told to the controller and unknown to it
(``sea_state = -1``: the controller's estimator decides). The fixed laws do not
read the code, so they run once per case (told).

Steady windows
--------------
Every manoeuvre is judged over a 30 s window after its transient. With the
code told, the window opens when the slowest law has arrived (ADRC's
arranged transient takes ``2 sqrt(leg / r)``, 50 s for 170 deg at
r = 0.27 deg/s^2) and had 15 s to settle. With the code unknown, it opens
:data:`UNKNOWN_WINDOW_DELAY` after the last reference change: the fusion
starts on the law it runs while the sea is unknown (FOADRC), and the vehicle
counts as holding its new heading 25-45 s after the change (measured up to a
170 deg turn at sea state 5); the estimator records only while the vehicle
holds, gives its first estimate :data:`FIRST_ESTIMATE` later, which decides
codes 0 and 5 (codes 1 and 2 after about 46 s; code 3 after about two
minutes, on FOADRC until then); then up to 40 s for the one switch to the
scheduled law and for that law to settle. Every run but the fusion's with the code told
lasts until the later window ends, so the fixed laws are judged over both.

Criteria (:func:`criteria`)
---------------------------
For each fusion case, over the steady window:

* the fusion's peak |e| (seed mean) is at most :data:`PEAK_RATIO` x that of the
  strategy the true sea-state code schedules, and not above PID's;
* no standing offset: per seed, |mean e| <= max(0.05 deg, 0.1 x the scheduled
  strategy's peak |e| of the same seed);
* switching: at most one switch from 5 s after the last reference change on,
  no two switches closer than :data:`MIN_DWELL` s, and every switch bumpless:
  the rudder change at the switch no larger than the largest sample-to-sample
  change in the second before it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from . import angles, metrics, strategies
from .campaign import CALIBRATION
from .cosim import CoSimResult, Experiment
from .profiles import PiecewiseReference

#: Sea-state codes of the matrix.
CODES: tuple[int, ...] = (0, 1, 2, 3, 4, 5)
#: Hold the estimator needs for its first estimate: the controller's default
#: estimator_averaging_time.
FIRST_ESTIMATE: float = 25.0
#: Earliest steady-window start with the code told, s.
EARLIEST_STEADY_START: float = 30.0
#: Steady-window start with the code unknown, after the last reference change:
#: 40 s until the vehicle holds the heading, the first estimate, 40 s for
#: the switch and the scheduled law to settle after it (the slowest to settle
#: is PID taking over at sea state 0 after a 170 deg step; docs/controller.md,
#: "What the manoeuvre matrix shows").
UNKNOWN_WINDOW_DELAY: float = 40.0 + FIRST_ESTIMATE + 40.0
#: Length of every steady window, s.
STEADY_LENGTH: float = 30.0
#: Largest fusion / scheduled-strategy ratio of the seed-mean steady peak |e|.
PEAK_RATIO: float = 1.2
#: Switches counted from this long after the last reference change, s.
SWITCH_GRACE: float = 5.0
#: Shortest accepted time between two switches, s (closer is chattering).
MIN_DWELL: float = 10.0
#: Trace decimation for the figures (every Nth communication point: 0.1 s).
TRACE_DECIMATION: int = 10


@dataclass(frozen=True)
class Manoeuvre:
    """One manoeuvre: a reference profile from an initial heading, and its window.

    Attributes:
        name: short key.
        family: the figure it belongs to.
        title: what it is, for tables and legends.
        initial_heading_deg: the plant's initial heading (deg).
        changes: ``(time s, reference deg)`` pairs of the reference profile.
        steady_start: start of the steady window with the code told (s).
        sea_change: ``(time s, code)``: the sea state changes to `code` at
            that time (the case's code holds before); None for a fixed sea.
    """

    name: str
    family: str
    title: str
    initial_heading_deg: float
    changes: tuple[tuple[float, float], ...]
    steady_start: float
    sea_change: tuple[float, int] | None = None

    @property
    def steady_start_unknown(self) -> float:
        """Start of the steady window with the code unknown (s)."""
        return max(self.steady_start, self.last_change + UNKNOWN_WINDOW_DELAY)

    @property
    def stop_time(self) -> float:
        return self.steady_start_unknown + STEADY_LENGTH

    @property
    def last_change(self) -> float:
        return self.changes[-1][0]

    def reference(self) -> PiecewiseReference:
        return PiecewiseReference(tuple(t for t, _ in self.changes), tuple(math.radians(h) for _, h in self.changes))


def _steady_start(largest_leg_deg: float, last_change: float, adrc_acceleration: float = 0.27) -> float:
    """Window start: ADRC's arranged transient over the largest leg, 15 s to
    settle, never before :data:`EARLIEST_STEADY_START`; rounded up to 5 s."""
    arrival = last_change + 2.0 * math.sqrt(largest_leg_deg / adrc_acceleration) + 15.0
    return max(EARLIEST_STEADY_START, 5.0 * math.ceil(arrival / 5.0))


def _step(step_deg: float) -> Manoeuvre:
    return Manoeuvre(
        f"step{step_deg:g}", "steps", f"{step_deg:g} deg step", 0.0, ((0.0, step_deg),), _steady_start(step_deg, 0.0)
    )


#: The matrix's manoeuvres by name (fixed sea) and the sea-state changes in a turn.
MANOEUVRES: dict[str, Manoeuvre] = {
    m.name: m
    for m in (
        _step(8.0),
        _step(30.0),
        _step(90.0),
        _step(170.0),
        Manoeuvre("north", "turn through north", "turn 350 -> 10 deg", 350.0, ((0.0, 10.0),), _steady_start(20.0, 0.0)),
        Manoeuvre(
            "zigzag", "zig-zag", "20/20 deg zig-zag", 0.0, ((0.0, 20.0), (25.0, -20.0)), _steady_start(40.0, 25.0)
        ),
    )
}
#: 90 deg turn with the sea changing 10 s into it (code before -> after).
SEA_CHANGES: tuple[tuple[int, int], ...] = ((1, 4), (4, 1))
SEA_CHANGE_TIME: float = 10.0


def sea_change_manoeuvre(after: int) -> Manoeuvre:
    return Manoeuvre(
        f"sea_change_to_{after}",
        "sea-state change in a turn",
        f"90 deg turn, sea -> {after} at 10 s",
        0.0,
        ((0.0, 90.0),),
        _steady_start(90.0, 0.0),
        (SEA_CHANGE_TIME, after),
    )


@dataclass(frozen=True)
class MatrixCase:
    """One cell of the matrix: a manoeuvre at a sea-state code (before any
    change) with a strategy; `told`: the controller gets the code."""

    manoeuvre: Manoeuvre
    code: int
    strategy: str
    told: bool = True

    @property
    def final_code(self) -> int:
        return self.manoeuvre.sea_change[1] if self.manoeuvre.sea_change else self.code

    @property
    def stop_time(self) -> float:
        """The fusion told the code is judged over the told window only; every
        other case runs through the later window too (the fixed laws are the
        reference of both)."""
        m = self.manoeuvre
        return m.steady_start + STEADY_LENGTH if self.strategy == "fusion" and self.told else m.stop_time

    @property
    def key(self) -> tuple[str, int, str, bool]:
        return (self.manoeuvre.name, self.code, self.strategy, self.told)

    @property
    def label(self) -> str:
        knows = "" if self.strategy != "fusion" else (" told" if self.told else " unknown")
        return f"{self.manoeuvre.name}/SS{self.code}/{self.strategy}{knows}"


def matrix_cases(
    manoeuvres: Iterable[Manoeuvre] | None = None,
    codes: Iterable[int] = CODES,
    sea_changes: Iterable[tuple[int, int]] = SEA_CHANGES,
) -> list[MatrixCase]:
    """Every case: each manoeuvre at each code for the fixed laws (told) and the
    fusion (told and unknown), then the sea-state changes in a turn."""
    chosen = list(MANOEUVRES.values()) if manoeuvres is None else list(manoeuvres)
    cells = [(m, code) for m in chosen for code in codes]
    cells += [(sea_change_manoeuvre(after), before) for before, after in sea_changes]
    out: list[MatrixCase] = []
    for m, code in cells:
        out += [MatrixCase(m, code, s) for s in strategies.FIXED]
        out += [MatrixCase(m, code, "fusion", True), MatrixCase(m, code, "fusion", False)]
    return out


def experiment(case: MatrixCase, seed: int) -> Experiment:
    """The co-simulation of `case` with plant seed `seed` (the paper campaign's
    calibrated wave gain; waves, current and sensor noise as the code gives)."""
    m = case.manoeuvre
    schedule: tuple[tuple[float, int], ...] = ((0.0, case.code),)
    if m.sea_change is not None:
        schedule += (m.sea_change,)
    return Experiment(
        stop_time=case.stop_time,
        reference=m.reference(),
        sea_state=schedule,
        plant_parameters={
            "seed": seed,
            **{name: value for name, (value, _) in CALIBRATION.items()},
            "initial_heading": math.radians(m.initial_heading_deg) % (2.0 * math.pi),
        },
        controller_parameters={"strategy": strategies.CODES[case.strategy]},
        controller_knows_sea_state=case.told,
    )


@dataclass(frozen=True)
class Switch:
    time: float
    to_strategy: int
    rudder_jump_deg: float
    largest_change_before_deg: float


@dataclass(frozen=True)
class WindowFigures:
    """Heading error over a steady window (deg)."""

    peak: float
    mean: float
    rmse: float

    @staticmethod
    def of(error_deg: np.ndarray) -> "WindowFigures":
        return WindowFigures(
            float(np.max(np.abs(error_deg))), float(np.mean(error_deg)), float(np.sqrt(np.mean(error_deg * error_deg)))
        )


@dataclass(frozen=True)
class ManoeuvreRun:
    """What one run leaves for the matrix: the figures over the window with
    the code told and with it unknown, switches and a decimated trace (for
    the figures)."""

    case: MatrixCase
    seed: int
    told_window: WindowFigures
    #: None for a run that ends before the unknown window (the fusion told).
    unknown_window: WindowFigures | None
    switches: tuple[Switch, ...]
    final_strategy: int
    trace_time: np.ndarray = field(repr=False)
    trace_heading_deg: np.ndarray = field(repr=False)
    trace_reference_deg: np.ndarray = field(repr=False)
    trace_active: np.ndarray = field(repr=False)

    def window(self, told: bool) -> WindowFigures:
        figures = self.told_window if told else self.unknown_window
        if figures is None:
            raise ValueError(f"{self.case.label} seed {self.seed} does not run through the unknown window")
        return figures

    @property
    def steady(self) -> WindowFigures:
        """The figures over this case's own window."""
        return self.window(self.case.told)

    @property
    def late_switches(self) -> tuple[Switch, ...]:
        """Switches from :data:`SWITCH_GRACE` after the last reference change on."""
        start = self.case.manoeuvre.last_change + SWITCH_GRACE
        return tuple(s for s in self.switches if s.time >= start)


def _switches(time: np.ndarray, active: np.ndarray, rudder_deg: np.ndarray) -> tuple[Switch, ...]:
    change = np.abs(np.diff(rudder_deg))  # change[i - 1]: sample i - 1 -> i
    out = []
    for k in np.flatnonzero(active[1:] != active[:-1]) + 1:
        before = (time[1:] >= time[k] - 1.0 - 1e-9) & (time[1:] < time[k] - 1e-9)
        out.append(
            Switch(
                float(time[k]),
                int(active[k]),
                float(change[k - 1]),
                float(change[before].max()) if np.any(before) else math.nan,
            )
        )
    return tuple(out)


def keep(case: MatrixCase, seed: int, result: CoSimResult) -> ManoeuvreRun:
    """Reduce a run to its steady-window figures (true heading, deg)."""
    error = angles.ssa_deg(np.degrees(result.reference) - np.degrees(result.heading))
    m = case.manoeuvre
    told = metrics.window_mask(result.time, (m.steady_start, m.steady_start + STEADY_LENGTH))
    unknown = metrics.window_mask(result.time, (m.steady_start_unknown, None))
    active = result["controller.active_strategy"].astype(np.int32)
    rudder = np.degrees(result["controller.rudder_command"])
    d = slice(None, None, TRACE_DECIMATION)
    # Unwrapped for the figures; at 0.1 s the heading moves far less than 180 deg.
    heading = np.degrees(np.unwrap(result.heading[d]))
    reference = np.degrees(np.unwrap(result.reference[d]))
    return ManoeuvreRun(
        case=case,
        seed=seed,
        told_window=WindowFigures.of(error[told]),
        unknown_window=WindowFigures.of(error[unknown]) if np.any(unknown) else None,
        switches=_switches(result.time, active, rudder),
        final_strategy=int(active[-1]),
        trace_time=result.time[d].copy(),
        trace_heading_deg=heading,
        trace_reference_deg=reference,
        trace_active=active[d],
    )


# ------------------------------------------------------------------------
# The matrix and its criteria
# ------------------------------------------------------------------------


@dataclass(frozen=True)
class CellSummary:
    """Seed statistics of one case."""

    case: MatrixCase
    peak: float
    worst_abs_mean: float
    rmse: float
    switches: tuple[int, ...]
    seeds: int


def summarise(runs: Sequence[ManoeuvreRun], told: bool = True) -> CellSummary:
    """Seed statistics over the window with the code `told` (or unknown)."""
    w = [r.window(told) for r in runs]
    return CellSummary(
        runs[0].case,
        float(np.mean([x.peak for x in w])),
        float(max(abs(x.mean) for x in w)),
        float(np.mean([x.rmse for x in w])),
        tuple(len(r.switches) for r in runs),
        len(runs),
    )


def group(runs: Iterable[ManoeuvreRun]) -> dict[tuple[str, int, str, bool], list[ManoeuvreRun]]:
    """Runs by case key, seeds in order."""
    out: dict[tuple[str, int, str, bool], list[ManoeuvreRun]] = {}
    for r in runs:
        out.setdefault(r.case.key, []).append(r)
    for v in out.values():
        v.sort(key=lambda r: r.seed)
    return out


@dataclass(frozen=True)
class Verdict:
    """The criteria of one fusion case, with the figures behind them."""

    case: MatrixCase
    scheduled: str
    ratio_to_scheduled: float
    ratio_to_pid: float
    """Fusion over PID alone (judged only where the schedule does not pick PID)."""
    worst_offset_margin: float
    """Largest |mean e| / allowed offset over the seeds (<= 1 passes)."""
    late_switches: int
    """Largest number of switches after the grace time in one seed."""
    min_dwell: float
    worst_jump_ratio: float
    """Largest rudder jump at a switch over the largest change in the second before it."""

    @property
    def failures(self) -> list[str]:
        out = []
        if self.ratio_to_scheduled > PEAK_RATIO:
            out.append(f"peak {self.ratio_to_scheduled:.2f} x {self.scheduled}")
        if self.scheduled != "PID" and self.ratio_to_pid > 1.0:
            out.append(f"peak {self.ratio_to_pid:.2f} x PID")
        if self.worst_offset_margin > 1.0:
            out.append(f"offset {self.worst_offset_margin:.2f} x allowed")
        if self.late_switches > 1:
            out.append(f"{self.late_switches} switches")
        if self.min_dwell < MIN_DWELL:
            out.append(f"switches {self.min_dwell:.1f} s apart")
        if self.worst_jump_ratio > 1.0:
            out.append(f"rudder jump {self.worst_jump_ratio:.2f} x")
        return out


def criteria(
    groups: Mapping[tuple[str, int, str, bool], list[ManoeuvreRun]], schedule: Mapping[int, int]
) -> list[Verdict]:
    """The criteria of every fusion case in `groups` (needs the fixed laws'
    runs of the same manoeuvre, code and seeds). `schedule`: strategy code per
    sea-state code, as the controller FMU declares it."""
    verdicts = []
    for (name, code, strategy, told), fused in groups.items():
        if strategy != "fusion":
            continue
        case = fused[0].case
        scheduled = strategies.name_of(schedule[case.final_code])
        reference = groups[(name, code, scheduled, True)]
        pid = groups[(name, code, "PID", True)]
        by_seed = {r.seed: r.window(told) for r in reference}
        offset = max(abs(r.steady.mean) / max(0.05, 0.1 * by_seed[r.seed].peak) for r in fused)
        dwell = [b.time - a.time for r in fused for a, b in zip(r.switches, r.switches[1:])]
        jumps = [
            s.rudder_jump_deg / s.largest_change_before_deg
            if s.largest_change_before_deg > 0
            else (0.0 if s.rudder_jump_deg == 0 else math.inf)
            for r in fused
            for s in r.switches
        ]
        peak = np.mean([r.steady.peak for r in fused])
        verdicts.append(
            Verdict(
                case=case,
                scheduled=scheduled,
                ratio_to_scheduled=float(peak / np.mean([r.window(told).peak for r in reference])),
                ratio_to_pid=float(peak / np.mean([r.window(told).peak for r in pid])),
                worst_offset_margin=float(offset),
                late_switches=max(len(r.late_switches) for r in fused),
                min_dwell=min(dwell, default=math.inf),
                worst_jump_ratio=max(jumps, default=0.0),
            )
        )
    return verdicts


__all__ = [
    "CODES",
    "FIRST_ESTIMATE",
    "MANOEUVRES",
    "PEAK_RATIO",
    "SEA_CHANGES",
    "CellSummary",
    "Manoeuvre",
    "ManoeuvreRun",
    "MatrixCase",
    "Verdict",
    "WindowFigures",
    "criteria",
    "experiment",
    "group",
    "keep",
    "matrix_cases",
    "sea_change_manoeuvre",
    "summarise",
]
