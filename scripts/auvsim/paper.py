"""The paper's published results (Section 4.1, Tables 3-5), as
docs/design.md (Scenarios and metrics) reads them: degrees, seconds and percent."""

from __future__ import annotations

from .strategies import FIXED

#: Strategy names in the order of the paper's tables.
STRATEGIES: tuple[str, ...] = FIXED

#: The four single-sea-state cases of Fig. 8 (a-d).
STEP_CASES: tuple[str, ...] = ("no_disturbance", "ss1", "ss3", "ss4")

#: Table 3: steady-state error (deg).
STEADY_STATE_ERROR: dict[tuple[str, str], float] = {
    ("PID", "no_disturbance"): 0.0,
    ("PID", "ss1"): 0.28,
    ("PID", "ss3"): 2.23,
    ("PID", "ss4"): 4.46,
    ("ADRC", "no_disturbance"): 0.0,
    ("ADRC", "ss1"): 0.11,
    ("ADRC", "ss3"): 0.91,
    ("ADRC", "ss4"): 1.82,
    ("FOADRC", "no_disturbance"): 0.0,
    ("FOADRC", "ss1"): 0.098,
    ("FOADRC", "ss3"): 0.32,
    ("FOADRC", "ss4"): 0.63,
}

#: Table 4: response time (s), the same at every sea state in the paper.
RESPONSE_TIME: dict[str, float] = {"PID": 10.0, "ADRC": 10.0, "FOADRC": 6.0}

#: Table 5: overshoot (%).
OVERSHOOT: dict[tuple[str, str], float] = {
    ("PID", "no_disturbance"): 0.0,
    ("ADRC", "no_disturbance"): 0.0,
    ("FOADRC", "no_disturbance"): 0.6,
    ("PID", "ss1"): 0.0,
    ("PID", "ss3"): 1.25,
    ("PID", "ss4"): 2.8,
    ("ADRC", "ss1"): 0.0,
    ("ADRC", "ss3"): 1.0,
    ("ADRC", "ss4"): 1.0,
    ("FOADRC", "ss1"): 0.6,
    ("FOADRC", "ss3"): 0.6,
    ("FOADRC", "ss4"): 0.63,
}

#: The 8 deg heading step of Section 4.1 (0.28 deg = 3.5 %, 2.23 deg = 27.8 %).
STEP_DEG: float = 8.0

#: Fig. 9: sea state 1 for 0-12 s, 3 for 12-24 s, 4 for 24-36 s.
FUSED_SCHEDULE: tuple[tuple[float, int], ...] = ((0.0, 1), (12.0, 3), (24.0, 4))
FUSED_DURATION: float = 36.0

#: The fused run's sea-state segments ``(start, end)`` in s, one per schedule entry.
FUSED_SEGMENTS: tuple[tuple[float, float], ...] = tuple(
    (start, end) for (start, _), end in zip(FUSED_SCHEDULE, (*(t for t, _ in FUSED_SCHEDULE[1:]), FUSED_DURATION))
)
#: A segment's steady window opens this long after its sea-state change, s
#: (docs/design.md, Scenarios and metrics).
SEGMENT_SETTLE: float = 4.0
#: The law the paper's schedule runs in each fused segment (SS1, SS3, SS4).
FUSED_SCHEDULED_STRATEGIES: tuple[str, ...] = ("PID", "ADRC", "FOADRC")
