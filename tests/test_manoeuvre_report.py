"""Unit tests of auvsim.manoeuvre_report on synthetic manoeuvre runs (no FMU, fast)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from auvsim import manoeuvres as mv
from auvsim.strategies import CODES as STRATEGY_CODES
from auvsim.manoeuvre_report import fmt_deg, format_manoeuvre_section, plot_manoeuvres

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: PID at codes 0-2, ADRC at 3 and 5-9, FOADRC at 4 (strategy codes 1-3).
SCHEDULE: dict[int, int] = {0: 1, 1: 1, 2: 1, 3: 2, 4: 3, 5: 2, 6: 2, 7: 2, 8: 2, 9: 2}
STEP = mv.MANOEUVRES["step8"]
CODE = 3
SEEDS = (1, 2)

#: (told window, unknown window) as (peak, mean, rmse) per strategy key.
FIGURES: dict[tuple[str, bool], tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    ("PID", True): ((1.5, 0.02, 0.67), (1.6, 0.03, 0.8)),
    ("ADRC", True): ((0.58, 0.01, 0.26), (0.6, 0.01, 0.3)),
    ("FOADRC", True): ((0.37, 0.005, 0.15), (0.36, 0.004, 0.17)),
    ("fusion", True): ((0.58, 0.013, 0.26), (0.6, 0.01, 0.3)),
    # Twice ADRC's peak over the unknown window: fails the peak criterion.
    ("fusion", False): ((1.5, 0.02, 0.67), (1.2, 0.011, 0.55)),
}


def _trace(manoeuvre: mv.Manoeuvre, strategy: str, told: bool, seed: int) -> dict[str, np.ndarray]:
    """A tiny first-order step response with a small seed-dependent wiggle."""
    time = np.arange(0.0, manoeuvre.stop_time + 1e-9, 5.0)
    target = manoeuvre.changes[-1][1]
    tau = {"PID": 6.0, "ADRC": 12.0, "FOADRC": 8.0, "fusion": 12.0 if told else 6.0}[strategy]
    heading = target * (1.0 - np.exp(-time / tau)) + 0.05 * seed * np.sin(time)
    # The fusion runs ADRC (scheduled at code 3); with the code unknown it starts on PID.
    active = np.full(len(time), STRATEGY_CODES["ADRC" if strategy == "fusion" else strategy], dtype=np.int32)
    if strategy == "fusion" and not told:
        active[time < 62.0] = STRATEGY_CODES["PID"]
    return {
        "trace_time": time,
        "trace_heading_deg": manoeuvre.initial_heading_deg + heading,
        "trace_reference_deg": np.full(len(time), target),
        "trace_active": active,
    }


def _run(strategy: str, told: bool, seed: int, manoeuvre: mv.Manoeuvre = STEP, code: int = CODE) -> mv.ManoeuvreRun:
    told_fig, unknown_fig = FIGURES[(strategy, told)]
    switches = (mv.Switch(62.0, 2, 0.1, 0.2),) if strategy == "fusion" and not told else ()
    return mv.ManoeuvreRun(
        case=mv.MatrixCase(manoeuvre, code, strategy, told),
        seed=seed,
        told_window=mv.WindowFigures(*told_fig),
        unknown_window=mv.WindowFigures(*unknown_fig),
        switches=switches,
        final_strategy=2,
        **_trace(manoeuvre, strategy, told, seed),
    )


def _runs(manoeuvre: mv.Manoeuvre = STEP, code: int = CODE) -> list[mv.ManoeuvreRun]:
    return [_run(s, told, seed, manoeuvre, code) for (s, told) in FIGURES for seed in SEEDS]


def _table_rows(section: str, title: str) -> list[list[str]]:
    """The body rows of the table under ``### title`` as lists of cells."""
    block = section.split(f"### {title}\n", 1)[1].split("\n### ", 1)[0]
    rows = [line for line in block.splitlines() if line.startswith("| ")][1:]
    return [[c.strip() for c in row.strip("|").split(" | ")] for row in rows]


# ------------------------------------------------------------------ numbers


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (0.58, "0.58"),
        (0.013, "0.013"),
        (0.00997, "0.010"),
        (1.54, "1.5"),
        (12.3, "12"),
        (0.0, "0"),
        (float("nan"), "-"),
    ],
)
def test_fmt_deg(value: float, text: str) -> None:
    assert fmt_deg(value) == text


