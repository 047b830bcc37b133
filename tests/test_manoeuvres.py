"""The manoeuvre matrix on the built FMUs: every manoeuvre at sea-state codes
0-5 for PID, ADRC, FOADRC and the fusion (code told and unknown), judged by
the criteria of :mod:`auvsim.manoeuvres`.

The suite runs 3 seeds per case (570 co-simulations, about 25 s on 2 cores);
the report runs 10. With 3 seeds the seed-mean peak scatters by about 10 %
(the ratio criterion has 20 % of margin when the fusion runs the scheduled
law, as with the code told it does throughout), and the offset criterion is per seed
either way. Every case meets every criterion on these seeds; a case that
cannot would go into KNOWN_FAILURES as a strict expected failure, with its
cause in docs/controller.md, "What the manoeuvre matrix shows".
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auvsim import manoeuvres as mv
from auvsim import strategies
from auvsim.runners import run_jobs

SEEDS = range(1, 4)

#: Fusion cases that miss a criterion on seeds 1-3, with the reason; each
#: is a strict expected failure (docs/controller.md, "What the manoeuvre
#: matrix shows"). None today.
KNOWN_FAILURES: dict[str, str] = {}

CASES = mv.matrix_cases()
FUSION_CASES = [c for c in CASES if c.strategy == "fusion"]


def _param(case: mv.MatrixCase) -> object:
    marks = []
    if case.label in KNOWN_FAILURES:
        marks.append(pytest.mark.xfail(strict=True, reason=KNOWN_FAILURES[case.label]))
    return pytest.param(case, id=case.label, marks=marks)


@pytest.fixture(scope="module")
def matrix(fmu_pair: tuple[Path, Path]) -> tuple[dict, list[mv.Verdict]]:
    runs = run_jobs(CASES, SEEDS, mv.experiment, mv.keep, *fmu_pair, progress=False)
    groups = mv.group(runs)
    return groups, mv.criteria(groups, strategies.declared_schedule(str(fmu_pair[1])))


@pytest.mark.parametrize("case", [_param(c) for c in FUSION_CASES])
def test_fusion_meets_every_criterion(matrix: tuple[dict, list[mv.Verdict]], case: mv.MatrixCase) -> None:
    verdict = next(v for v in matrix[1] if v.case == case)
    assert not verdict.failures, verdict


def test_with_the_code_told_in_a_fixed_sea_the_fusion_never_switches(matrix: tuple[dict, list[mv.Verdict]]) -> None:
    groups, _ = matrix
    for (name, _code, strategy, told), runs in groups.items():
        if strategy == "fusion" and told and not name.startswith("sea_change"):
            assert all(not r.switches for r in runs), runs[0].case.label


def test_a_sea_change_in_a_turn_switches_once_after_the_turn(matrix: tuple[dict, list[mv.Verdict]]) -> None:
    groups, _ = matrix
    for before, after in mv.SEA_CHANGES:
        m = mv.sea_change_manoeuvre(after)
        for r in groups[(m.name, before, "fusion", True)]:
            assert len(r.switches) == 1, r.switches
            assert r.switches[0].time > mv.SEA_CHANGE_TIME + 5.0, "the switch waits for the turn to end"


def test_every_fixed_law_holds_every_manoeuvre_up_to_sea_state_4(matrix: tuple[dict, list[mv.Verdict]]) -> None:
    groups, _ = matrix
    for (name, code, strategy, told), runs in groups.items():
        if strategy in strategies.FIXED and code <= 4 and not name.startswith("sea_change"):
            for r in runs:
                assert r.told_window.peak < 6.0 and abs(r.told_window.mean) < 1.0, (r.case.label, r.seed, r.told_window)


def test_foadrc_holds_sea_state_5_after_turns_better_than_adrc(matrix: tuple[dict, list[mv.Verdict]]) -> None:
    """Why the default schedule uses FOADRC from code 4 on: with its rate
    error shaped beyond 1 deg/s, FOADRC no longer locks the 30 deg/s rudder
    into a relay oscillation at sea state 5 (its linear law did, with peaks
    of 10-24 deg), and holds the heading better than ADRC there."""
    groups, _ = matrix

    def peaks(strategy: str) -> list[float]:
        return [
            r.told_window.peak
            for (n, c, s, _), runs in groups.items()
            for r in runs
            if c == 5 and s == strategy and n in ("step30", "step90", "step170")
        ]

    foadrc, adrc = peaks("FOADRC"), peaks("ADRC")
    assert max(foadrc) < 5.0 and np.mean(foadrc) < np.mean(adrc), (max(foadrc), np.mean(foadrc), np.mean(adrc))


# ------------------------------------------------------------------------
# The definitions (no FMU)
# ------------------------------------------------------------------------


def test_windows_follow_the_slowest_arranged_transient_and_the_estimator() -> None:
    for m in mv.MANOEUVRES.values():
        legs = np.abs(np.diff([0.0] + [h for _, h in m.changes]))
        largest = float(legs.max()) if m.name != "north" else 20.0
        assert m.steady_start >= m.last_change + 2.0 * math.sqrt(largest / 0.27) + 15.0
        assert m.steady_start_unknown >= m.last_change + 40.0 + mv.FIRST_ESTIMATE
        assert m.stop_time == m.steady_start_unknown + mv.STEADY_LENGTH


def test_the_turn_through_north_goes_the_short_way() -> None:
    reference = mv.MANOEUVRES["north"].reference()
    assert math.isclose(math.degrees(reference(1.0)), 10.0)
    assert mv.MANOEUVRES["north"].initial_heading_deg == 350.0


def test_the_first_estimate_constant_matches_the_fmu(controller_fmu: Path) -> None:
    from fmpy import read_model_description

    start = {v.name: v.start for v in read_model_description(str(controller_fmu)).modelVariables}
    assert mv.FIRST_ESTIMATE == float(start["estimator_averaging_time"])


def test_the_matrix_has_every_case_once() -> None:
    labels = [c.label for c in CASES]
    assert len(labels) == len(set(labels))
    per_cell = 3 + 2
    assert len(CASES) == per_cell * (len(mv.MANOEUVRES) * len(mv.CODES) + len(mv.SEA_CHANGES))
