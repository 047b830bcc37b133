"""The paper's sea trials (Section 4.2, Tables 6-7, Figs. 10-12) in simulation.

The trial: the vehicle cruises at 1.5 m/s and holds a desired heading of
300 deg under a fixed sea state; during the run the operator switches the
control law, and the heading over a window before and after the switch is
compared.

* Scenario 1 (Table 6): PID switches to ADRC under sea state 3.
* Scenario 2 (Table 7): ADRC switches to FOADRC under sea state 4.

How the switch is made here, within ONE co-simulation per seed: the
controller runs the fusion (``strategy`` = 0) and is *told* a sea-state code
through :attr:`~auvsim.cosim.Experiment.controller_sea_state` (the plant's
``sea_state`` input keeps the true code throughout): the code whose schedule
entry is the earlier law until :data:`SWITCH_TIME`, then the code of the later
law (scenario 1: code 1 = PID, then 3 = ADRC; scenario 2: code 3 = ADRC, then
4 = FOADRC). The supervisor keeps its default settings: its schedule bias
lets the code decide, and it does not switch while the vehicle manoeuvres, so
the earlier law makes the turn and the law changes once, at the next
controller sample after :data:`SWITCH_TIME`. :func:`analyse_run` checks that
each window was driven by its law alone.

Timeline (s): the turn from 0 deg to 300 deg (the short way, -60 deg) starts at
0 and has settled by :data:`EARLIER_WINDOW` start (ADRC's arranged transient
takes about ``2 sqrt(60 / 0.27) = 30 s``; 60 s leaves a margin of 2); the
earlier law's 40 s window ends at the switch; :data:`TRANSFER_TIME` s for the
bumpless transfer; then the later law's 40 s window.

Metrics per window, degrees (the paper's Tables 6-7):

* Max, Min, RMS of the heading (true heading ``plant.heading``, unwrapped,
  then shifted by a whole number of turns to lie around 300 deg);
* RMSE of the heading error ``e = ssa(300 deg - heading)``;
* SSE, the steady-state error, defined here as ``|mean e|`` over the window.
  In the trial it behaves exactly like that: every SSE of Tables 6-7 equals
  300 deg minus the RMS heading to 0.01 deg. (This is not Table 3's SSE, the
  peak ``|e|`` of the step scenarios in :mod:`auvsim.metrics`.)

Per seed, then mean and standard deviation over seeds, with the percentage
reductions ``(earlier - later) / earlier`` of RMSE and SSE (per seed and of
the seed means) beside the paper's.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import angles, metrics
from .analysis import Spread
from . import strategies
from .campaign import CALIBRATION
from .engine import MASTERS
from .runners import run_jobs
from .cosim import CoSimResult, Experiment
from .report import DASH, fmt_deg, fmt_paper, fmt_spread

# ---------------------------------------------------------------- scenario

#: Desired heading of both trials (deg).
REFERENCE_DEG: float = 300.0
#: Heading at the start of the run (deg): the vehicle turns -60 deg to the reference.
INITIAL_HEADING_DEG: float = 0.0
#: Cruise speed (m/s), the plant's ``speed`` parameter.
CRUISE_SPEED: float = 1.5
#: Largest unwrapped heading (deg) allowed in a run: a turn the short way
#: (0 -> -60 deg) never goes much above 0 (waves move it by about a degree);
#: the long way round (+300 deg) would.
SHORT_TURN_LIMIT_DEG: float = 5.0

#: Start of the earlier law's window (s): the turn has settled.
SETTLE_TIME: float = 60.0
#: Length of each comparison window (s), as the paper's (1860-1900 s).
WINDOW_LENGTH: float = 40.0
#: When the controller is told the later law's code (s): the end of the earlier window.
SWITCH_TIME: float = SETTLE_TIME + WINDOW_LENGTH
#: Time left for the bumpless transfer between the switch and the later window (s).
TRANSFER_TIME: float = 10.0
#: End of the run (s): the end of the later window.
STOP_TIME: float = SWITCH_TIME + TRANSFER_TIME + WINDOW_LENGTH
#: The earlier and the later law's windows (s, ends included).
EARLIER_WINDOW: tuple[float, float] = (SETTLE_TIME, SWITCH_TIME)
LATER_WINDOW: tuple[float, float] = (SWITCH_TIME + TRANSFER_TIME, STOP_TIME)

#: Name of each value of the controller's ``active_strategy`` output.
STRATEGY_NAMES: dict[int, str] = {code: name for name, code in strategies.CODES.items() if code > 0}

#: The metric names, in the order of the paper's tables.
METRICS: tuple[str, ...] = ("Max", "Min", "RMS", "RMSE", "SSE")
#: The metrics whose reductions are compared.
REDUCED_METRICS: tuple[str, ...] = ("RMSE", "SSE")


@dataclass(frozen=True)
class Scenario:
    """One sea trial: a fixed sea state, the earlier and the later law.

    Attributes:
        key: short name (``ss3``, ``ss4``), used for files and lookups.
        title: the paper's name of the scenario.
        table: the paper's table of the scenario.
        sea_state: the true sea-state code (the plant's, throughout).
        code_before: code the controller is told until :data:`SWITCH_TIME`.
        code_after: code the controller is told from :data:`SWITCH_TIME` on.
        earlier: the law the schedule picks for ``code_before``.
        later: the law the schedule picks for ``code_after``.
    """

    key: str
    title: str
    table: str
    sea_state: int
    code_before: int
    code_after: int
    earlier: str
    later: str


#: The two scenarios of Section 4.2 (the controller's default schedule maps
#: code 1 to PID, 3 to ADRC and 4 to FOADRC).
SCENARIOS: tuple[Scenario, ...] = (
    Scenario("ss3", "Scenario 1: PID switches to ADRC under sea state 3", "Table 6", 3, 1, 3, "PID", "ADRC"),
    Scenario("ss4", "Scenario 2: ADRC switches to FOADRC under sea state 4", "Table 7", 4, 3, 4, "ADRC", "FOADRC"),
)


@dataclass(frozen=True)
class WindowMetrics:
    """The Tables 6-7 statistics of one window (deg)."""

    max: float
    min: float
    rms: float
    rmse: float
    sse: float

    def get(self, name: str) -> float:
        """The value of metric ``name`` (one of :data:`METRICS`)."""
        return float(getattr(self, name.lower()))


#: The paper's Tables 6-7 (deg), by scenario key and law.
PAPER_METRICS: dict[str, dict[str, WindowMetrics]] = {
    "ss3": {
        "PID": WindowMetrics(297.83, 292.67, 295.69, 4.46, 4.30),
        "ADRC": WindowMetrics(298.76, 293.63, 297.00, 3.12, 3.00),
    },
    "ss4": {
        "ADRC": WindowMetrics(297.6, 285.1, 290.18, 10.63, 9.82),
        "FOADRC": WindowMetrics(299.6, 292.5, 295.70, 4.52, 4.30),
    },
}
#: The reductions (%) the paper states in the text, by scenario key and metric.
PAPER_STATED_REDUCTIONS: dict[str, dict[str, float]] = {
    "ss3": {"SSE": 30.2},
    "ss4": {"RMSE": 57.5, "SSE": 56.1},
}


def scenario_by_key(key: str) -> Scenario:
    """The scenario named ``key`` (``ss3`` or ``ss4``)."""
    for scenario in SCENARIOS:
        if scenario.key == key:
            return scenario
    raise KeyError(f"no sea-trial scenario {key!r}; known: {', '.join(s.key for s in SCENARIOS)}")


def paper_reduction(scenario: Scenario, metric: str) -> tuple[float, bool]:
    """The paper's reduction (%) of ``metric`` and whether the text states it
    (True) or it is derived here from the table (False)."""
    stated = PAPER_STATED_REDUCTIONS[scenario.key].get(metric)
    if stated is not None:
        return stated, True
    table = PAPER_METRICS[scenario.key]
    return reduction_percent(table[scenario.earlier].get(metric), table[scenario.later].get(metric)), False


# ---------------------------------------------------------------- running


def experiment(scenario: Scenario, seed: int) -> Experiment:
    """The co-simulation of ``scenario`` with plant seed ``seed`` (see the module docstring)."""
    plant = {
        "initial_heading": math.radians(INITIAL_HEADING_DEG),
        "speed": CRUISE_SPEED,
        "seed": seed,
        "wave_gain": CALIBRATION["wave_gain"][0],
    }
    controller = {"strategy": strategies.CODES["fusion"]}
    return Experiment(
        stop_time=STOP_TIME,
        reference=math.radians(REFERENCE_DEG),
        sea_state=((0.0, scenario.sea_state),),
        plant_parameters=plant,
        controller_parameters=controller,
        controller_sea_state=((0.0, scenario.code_before), (SWITCH_TIME, scenario.code_after)),
    )


@dataclass
class TrialRecord:
    """What one run keeps: time (s), the true heading unwrapped from the
    initial heading (deg), the rudder command (deg), the active strategy."""

    scenario: str
    seed: int
    time: np.ndarray
    heading_deg: np.ndarray
    rudder_deg: np.ndarray
    active_strategy: np.ndarray


def record(scenario: Scenario, seed: int, result: CoSimResult) -> TrialRecord:
    """Keep the few signals the analysis and the figures need."""
    initial = math.radians(INITIAL_HEADING_DEG)
    heading = np.degrees(initial + metrics.relative_heading(result.heading, initial))
    return TrialRecord(
        scenario=scenario.key,
        seed=seed,
        time=result.time,
        heading_deg=heading,
        rudder_deg=np.degrees(result["controller.rudder_command"]),
        active_strategy=result["controller.active_strategy"].astype(np.int8),
    )


# ---------------------------------------------------------------- metrics


def heading_around(heading_deg: np.ndarray, reference_deg: float = REFERENCE_DEG) -> np.ndarray:
    """An unwrapped heading shifted by a whole number of turns so that its mean
    lies within 180 deg of ``reference_deg`` (-60 deg becomes 300 deg)."""
    psi = np.asarray(heading_deg, dtype=np.float64)
    turns = np.round((float(np.mean(psi)) - reference_deg) / 360.0)
    return psi - 360.0 * turns


def window_metrics(
    time: np.ndarray, heading_deg: np.ndarray, window: tuple[float, float], reference_deg: float = REFERENCE_DEG
) -> WindowMetrics:
    """Max, Min, RMS of the heading, RMSE and SSE = ``|mean e|`` of
    ``e = ssa(reference - heading)`` over ``window`` (s, ends included).

    ``heading_deg`` is the true heading unwrapped (deg); it is expressed
    around the reference (:func:`heading_around`) over the window.

    Raises:
        ValueError: if the window holds no sample.
    """
    mask = metrics.window_mask(time, window)
    if not np.any(mask):
        raise ValueError(f"window {window} contains no samples")
    psi = heading_around(np.asarray(heading_deg, dtype=np.float64)[mask], reference_deg)
    error = angles.ssa_deg(reference_deg - psi)
    return WindowMetrics(
        max=float(np.max(psi)),
        min=float(np.min(psi)),
        rms=metrics.rms(psi),
        rmse=metrics.rms(error),
        sse=float(abs(np.mean(error))),
    )


def reduction_percent(earlier: float, later: float) -> float:
    """``(earlier - later) / earlier`` in percent (nan if ``earlier`` is 0)."""
    return 100.0 * (earlier - later) / earlier if earlier != 0.0 else math.nan


class SeaTrialError(RuntimeError):
    """A run does not show the intended trial (the long way round, another law)."""


@dataclass(frozen=True)
class RunAnalysis:
    """The analysis of one seed of one scenario."""

    seed: int
    earlier: WindowMetrics
    later: WindowMetrics
    #: Every change of ``active_strategy`` in the run: ``(time s, from, to)``.
    switches: tuple[tuple[float, int, int], ...]
    #: Largest unwrapped heading of the run (deg); the turn goes the short way if small.
    max_unwrapped_heading: float
    #: Largest ``|e|`` (deg) in the earlier and in the later window.
    peak_error_earlier: float
    peak_error_later: float

    def reduction(self, metric: str) -> float:
        """Reduction (%) of ``metric`` from the earlier to the later window."""
        return reduction_percent(self.earlier.get(metric), self.later.get(metric))


def _law_in(run: TrialRecord, window: tuple[float, float]) -> set[int]:
    """The set of ``active_strategy`` values over ``window``."""
    return {int(s) for s in np.unique(run.active_strategy[metrics.window_mask(run.time, window)])}


def analyse_run(scenario: Scenario, run: TrialRecord) -> RunAnalysis:
    """Window metrics, switches and turn direction of one run.

    Raises:
        SeaTrialError: if the turn went the long way round, or a window was
            not driven by its law alone.
    """
    top = float(np.max(run.heading_deg))
    if top > SHORT_TURN_LIMIT_DEG:
        raise SeaTrialError(
            f"{scenario.key} seed {run.seed}: the heading reached {top:.1f} deg (unwrapped "
            f"from {INITIAL_HEADING_DEG:g} deg): the turn to {REFERENCE_DEG:g} deg went the long way"
        )
    for window, law in ((EARLIER_WINDOW, scenario.earlier), (LATER_WINDOW, scenario.later)):
        laws = _law_in(run, window)
        if laws != {strategies.CODES[law]}:
            names = ", ".join(STRATEGY_NAMES.get(s, str(s)) for s in sorted(laws))
            raise SeaTrialError(
                f"{scenario.key} seed {run.seed}: {names} active in the window {window} s, not {law} alone"
            )
    stats = metrics.switch_statistics(run.time, run.active_strategy, run.rudder_deg)
    peaks = []
    for window in (EARLIER_WINDOW, LATER_WINDOW):
        mask = metrics.window_mask(run.time, window)
        peaks.append(float(np.max(np.abs(angles.ssa_deg(REFERENCE_DEG - run.heading_deg[mask])))))
    return RunAnalysis(
        seed=run.seed,
        earlier=window_metrics(run.time, run.heading_deg, EARLIER_WINDOW),
        later=window_metrics(run.time, run.heading_deg, LATER_WINDOW),
        switches=tuple((e.time, e.from_strategy, e.to_strategy) for e in stats.events),
        max_unwrapped_heading=top,
        peak_error_earlier=peaks[0],
        peak_error_later=peaks[1],
    )


@dataclass(frozen=True)
class ScenarioSummary:
    """A scenario over all seeds."""

    scenario: Scenario
    runs: tuple[RunAnalysis, ...]

    @property
    def seeds(self) -> int:
        return len(self.runs)

    def earlier(self, metric: str) -> Spread:
        """Spread over seeds of ``metric`` in the earlier law's window."""
        return Spread.of(r.earlier.get(metric) for r in self.runs)

    def later(self, metric: str) -> Spread:
        """Spread over seeds of ``metric`` in the later law's window."""
        return Spread.of(r.later.get(metric) for r in self.runs)

    def reduction_per_seed(self, metric: str) -> Spread:
        """Spread over seeds of the per-seed reduction (%) of ``metric``."""
        return Spread.of(r.reduction(metric) for r in self.runs)

    def reduction_median(self, metric: str) -> float:
        """Median over seeds of the per-seed reduction (%) of ``metric``."""
        return float(np.median([r.reduction(metric) for r in self.runs]))

    def reduction_of_means(self, metric: str) -> float:
        """Reduction (%) of the seed means of ``metric``."""
        return reduction_percent(self.earlier(metric).mean, self.later(metric).mean)

    def switch_times(self) -> Spread:
        """Spread over seeds of the time (s) of the first switch after the
        controller is told the later code."""
        return Spread.of(next((t for t, _, _ in r.switches if t >= SWITCH_TIME), math.nan) for r in self.runs)

    def switch_counts(self) -> list[int]:
        """Number of switches of each run."""
        return [len(r.switches) for r in self.runs]


@dataclass
class SeaTrialResults:
    """Both scenarios: the summaries and the kept runs, by scenario key."""

    summaries: dict[str, ScenarioSummary]
    records: dict[str, list[TrialRecord]]


def analyse(records: Iterable[TrialRecord]) -> SeaTrialResults:
    """Group the runs by scenario (seeds in order) and analyse each."""
    grouped: dict[str, list[TrialRecord]] = {}
    for run in records:
        grouped.setdefault(run.scenario, []).append(run)
    summaries = {}
    for key, runs in grouped.items():
        runs.sort(key=lambda r: r.seed)
        scenario = scenario_by_key(key)
        summaries[key] = ScenarioSummary(scenario, tuple(analyse_run(scenario, r) for r in runs))
    order = [s.key for s in SCENARIOS if s.key in grouped]
    return SeaTrialResults({k: summaries[k] for k in order}, {k: grouped[k] for k in order})


def run_sea_trials(
    seeds: Iterable[int],
    plant_fmu: str | Path,
    controller_fmu: str | Path,
    scenarios: Sequence[Scenario] = SCENARIOS,
    workers: int | None = None,
    progress: bool = True,
    master: str = MASTERS[0],
) -> SeaTrialResults:
    """Run every scenario for every seed on worker processes (with `master`) and analyse the runs."""
    records = run_jobs(
        list(scenarios),
        list(seeds),
        experiment,
        record,
        plant_fmu,
        controller_fmu,
        workers=workers,
        progress=progress,
        master=master,
    )
    results = analyse(records)
    return results


# ---------------------------------------------------------------- report


def _fmt_percent(x: float) -> str:
    return f"{x:.1f} %" if math.isfinite(x) else "n/a"


def _fmt_percent_spread(s: Spread, median: float) -> str:
    if not math.isfinite(s.mean):
        return "n/a"
    return f"{s.mean:.1f} ± {s.std:.1f} % (median {median:.1f} %)"


def _fmt_metric(s: Spread) -> str:
    """``mean ± std``: a heading (>= 100 deg) with 2 decimals, as the paper prints it, an error with 3 digits."""
    if abs(s.mean) >= 100.0:
        return f"{s.mean:.2f} ± {fmt_deg(s.std)}"
    return fmt_spread(s)


def _fmt_ratio(ours: float, published: float) -> str:
    """ours / paper: 2 decimals, or 2 significant digits below 0.1."""
    if not (math.isfinite(ours) and math.isfinite(published)) or published <= 0.0:
        return DASH
    ratio = ours / published
    return f"{ratio:.2f}" if abs(ratio) >= 0.1 else f"{ratio:.2g}"


def _markdown_table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def format_metrics_table(summary: ScenarioSummary) -> str:
    """Method | Max | Min | RMS | RMSE | SSE (deg): per law ours (mean ± std
    over seeds), the paper's and the ratio ours / paper."""
    scenario = summary.scenario
    header = ["Method", "", *[f"{m} (deg)" for m in METRICS]]
    rows = []
    for law, spread in ((scenario.earlier, summary.earlier), (scenario.later, summary.later)):
        published = PAPER_METRICS[scenario.key][law]
        ours = {m: spread(m) for m in METRICS}
        rows.append([law, f"ours ({summary.seeds} seeds)", *[_fmt_metric(ours[m]) for m in METRICS]])
        rows.append([law, "paper", *[fmt_paper(published.get(m)) for m in METRICS]])
        rows.append([law, "ours / paper", *[_fmt_ratio(ours[m].mean, published.get(m)) for m in METRICS]])
    return _markdown_table(header, rows)


def format_reductions_table(summary: ScenarioSummary) -> str:
    """The RMSE and SSE reductions (%), ours (per seed and of the means) beside the paper's."""
    scenario = summary.scenario
    header = ["Reduction (%)", "ours, per seed: mean ± std (median)", "ours, of the seed means", "paper"]
    rows = []
    for metric in REDUCED_METRICS:
        published, stated = paper_reduction(scenario, metric)
        paper_cell = f"{published:.1f} %" + ("" if stated else f" (from {scenario.table})")
        rows.append(
            [
                f"{metric}, {scenario.earlier} → {scenario.later}",
                _fmt_percent_spread(summary.reduction_per_seed(metric), summary.reduction_median(metric)),
                _fmt_percent(summary.reduction_of_means(metric)),
                paper_cell,
            ]
        )
    return _markdown_table(header, rows)


def format_switch(summary: ScenarioSummary) -> str:
    """The detected switch: time, strategy pair and count per run."""
    scenario = summary.scenario
    times = summary.switch_times()
    counts = summary.switch_counts()
    pairs = {
        (STRATEGY_NAMES.get(a, str(a)), STRATEGY_NAMES.get(b, str(b))) for r in summary.runs for _, a, b in r.switches
    }
    pair_text = ", ".join(f"{a} → {b}" for a, b in sorted(pairs)) or "none"
    once = sum(1 for c in counts if c == 1)
    return (
        f"Switch detected from `controller.active_strategy`: at t = {times.mean:.2f} s "
        f"(range {times.min:.2f}-{times.max:.2f} s over the seeds; the controller is told code "
        f"{scenario.code_after} at {SWITCH_TIME:g} s), strategy pairs seen: {pair_text}; exactly one switch "
        f"in {once} of {len(counts)} runs."
    )


def _why_different(results: SeaTrialResults) -> str:
    """The paragraph on why the absolute numbers differ from the trial's."""
    lines = [
        "**Why the absolute numbers differ.** In the trial the SSE is 300 deg minus the RMS heading "
        "(4.30, 3.00, 9.82 and 4.30 deg, to 0.01 deg): the vehicle held a standing offset of 3-10 deg "
        "below the desired heading, and the RMSE is mostly that offset (sqrt(RMSE² - SSE²) leaves 0.9-4.1 deg "
        "of oscillation). The simulated vehicle has no such offset: the plant has no standing yaw moment (no "
        "steering bias, trim moment or compass error, which a real vehicle has), and the PID's integral and the "
        "ESO of ADRC and FOADRC would remove one anyway. Our errors are "
        "the wave-driven oscillation, so our RMSE is a fraction of the trial's, our SSE (|mean e| over 40 s) is "
        "the hundredths to a tenth of a degree left when that oscillation is averaged, and Max, Min and RMS sit within "
        "a degree or two of 300 deg (ratios near 1 say only that both hold about 300 deg). The reductions are the "
        "comparable quantity: they say whether the later law holds the heading better than the earlier one "
        "under the same sea. The RMSE reduction is the robust one; the SSE reduction is a ratio of two small, "
        "noisy numbers (per seed it scatters by hundreds of percent), so read it from the seed means."
    ]
    for summary in results.summaries.values():
        sc = summary.scenario
        sse = summary.reduction_of_means("SSE")
        if math.isfinite(sse) and sse <= 0.0:
            lines.append(
                f"\n\nIn {sc.title.split(':')[0].lower()} the SSE is *not* reduced ({_fmt_percent(sse)}): "
                f"{sc.earlier}'s |mean e| over its window is {fmt_deg(summary.earlier('SSE').mean)} deg, "
                f"{sc.later}'s {fmt_deg(summary.later('SSE').mean)} deg."
            )
    return "".join(lines)


def report_section(results: SeaTrialResults, figure_paths: Sequence[Path] = (), relative_to: Path | None = None) -> str:
    """The Markdown section "Sea trials in simulation (Section 4.2, Tables 6-7)".

    ``figure_paths`` are embedded as images, relative to ``relative_to``
    (the directory of the Markdown file) when given.
    """
    seeds = sorted({s.seeds for s in results.summaries.values()})
    seed_text = f"{seeds[0]}-{seeds[-1]}" if len(seeds) > 1 else str(seeds[0] if seeds else 0)
    parts = [
        "## Sea trials in simulation (Section 4.2, Tables 6-7)",
        "",
        f"The trial's setting: desired heading {REFERENCE_DEG:g} deg from an initial heading of "
        f"{INITIAL_HEADING_DEG:g} deg (the vehicle turns the short way, -60 deg; checked in every run: the "
        f"unwrapped heading never exceeds +{SHORT_TURN_LIMIT_DEG:g} deg), cruise speed {CRUISE_SPEED:g} m/s "
        f"(plant `speed`), the sea state fixed, wave gain {CALIBRATION['wave_gain'][0]:g} (the calibrated "
        f"value), {seed_text} seeds per scenario. One run per seed: the controller runs the fusion and is told "
        f"the sea-state code of the earlier law until {SWITCH_TIME:g} s, then that of the later law (the plant "
        f"sees the true code throughout) and switches with its own supervisor settings. Windows: the earlier "
        f"law over "
        f"{EARLIER_WINDOW[0]:g}-{EARLIER_WINDOW[1]:g} s (the turn has settled), {TRANSFER_TIME:g} s for the "
        f"transfer, the later law over {LATER_WINDOW[0]:g}-{LATER_WINDOW[1]:g} s (40 s each, as the paper's).",
        "",
        "Max, Min and RMS are of the true heading (deg, unwrapped and expressed around 300 deg); RMSE is of "
        "e = ssa(300 deg - heading); SSE is the steady-state error, defined here as |mean e| over the window "
        "(in the trial SSE = 300 deg - RMS to 0.01 deg, i.e. |mean e|; not Table 3's peak |e|). Ours: mean ± "
        "std over seeds of the per-seed value.",
    ]
    for summary in results.summaries.values():
        sc = summary.scenario
        paper_stated = ", ".join(f"{m} {v:g} %" for m, v in PAPER_STATED_REDUCTIONS[sc.key].items())
        parts += [
            "",
            f"### {sc.title} ({sc.table})",
            "",
            format_metrics_table(summary),
            "",
            f"Reductions from {sc.earlier} to {sc.later} (the paper states {paper_stated}):",
            "",
            format_reductions_table(summary),
            "",
            format_switch(summary),
        ]
    parts += ["", _why_different(results)]
    if figure_paths:
        parts += ["", "### Figures", ""]
        for path in figure_paths:
            shown = Path(path)
            if relative_to is not None:
                try:
                    shown = shown.resolve().relative_to(Path(relative_to).resolve())
                except ValueError:
                    pass
            parts += [f"![{FIGURE_CAPTIONS.get(shown.stem, shown.stem)}]({shown.as_posix()})", ""]
    return "\n".join(parts).rstrip() + "\n"


def format_summary(results: SeaTrialResults) -> str:
    """The headline numbers, for the terminal."""
    lines = []
    for summary in results.summaries.values():
        sc = summary.scenario
        cells = []
        for law, spread in ((sc.earlier, summary.earlier), (sc.later, summary.later)):
            cells.append(f"{law} RMSE {spread('RMSE').mean:.3f} SSE {spread('SSE').mean:.3f}")
        reductions = ", ".join(
            f"{m} {summary.reduction_of_means(m):.1f} % (paper {paper_reduction(sc, m)[0]:.1f} %)"
            for m in REDUCED_METRICS
        )
        lines.append(
            f"{sc.key} ({summary.seeds} seeds, switch at {summary.switch_times().mean:.2f} s): "
            f"{'; '.join(cells)} deg; reductions {reductions}"
        )
    return "\n".join(lines)


# ---------------------------------------------------------------- figures

#: Caption of each figure (by file stem).
FIGURE_CAPTIONS: dict[str, str] = {
    "fig10_sea_trial_overview": "Fig. 10 (in spirit): the whole run of one seed, heading and rudder, both scenarios",
    "fig11_sea_trial_ss3": "Fig. 11 (in spirit): scenario 1, PID then ADRC under sea state 3",
    "fig12_sea_trial_ss4": "Fig. 12 (in spirit): scenario 2, ADRC then FOADRC under sea state 4",
}
#: File stem of each scenario's window figure.
WINDOW_FIGURES: dict[str, str] = {"ss3": "fig11_sea_trial_ss3", "ss4": "fig12_sea_trial_ss4"}


def _segments(scenario: Scenario) -> tuple[tuple[str, float, float], ...]:
    """``(law, start, end)`` of the two laws' spans (s) in the window figure."""
    return ((scenario.earlier, EARLIER_WINDOW[0], SWITCH_TIME), (scenario.later, SWITCH_TIME, STOP_TIME))


def _figures():
    """:mod:`auvsim.figures` (matplotlib, Agg backend), imported on first use so
    that the co-simulation workers, which import this module, do not load matplotlib."""
    from . import figures

    return figures


def _plot_windows(ax, scenario: Scenario, runs: Sequence[TrialRecord], example_seed: int) -> None:
    """Seed-mean heading with a min-max band, one seed, the reference, the switch."""
    figures = _figures()
    t = runs[0].time
    shown = t >= EARLIER_WINDOW[0]
    psi = np.vstack([heading_around(r.heading_deg[shown]) for r in runs])
    ts = t[shown]
    example = next((r for r in runs if r.seed == example_seed), runs[0])
    for law, start, end in _segments(scenario):
        m = (ts >= start) & (ts <= end)
        color = figures.COLORS[law]
        ax.fill_between(
            ts[m],
            psi[:, m].min(axis=0),
            psi[:, m].max(axis=0),
            color=color,
            alpha=0.18,
            lw=0,
            label=f"{law}: min-max over {len(runs)} seeds",
        )
        ax.plot(ts[m], psi[:, m].mean(axis=0), color=color, lw=1.6, label=f"{law}: seed mean")
        ax.plot(
            ts[m],
            heading_around(example.heading_deg[shown])[m],
            color=color,
            lw=0.7,
            ls=":",
            label=f"{law}: seed {example.seed}",
        )
    for law, (start, end) in ((scenario.earlier, EARLIER_WINDOW), (scenario.later, LATER_WINDOW)):
        ax.axvspan(start, end, color="0.5", alpha=0.06, lw=0)
        figures.label_span(ax, start, end, f"{law} window", figures.COLORS[law])
    ax.axhline(REFERENCE_DEG, color="k", ls="--", lw=1.0, label=f"reference {REFERENCE_DEG:g} deg")
    ax.axvline(SWITCH_TIME, color="0.3", lw=1.0, ls="-.", label=f"switch ({scenario.earlier} → {scenario.later})")


def plot_window_figure(summary: ScenarioSummary, runs: Sequence[TrialRecord], path: Path) -> Path:
    """Figs. 11-12 in spirit: the heading (deg) over the two windows of one scenario."""
    figures = _figures()
    plt = figures.plt
    sc = summary.scenario
    fig, ax = plt.subplots(figsize=(9, 4.8), constrained_layout=True)
    _plot_windows(ax, sc, runs, example_seed=runs[0].seed)
    ax.set_xlim(EARLIER_WINDOW[0], STOP_TIME)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("heading [deg]")
    ax.set_title(f"{sc.title} ({sc.table} in spirit)")
    ax.grid(True, alpha=0.4)
    ax.legend(loc="lower right", fontsize=7, ncol=3, framealpha=0.9)
    return figures._save(fig, path)


def plot_overview(results: SeaTrialResults, path: Path, seed: int | None = None) -> Path:
    """Fig. 10 in spirit: heading and rudder (deg) over the whole run of one
    seed, one column per scenario, windows shaded and the switch marked."""
    figures = _figures()
    plt = figures.plt
    keys = list(results.summaries)
    fig, axes = plt.subplots(
        2, len(keys), figsize=(5.5 * len(keys), 5.5), sharex=True, squeeze=False, constrained_layout=True
    )
    for col, key in enumerate(keys):
        sc = results.summaries[key].scenario
        runs = results.records[key]
        run = next((r for r in runs if r.seed == seed), runs[0])
        ax_h, ax_r = axes[0, col], axes[1, col]
        heading = run.heading_deg + 360.0  # 360 deg at the start is 0 deg: the turn reads 360 -> 300
        for law, start, end in ((sc.earlier, 0.0, SWITCH_TIME), (sc.later, SWITCH_TIME, STOP_TIME)):
            m = (run.time >= start) & (run.time <= end)
            ax_h.plot(run.time[m], heading[m], color=figures.COLORS[law], lw=1.2, label=f"heading, {law}")
            ax_r.plot(run.time[m], run.rudder_deg[m], color=figures.COLORS[law], lw=0.8, label=f"rudder, {law}")
        ax_h.axhline(REFERENCE_DEG, color="k", ls="--", lw=1.0, label=f"reference {REFERENCE_DEG:g} deg")
        for ax in (ax_h, ax_r):
            for start, end in (EARLIER_WINDOW, LATER_WINDOW):
                ax.axvspan(start, end, color="0.5", alpha=0.08, lw=0)
            ax.axvline(SWITCH_TIME, color="0.3", lw=1.0, ls="-.")
            ax.grid(True, alpha=0.4)
        ax_h.set_title(f"{sc.key.upper()}: {sc.earlier} → {sc.later}, seed {run.seed}")
        ax_h.set_ylabel("heading [deg] (360 = 0)")
        ax_r.set_ylabel("rudder command [deg]")
        ax_r.set_xlabel("time [s]")
        ax_h.legend(loc="upper right", fontsize=8)
    return figures._save(fig, path)


def plot_sea_trials(results: SeaTrialResults, out_dir: Path) -> list[Path]:
    """Write the PNG figures into ``out_dir`` and return their paths: the
    overview (Fig. 10 in spirit) and one window figure per scenario (Figs. 11-12)."""
    out_dir = Path(out_dir)
    paths = [plot_overview(results, out_dir / "fig10_sea_trial_overview.png")]
    for key, summary in results.summaries.items():
        paths.append(plot_window_figure(summary, results.records[key], out_dir / f"{WINDOW_FIGURES[key]}.png"))
    return paths


__all__ = [
    "EARLIER_WINDOW",
    "LATER_WINDOW",
    "PAPER_METRICS",
    "PAPER_STATED_REDUCTIONS",
    "SCENARIOS",
    "STOP_TIME",
    "SWITCH_TIME",
    "RunAnalysis",
    "Scenario",
    "ScenarioSummary",
    "SeaTrialError",
    "SeaTrialResults",
    "TrialRecord",
    "WindowMetrics",
    "analyse",
    "analyse_run",
    "experiment",
    "format_summary",
    "heading_around",
    "paper_reduction",
    "plot_sea_trials",
    "record",
    "reduction_percent",
    "report_section",
    "run_sea_trials",
    "scenario_by_key",
    "window_metrics",
]
