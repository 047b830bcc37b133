"""The manoeuvre matrix on the built FMUs: every manoeuvre at sea-state codes
0-5 for PID, ADRC, FOADRC and the fusion (code told and unknown), judged by
the criteria of :mod:`auvsim.manoeuvres`.

The suite runs 3 seeds per case (570 co-simulations, about 25 s on 2 cores);
the report runs 10. With 3 seeds the seed-mean peak scatters by about 10 %
(the ratio criterion has 20 % of margin when the fusion runs the scheduled
law, as with the code told it does throughout), and the offset criterion is per seed
either way. The cases listed in KNOWN_FAILURES miss a criterion on these
seeds (12 of 76, all but one with the code unknown); they are strict
expected failures, so a fix shows up as a failure to be moved out of the
list. Their causes are in docs/controller.md, "What the manoeuvre matrix
still shows".
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auvsim import manoeuvres as mv
from auvsim.campaign import run_jobs

SEEDS = range(1, 4)

#: Fusion cases that miss a criterion on seeds 1-3, and why (docs/controller.md,
#: "What the manoeuvre matrix still shows").
_EARLY_ESTIMATE = ("with the code unknown the estimate, 40 s of the wave index after the vehicle first holds, "
                   "scatters by about 25 %: a code too low (ADRC at sea state 4) or, at sea state 5, code 4 "
                   "first (FOADRC) and a second switch to code 5's ADRC when it corrects itself")
KNOWN_FAILURES: dict[str, str] = {
    "zigzag/SS2/fusion told": "PID (scheduled at code 2) keeps a 30 s mean of 0.07 deg after the zag, 0.05 allowed",
    "zigzag/SS2/fusion unknown": "PID (the estimate's code 2) keeps a 30 s mean of 0.07 deg after the zag",
    **{label: _EARLY_ESTIMATE for label in (
        "step8/SS4/fusion unknown", "step8/SS5/fusion unknown", "step30/SS4/fusion unknown",
        "step30/SS5/fusion unknown", "step90/SS5/fusion unknown", "step170/SS5/fusion unknown",
        "north/SS5/fusion unknown", "zigzag/SS4/fusion unknown", "zigzag/SS5/fusion unknown")},
    "sea_change_to_4/SS1/fusion unknown": "FOADRC, chosen once the estimate reaches code 4 after the turn, falls into "
                                          "the rate-limited rudder oscillation on seed 1 (peak 11 deg)",
}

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
    return groups, mv.criteria(groups, mv.declared_schedule(str(fmu_pair[1])))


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
        if strategy in mv.FIXED and code <= 4 and not name.startswith("sea_change"):
            for r in runs:
                assert r.told_window.peak < 6.0 and abs(r.told_window.mean) < 1.0, (r.case.label, r.seed, r.told_window)


def test_foadrc_falls_into_the_rudder_rate_oscillation_at_sea_state_5(matrix: tuple[dict, list[mv.Verdict]]) -> None:
    """Why the default schedule uses ADRC from code 5: after a turn at sea
    state 5 FOADRC's stiff feedback drives the 30 deg/s rudder into a
    sustained +-25 deg oscillation on some seeds, ADRC's does not."""
    groups, _ = matrix
    foadrc = [r.told_window.peak for (n, c, s, _), runs in groups.items() for r in runs
              if c == 5 and s == "FOADRC" and n in ("step30", "step90", "step170")]
    adrc = [r.told_window.peak for (n, c, s, _), runs in groups.items() for r in runs
            if c == 5 and s == "ADRC" and n in ("step30", "step90", "step170")]
    assert max(foadrc) > 10.0 and max(adrc) < 5.0, (max(foadrc), max(adrc))


# ------------------------------------------------------------------------
# The definitions (no FMU)
# ------------------------------------------------------------------------


def test_windows_follow_the_slowest_arranged_transient_and_the_estimator() -> None:
    for m in mv.MANOEUVRES.values():
        legs = np.abs(np.diff([0.0] + [h for _, h in m.changes]))
        largest = float(legs.max()) if m.name != "north" else 20.0
        assert m.steady_start >= m.last_change + 2.0 * math.sqrt(largest / 0.27) + 15.0
        assert m.steady_start_unknown >= m.last_change + 40.0 + mv.ESTIMATOR_SETTLING
        assert m.stop_time == m.steady_start_unknown + mv.STEADY_LENGTH


def test_the_turn_through_north_goes_the_short_way() -> None:
    reference = mv.MANOEUVRES["north"].reference()
    assert math.isclose(math.degrees(reference(1.0)), 10.0)
    assert mv.MANOEUVRES["north"].initial_heading_deg == 350.0


def test_the_estimator_settling_constant_matches_the_fmu(controller_fmu: Path) -> None:
    from fmpy import read_model_description

    start = {v.name: v.start for v in read_model_description(str(controller_fmu)).modelVariables}
    assert mv.ESTIMATOR_SETTLING == float(start["estimator_averaging_time"]) + float(start["estimator_hold_time"])


def test_the_matrix_has_every_case_once() -> None:
    labels = [c.label for c in CASES]
    assert len(labels) == len(set(labels))
    per_cell = 3 + 2
    assert len(CASES) == per_cell * (len(mv.MANOEUVRES) * len(mv.CODES) + len(mv.SEA_CHANGES))
