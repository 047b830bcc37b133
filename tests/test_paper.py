"""The paper's Section 4.1 results, asserted on fresh co-simulations of the
built FMUs over 100 seeds (peak errors vary about 20 % from
seed to seed, so at least 20 seeds for steady-state errors and 40 for
overshoot under waves). The same seeds as ./reproduce.sh's report; the wave
gain was calibrated on other seeds (1001-1200, scripts/calibrate_wave_gain.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

from auvsim import paper
from auvsim.analysis import PaperTables, analyse, best_fixed_strategies, segment_ratios
from auvsim.campaign import fused_cases, run_paper_cases, step_cases
from auvsim.paper import FUSED_SCHEDULED_STRATEGIES
from auvsim.strategies import CODES as STRATEGY_CODES

SEEDS = range(1, 101)
STRATEGIES = ("PID", "ADRC", "FOADRC")


@pytest.fixture(scope="module")
def tables(fmu_pair: tuple[Path, Path]) -> PaperTables:
    records = run_paper_cases(step_cases() + fused_cases(), SEEDS, *fmu_pair, progress=False)
    return analyse(records)


def sse(tables: PaperTables, strategy: str, scenario: str) -> float:
    return tables.table3[(strategy, scenario)].peak.mean


@pytest.mark.parametrize("scenario", ["ss1", "ss3", "ss4"])
def test_table3_steady_error_is_ordered_foadrc_adrc_pid(tables: PaperTables, scenario: str) -> None:
    values = [sse(tables, s, scenario) for s in ("FOADRC", "ADRC", "PID")]
    assert values == sorted(values), values


@pytest.mark.parametrize("strategy", STRATEGIES)
@pytest.mark.parametrize("scenario", ["ss3", "ss4"])
def test_table3_rough_sea_cells_are_within_40_percent_of_the_paper(
    tables: PaperTables, strategy: str, scenario: str
) -> None:
    ours, theirs = sse(tables, strategy, scenario), paper.STEADY_STATE_ERROR[(strategy, scenario)]
    assert 0.6 <= ours / theirs <= 1.4, f"{strategy} {scenario}: {ours:.3f} vs paper {theirs}"


@pytest.mark.parametrize("strategy", STRATEGIES)
def test_table3_calm_and_disturbance_free_cells(tables: PaperTables, strategy: str) -> None:
    assert sse(tables, strategy, "ss1") < 0.5
    assert sse(tables, strategy, "no_disturbance") < 0.01


def test_table4_response_times(tables: PaperTables) -> None:
    t = tables.table4
    assert 7.5 <= t["PID"] <= 12.5 and 7.5 <= t["ADRC"] <= 12.5, t
    assert 4.5 <= t["FOADRC"] <= 7.5, t
    assert t["FOADRC"] < min(t["PID"], t["ADRC"])


def test_table5_overshoot(tables: PaperTables) -> None:
    for (strategy, scenario), value in tables.table5.items():
        assert value <= 3.0, f"{strategy} {scenario}: {value:.2f} %"
        if strategy in ("PID", "ADRC") and scenario in ("no_disturbance", "ss1"):
            assert value <= 0.5, f"{strategy} {scenario}: {value:.2f} %"


def test_fig9_fusion_switches_twice_after_the_code_changes(tables: PaperTables) -> None:
    fusion = tables.fused["fusion"]
    assert set(fusion.switch_counts) == {2}
    expected = tuple(STRATEGY_CODES[s] for s in ("PID", "ADRC", "FOADRC"))
    assert set(fusion.strategy_sequences) == {expected}, "starts on PID, then ADRC, then FOADRC"
    for first, second in fusion.switch_times:
        assert 12.0 < first <= 16.0 and 24.0 < second <= 28.0, (first, second)
    assert fusion.largest_jump_ratio <= 1.0


def test_fig9_fusion_rmse_is_below_pid_and_adrc(tables: PaperTables) -> None:
    rmse = {s: row.rmse.mean for s, row in tables.fused.items()}
    assert rmse["fusion"] < rmse["PID"] and rmse["fusion"] < rmse["ADRC"], rmse


def test_fig9_each_segment_is_within_25_percent_of_the_scheduled_strategy(tables: PaperTables) -> None:
    """Fusion against the strategy the schedule (and the paper) assigns to each
    sea state: PID at SS1, ADRC at SS3, FOADRC at SS4."""
    ratios = segment_ratios(tables.fused["fusion"], tables, FUSED_SCHEDULED_STRATEGIES)
    assert max(ratios) <= 1.25, ratios


@pytest.mark.xfail(
    strict=True,
    reason=(
        "Each segment within 1.25x of the BEST fixed strategy cannot hold: FOADRC is the best fixed strategy "
        "in every segment (as in the paper's Table 3), and the paper's schedule puts PID at "
        "SS1 and ADRC at SS3: the two demands contradict each other (results/report.md, Fig. 9 against "
        "the fixed strategies)."
    ),
)
def test_fig9_each_segment_is_within_25_percent_of_the_best_fixed_strategy(tables: PaperTables) -> None:
    assert max(segment_ratios(tables.fused["fusion"], tables, best_fixed_strategies(tables))) <= 1.25
