"""The metrics of one Monte Carlo run, computed on the worker: a small dict
of floats travels back, never the signals."""

from __future__ import annotations

import math

import numpy as np

from .. import angles, metrics, paper
from ..campaign import STEADY_START
from ..cosim import CoSimResult
from .jobs import RunSpec


def run_metrics(job: RunSpec, result: CoSimResult) -> dict[str, float]:
    """The per-run metrics of the module documentation (floats; NaN where not applicable)."""
    t = result.time
    heading = np.degrees(np.unwrap(result.heading))
    reference = np.degrees(np.unwrap(result.reference))
    error = angles.ssa_deg(reference - heading)
    rudder = np.degrees(result["controller.rudder_command"])
    active = np.asarray(result["controller.active_strategy"])
    nan = math.nan
    out: dict[str, float] = {}
    if job.scenario == "step":
        steady = metrics.window_mask(t, (STEADY_START, None))
        relative = heading - heading[0]
        step = float(reference[-1] - heading[0])
        out["response_time_s"] = metrics.response_time(t, relative, step)
        out["overshoot_pct"] = metrics.overshoot_percent(relative, step)
    else:
        segments = paper.FUSED_SEGMENTS if job.scenario == "fused" else ((0.0, float(t[-1]) + 1e-9),)
        steady = np.zeros(t.shape, dtype=bool)
        for start, end in segments:
            steady |= (t >= start + paper.SEGMENT_SETTLE) & (t < end)
        if job.scenario == "fused":
            per_segment = metrics.segment_steady_errors(t, error, paper.FUSED_SEGMENTS, paper.SEGMENT_SETTLE)
            for (_, code), segment in zip(paper.FUSED_SCHEDULE, per_segment):
                out[f"sse_peak_ss{code}_deg"] = segment.peak_abs
        out["response_time_s"] = nan
        out["overshoot_pct"] = nan
    w = error[steady]
    out["sse_peak_deg"] = float(np.max(np.abs(w)))
    out["sse_mean_abs_deg"] = float(np.mean(np.abs(w)))
    out["sse_rms_deg"] = float(np.sqrt(np.mean(w * w)))
    out["rmse_deg"] = metrics.rms(error)
    out["rudder_rms_deg"] = metrics.rms(rudder)
    switches = metrics.switch_statistics(t, active, rudder)
    out["switches"] = float(switches.count)
    out["min_dwell_s"] = switches.min_dwell_s
    out["saturation_s"] = switches.time_in_saturation_s
    return out
