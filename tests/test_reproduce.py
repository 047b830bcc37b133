"""The first README command's Python step (``scripts/reproduce_paper.py``),
end to end on the built FMUs with 2 seeds: every output it promises is
written (report, per-run metrics, per-run signals, figures)."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from auvsim.campaign import fused_cases, step_cases, switching_variant_cases
from auvsim.export import RUN_COLUMNS
from auvsim.cli import reproduce_paper

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def test_reproduce_writes_the_report_metrics_runs_and_figures(
    fmu_pair: tuple[Path, Path], tmp_path: Path, capsys
) -> None:
    seeds = 2
    assert (
        reproduce_paper.main(
            [
                "--seeds",
                str(seeds),
                "--out",
                str(tmp_path),
                "--workers",
                "2",
                "--manoeuvre-seeds",
                "1",
                "--trial-seeds",
                "1",
            ]
        )
        == 0
    )
    cases = step_cases() + fused_cases() + switching_variant_cases()

    report = (tmp_path / "report.md").read_text(encoding="utf-8")
    for heading in (
        "## Table 3",
        "## Table 4",
        "## Table 5",
        "## Fig. 9",
        "### Fig. 9: fusion against the fixed",
        "## Where this reproduction differs",
        "## Figures",
        "## Manoeuvres",
        "### 170 deg step",
        "## Sea trials in simulation",
        "## Calibration",
    ):
        assert heading in report, heading
    assert f"- **runs**: {len(cases) * seeds}" in report

    with (tmp_path / "metrics.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(cases) * seeds
    assert {(r["scenario"], r["strategy"], r["variant"]) for r in rows} == {
        (c.scenario, c.strategy, c.variant) for c in cases
    }

    runs = sorted((tmp_path / "runs").glob("*.csv"))
    assert len(runs) == len(cases) * seeds
    with runs[0].open() as handle:
        assert next(csv.reader(handle)) == list(RUN_COLUMNS)

    figures = sorted((tmp_path / "figures").glob("*.png"))
    assert [f.stem for f in figures] == sorted(
        [
            "fig7_wave_height",
            "fig8_step_responses",
            "fig8a_no_disturbance",
            "fig8b_ss1",
            "fig8c_ss3",
            "fig8d_ss4",
            "fig9_fusion",
            "fig10_sea_trial_overview",
            "fig11_sea_trial_ss3",
            "fig12_sea_trial_ss4",
            "manoeuvres_steps",
            "manoeuvres_turn_through_north",
            "manoeuvres_zig_zag",
            "manoeuvres_sea_state_change_in_a_turn",
        ]
    )
    for figure in figures:
        assert figure.read_bytes()[:8] == PNG_SIGNATURE and figure.stat().st_size > 10_000, figure
        assert f"]({figure.relative_to(tmp_path).as_posix()})" in report
    assert "Steady-state error" in capsys.readouterr().out


def test_a_refused_parameter_in_a_campaign_worker_comes_back_named(fmu_pair: tuple[Path, Path]) -> None:
    """A worker's error reaches the caller as a CoSimulationError naming the
    parameters, not as a broken process pool."""
    from auvsim.campaign import Case, run_paper_cases
    from auvsim.cosim import CoSimulationError

    with pytest.raises(CoSimulationError, match=r"setting the AuvHeadingPlant parameters .*'wave_gain': -1\.0"):
        run_paper_cases(
            [Case("ss3", "PID")], [1], *fmu_pair, workers=1, progress=False, calibration={"wave_gain": -1.0}
        )