# ------------------------------------------------------------------ section


def test_section_has_the_manoeuvre_table_with_the_numbers() -> None:
    section = format_manoeuvre_section(_runs(), SCHEDULE)
    assert section.startswith("## Manoeuvres\n")
    assert f"{len(SEEDS)} seeds per case" in section
    assert f"{mv.PEAK_RATIO:g} x" in section and f"{mv.MIN_DWELL:g} s" in section
    assert f"{mv.SWITCH_GRACE:g} s after the last reference change" in section
    told, unknown = STEP.steady_start, STEP.steady_start_unknown
    assert (
        f"{told:g}-{told + mv.STEADY_LENGTH:g} s told, {unknown:g}-{unknown + mv.STEADY_LENGTH:g} s unknown" in section
    )
    rows = _table_rows(section, STEP.title)
    assert len(rows) == 2
    told, unknown = rows
    assert told == [
        "3",
        "told",
        "ADRC",
        "0.58",
        "0.013",
        "0.26",
        "0",
        "1.5 / 0.67",
        "0.58 / 0.26",
        "0.37 / 0.15",
        "1.00",
        "ok",
    ]
    # The unknown row: the fusion's unknown window, the fixed laws over the same window.
    assert unknown[:7] == ["3", "unknown", "ADRC", "1.2", "0.011", "0.55", "1"]
    assert unknown[7:10] == ["1.6 / 0.80", "0.60 / 0.30", "0.36 / 0.17"]
    assert unknown[10] == "2.00"
    assert unknown[11] == "peak 2.00 x ADRC"


def test_section_lists_the_failing_case() -> None:
    section = format_manoeuvre_section(_runs(), SCHEDULE)
    assert "1 of 2 fusion cases meet every criterion." in section
    assert f"- {STEP.title}, code 3, unknown: peak 2.00 x ADRC" in section


def test_switch_counts_are_a_range_over_the_seeds() -> None:
    runs = _runs()
    runs = [
        r
        if not (r.case.strategy == "fusion" and not r.case.told and r.seed == 2)
        else dataclasses.replace(r, switches=())
        for r in runs
    ]
    assert _table_rows(format_manoeuvre_section(runs, SCHEDULE), STEP.title)[1][6] == "0-1"


def test_sea_change_table_follows_the_fixed_sea_tables() -> None:
    change = mv.sea_change_manoeuvre(4)
    section = format_manoeuvre_section(_runs() + _runs(change, 1), SCHEDULE)
    assert section.index(f"### {STEP.title}") < section.index(f"### {change.title}")
    rows = _table_rows(section, change.title)
    assert [r[:3] for r in rows] == [["1 -> 4", "told", "FOADRC"], ["1 -> 4", "unknown", "FOADRC"]]


def test_fusion_without_fixed_runs_has_no_verdict() -> None:
    runs = [r for r in _runs() if r.case.strategy == "fusion"]
    rows = _table_rows(format_manoeuvre_section(runs, SCHEDULE), STEP.title)
    assert rows[0][7:] == ["-", "-", "-", "-", "-"]
    assert "0 of 0 fusion cases" in format_manoeuvre_section(runs, SCHEDULE)


# ------------------------------------------------------------------ figures


def test_plot_manoeuvres_writes_one_png_per_family(tmp_path: Path) -> None:
    north = mv.MANOEUVRES["north"]
    change = mv.sea_change_manoeuvre(4)
    runs = _runs() + _runs(north, 3) + _runs(change, 1)
    paths = plot_manoeuvres(runs, tmp_path)
    assert [p.name for p in paths] == [
        "manoeuvres_steps.png",
        "manoeuvres_turn_through_north.png",
        "manoeuvres_sea_state_change_in_a_turn.png",
    ]
    for p in paths:
        assert p.parent == tmp_path
        assert p.read_bytes()[:8] == PNG_SIGNATURE


def test_plot_falls_back_to_the_nearest_code(tmp_path: Path) -> None:
    paths = plot_manoeuvres(_runs(code=1), tmp_path)
    assert [p.name for p in paths] == ["manoeuvres_steps.png"]
    assert paths[0].stat().st_size > 0
