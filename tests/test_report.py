"""Unit tests of auvsim.report and auvsim.figures on synthetic tables and runs (no FMU, fast)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from auvsim import paper
from auvsim.analysis import FusedRow, PaperTables, Spread, SteadyCell
from auvsim.campaign import Case, RunRecord
from auvsim.figures import all_figures, fig7_wave_heights, fig8_step_responses, fig9_fusion
from auvsim.report import (
    fmt_deg,
    fmt_ratio,
    format_calibration,
    format_differences,
    format_figures,
    format_fused,
    format_fused_against_fixed,
    format_run_info,
    format_steady_statistics,
    format_table3,
    format_table4,
    format_table5,
    write_report,
)

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


# ------------------------------------------------------------ synthetic data


def _spread(mean: float, std: float = 0.0, n: int = 3) -> Spread:
    return Spread(mean, std, mean - std, mean + std, n)


def _tables() -> PaperTables:
    """Ours = 2x the paper for PID, 0.5x for ADRC, 1x for FOADRC (steady error)."""
    factor = {"PID": 2.0, "ADRC": 0.5, "FOADRC": 1.0}
    t = PaperTables(seeds=3)
    for st in paper.STRATEGIES:
        for sc in paper.STEP_CASES:
            published = paper.STEADY_STATE_ERROR[(st, sc)]
            ours = factor[st] * published if published > 0 else 0.001
            t.table3[(st, sc)] = SteadyCell(
                peak=_spread(ours, 0.1 * ours),
                mean_abs=_spread(0.4 * ours),
                abs_mean=_spread(0.05 * ours),
                rms=_spread(0.5 * ours),
                paper=published,
            )
            t.table5[(st, sc)] = 1.5 if sc != "no_disturbance" else 0.25
        t.table4[st] = 12.0 if st == "PID" else 9.0
    for st, e in (("PID", 1.0), ("ADRC", 0.5), ("FOADRC", 0.3)):
        t.fused[st] = FusedRow(segment_peak=(_spread(0.1 * e), _spread(e), _spread(2 * e)), rmse=_spread(e / 3))
    t.fused["fusion"] = FusedRow(
        segment_peak=(_spread(0.1), _spread(0.5), _spread(0.6)),
        rmse=_spread(0.2),
        switch_counts=(2, 2, 2),
        switch_times=((12.01, 24.01),) * 3,
        strategy_sequences=((1, 2, 3),) * 3,
        min_dwell=12.0,
        largest_jump_ratio=0.42,
    )
    return t


def _record(scenario: str, strategy: str, seed: int) -> RunRecord:
    rng = np.random.default_rng(seed)
    fused = scenario == "fused"
    t = np.arange(0.0, 36.0 if fused else 60.0, 0.1)
    if fused:
        code = np.where(t < 12, 1, np.where(t < 24, 3, 4))
        heading = 8.0 + 0.1 * code * np.sin(0.8 * t + seed)
        reference = np.full_like(t, 8.0)
    else:
        code = np.full(t.shape, {"no_disturbance": 0, "ss1": 1, "ss3": 3, "ss4": 4}[scenario])
        tau = {"PID": 3.0, "ADRC": 2.5, "FOADRC": 1.5}[strategy]
        heading = 8.0 * (1 - np.exp(-t / tau)) + 0.1 * code * np.sin(0.8 * t + seed)
        reference = np.where(t > 0, 8.0, 0.0)
    hs = np.choose(code, [0.0, 0.1, 0.5, 1.0, 2.0])
    active = (
        np.where(t < 12, 1, np.where(t < 24, 2, 3))
        if strategy == "fusion"
        else np.full(t.shape, {"PID": 1, "ADRC": 2, "FOADRC": 3}[strategy])
    )
    return RunRecord(
        case=Case(scenario, strategy),
        seed=seed,
        time=t,
        heading_deg=heading,
        reference_deg=reference,
        rudder_deg=rng.normal(0.0, 1.0, t.shape),
        active_strategy=active.astype(np.int32),
        sea_state=code.astype(np.int32),
        wave_yaw_moment=np.zeros_like(t),
        significant_wave_height=hs,
        wave_elevation=hs / 2 * np.sin(0.8 * t + seed),
    )


@pytest.fixture(scope="module")
def records() -> list[RunRecord]:
    cases = [(sc, st) for sc in paper.STEP_CASES for st in paper.STRATEGIES]
    cases += [("fused", st) for st in (*paper.STRATEGIES, "fusion")]
    return [_record(sc, st, seed) for sc, st in cases for seed in (1, 2)]


def _row(markdown: str, first_cell: str, second_cell: str | None = None) -> list[str]:
    """Cells of the table row starting with `first_cell` (and `second_cell`)."""
    for line in markdown.splitlines():
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
        if cells and cells[0] == first_cell and (second_cell is None or cells[1] == second_cell):
            return cells
    raise AssertionError(f"no row {first_cell!r} {second_cell or ''} in:\n{markdown}")


# ------------------------------------------------------------ number formats


def test_number_formats() -> None:
    assert fmt_deg(0.28) == "0.280"
    assert fmt_deg(4.4567) == "4.46"
    assert fmt_deg(123.4) == "123"
    assert fmt_deg(0.0) == "0"
    assert fmt_deg(math.nan) == "n/a"
    assert fmt_ratio(0.56, 0.28) == "2.00"
    assert fmt_ratio(0.1, 0.0) == "—"
    assert fmt_ratio(0.1, None) == "—"


# ------------------------------------------------------------ tables


def test_table3_cells_and_ratios() -> None:
    md = format_table3(_tables())
    header = _row(md, "Strategy")
    assert header[1] == "No disturbance: ours" and header[4] == "SS1: ours" and len(header) == 13
    pid = _row(md, "PID")
    # SS1: ours 0.56 ± 0.056, paper 0.28, ratio 2.00
    assert pid[4:7] == ["0.560 ± 0.0560", "0.28", "2.00"]
    # SS4: 8.92 ± 0.892 | 4.46 | 2.00
    assert pid[10:13] == ["8.92 ± 0.892", "4.46", "2.00"]
    # no disturbance: paper 0, no ratio
    assert pid[2:4] == ["0", "—"]
    adrc = _row(md, "ADRC")
    assert adrc[7:10] == ["0.455 ± 0.0455", "0.91", "0.50"]
    foadrc = _row(md, "FOADRC")
    assert foadrc[4:7] == ["0.0980 ± 0.00980", "0.098", "1.00"]
    assert "over 3 seeds" in md


def test_steady_statistics_table() -> None:
    md = format_steady_statistics(_tables())
    assert _row(md, "PID", r"mean \|e\|")[3] == "0.224 ± 0"  # SS1: 0.4 * 0.56
    assert _row(md, "PID", r"\|mean e\|")[3] == "0.0280 ± 0"  # 0.05 * 0.56
    assert _row(md, "PID", "RMS e")[5] == "4.46 ± 0"  # SS4: 0.5 * 8.92
    assert _row(md, "PID", r"peak \|e\| min-max over seeds")[3] == "0.504-0.616"


def test_table4_and_table5() -> None:
    md4 = format_table4(_tables())
    assert _row(md4, "PID")[1:] == ["12.00", "10.00", "1.20"]
    assert _row(md4, "FOADRC")[1:] == ["9.00", "6.00", "1.50"]
    md5 = format_table5(_tables())
    pid = _row(md5, "PID")
    assert pid[1:4] == ["0.25", "0.00", "—"]  # paper's step column: 0, no ratio
    assert pid[4:7] == ["1.50", "0.00", "—"]  # paper 0: no ratio
    assert pid[7:10] == ["1.50", "1.25", "1.20"]
    assert _row(md5, "FOADRC")[10:13] == ["1.50", "0.63", "2.38"]


def test_fused_table_and_switching() -> None:
    md = format_fused(_tables())
    assert _row(md, "PID")[1:] == ["0.100 ± 0", "1.00 ± 0", "2.00 ± 0", "0.333 ± 0"]
    assert _row(md, "fusion")[1:] == ["0.100 ± 0", "0.500 ± 0", "0.600 ± 0", "0.200 ± 0"]
    assert _row(md, "switches per run")[1] == "2 in 3/3 runs"
    assert _row(md, "switch times")[1] == "#1: 12.01 s; #2: 24.01 s"
    assert _row(md, "active strategies")[1] == "PID -> ADRC -> FOADRC in 3/3 runs"
    assert _row(md, "minimum dwell (all runs)")[1] == "12.00 s"
    assert _row(md, "largest rudder jump at a switch / largest step-to-step change within 1 s")[1] == "0.42"


def test_fused_against_the_scheduled_and_the_best_fixed_strategy() -> None:
    tables = _tables()
    # fixed segment errors: PID 0.1/1/2, ADRC 0.05/0.5/1, FOADRC 0.03/0.3/0.6; fusion 0.1/0.5/0.6
    tables.fusion_variants["costs_only"] = FusedRow(
        segment_peak=(_spread(0.036), _spread(0.33), _spread(0.6)),
        rmse=_spread(0.1),
        switch_counts=(1, 1, 1),
    )
    md = format_fused_against_fixed(tables)
    assert _row(md, "SS1 (4-12 s)")[1:] == ["PID 0.100", "FOADRC 0.0300", "0.100", "1.00", "3.33"]
    assert _row(md, "SS3 (16-24 s)")[1:] == ["ADRC 0.500", "FOADRC 0.300", "0.500", "1.00", "1.67"]
    assert _row(md, "SS4 (28-36 s)")[1:] == ["FOADRC 0.600", "FOADRC 0.600", "0.600", "1.00", "1.00"]
    assert _row(md, "defaults (the schedule decides)")[1:] == ["2 in 3/3 runs", "3.33 / 1.67 / 1.00", "0.200"]
    assert _row(md, "`costs_only`: schedule_bias 0")[1:] == ["1 in 3/3 runs", "1.20 / 1.10 / 1.00", "0.100"]
    assert "every segment: costs_only." in md
    assert "2.86 at SS1" in md and "2.84 at SS3" in md


def test_differences_from_the_paper() -> None:
    md = format_differences(_tables())
    # _tables: ours = 2x the paper for PID, 0.5x for ADRC, 1x for FOADRC
    assert _row(md, 'ADRC / FOADRC at SS4 (paper: "three times")')[1:] == ["1.44", "2.89"]
    assert _row(md, 'ADRC / PID at SS3 (paper: "less than half")')[1:] == ["0.10", "0.41"]
    assert "PID 0.00100 deg, ADRC 0.00100 deg, FOADRC 0.00100 deg" in md
    assert "At SS1 ours are 2.00 / 0.50 / 1.00 x the paper's (PID / ADRC / FOADRC; 0.560 / 0.0550 / 0.0980 deg)" in md


def test_run_info_calibration_and_figures(tmp_path: Path) -> None:
    info = format_run_info({"command": "python x.py", "FMU GUIDs": "plant {a}\ncontroller {b}"}, seeds=3)
    assert "- **command**: python x.py" in info and "  plant {a}" in info and "seeds per case**: 3" in info
    cal = format_calibration({"wave_gain": (0.5, "matches | Table 3"), "tau": (2, "servo")})
    assert _row(cal, "`wave_gain`")[1:] == ["0.5", r"matches \| Table 3"]
    assert _row(cal, "`tau`")[1:] == ["2", "servo"]
    figs = format_figures([tmp_path / "figs" / "fig9_fusion.png"], tmp_path / "report.md")
    assert "](figs/fig9_fusion.png)" in figs and "Fig. 9" in figs


def test_write_report(tmp_path: Path) -> None:
    fig = tmp_path / "figures" / "fig8_step_responses.png"
    out = write_report(
        _tables(), [fig], tmp_path / "results" / "report.md", {"k": (1.25, "because")}, {"wall time": "3 s"}
    )
    assert out == tmp_path / "results" / "report.md"
    text = out.read_text(encoding="utf-8")
    assert text.startswith("# ")
    for heading in (
        "## Table 3",
        "## Other steady-state statistics",
        "## Table 4",
        "## Table 5",
        "## Fig. 9",
        "## Figures",
        "## Calibration",
        "## How to read",
    ):
        assert heading in text
    assert "](../figures/fig8_step_responses.png)" in text
    assert "| `k` | 1.25 | because |" in text
    assert "- **wall time**: 3 s" in text
    assert "| 0.560 ± 0.0560 | 0.28 | 2.00 |" in text
    assert "peak |e|" in text and "30-60 s" in text


# ------------------------------------------------------------ figures


def _assert_png(path: Path) -> None:
    assert path.is_file() and path.stat().st_size > 1000
    assert path.read_bytes()[:8] == PNG_SIGNATURE


def test_figures_write_pngs(records: list[RunRecord], tmp_path: Path) -> None:
    paths = all_figures(records, tmp_path / "all")
    assert [p.name for p in paths] == [
        "fig7_wave_height.png",
        "fig8_step_responses.png",
        "fig8a_no_disturbance.png",
        "fig8b_ss1.png",
        "fig8c_ss3.png",
        "fig8d_ss4.png",
        "fig9_fusion.png",
    ]
    for p in paths:
        assert p.parent == tmp_path / "all"
        _assert_png(p)


def test_figures_with_partial_records(records: list[RunRecord], tmp_path: Path) -> None:
    """Missing cases leave empty panels with a note instead of failing."""
    step_only = [r for r in records if r.case.scenario != "fused"]
    _assert_png(fig9_fusion(step_only, tmp_path))
    _assert_png(fig7_wave_heights(step_only, tmp_path))
    fused_only = [r for r in records if r.case.scenario == "fused"]
    _assert_png(fig8_step_responses(fused_only, tmp_path, seed=2)[0])
