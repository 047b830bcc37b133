"""Closed-loop heading step with the PID strategy, no disturbance.

Co-simulates AuvHeadingPlant + AuvHeadingController (strategy 1 = PID, sea
state 0, sensor noise off), prints the step metrics (response
time, overshoot, steady-state error over the steady window) and writes
``<output-dir>/step_pid.png``.

Run from the repository root::

    .venv/bin/python scripts/step_demo.py            # or
    PYTHONPATH=scripts .venv/bin/python -m auvsim.step_demo --help
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path

from .cosim import DEFAULT_STEP_SIZE, CoSimulationError, simulate_closed_loop
from .metrics import step_response_metrics
from .paths import BUILD_COMMAND, controller_fmu_path, fmu_dir, plant_fmu_path, results_dir
from .plotting import plot_step_response
from . import paper
from .scenarios import step_experiment

#: Name of the figure written into the output directory.
FIGURE_NAME = "step_pid.png"


def build_parser() -> argparse.ArgumentParser:
    """The command-line interface."""
    parser = argparse.ArgumentParser(
        prog="step_demo",
        description="Co-simulate a disturbance-free heading step with the PID strategy, "
        "print response time, overshoot and steady-state error, and plot it.",
    )
    parser.add_argument("--step", type=float, default=paper.STEP_DEG, help="heading step in deg (default: %(default)s)")
    parser.add_argument("--duration", type=float, default=60.0, help="simulated time in s (default: %(default)s)")
    parser.add_argument(
        "--comm-step", type=float, default=DEFAULT_STEP_SIZE, help="communication step in s (default: %(default)s)"
    )
    parser.add_argument(
        "--initial-heading", type=float, default=0.0, help="initial heading in deg (default: %(default)s)"
    )
    parser.add_argument(
        "--steady-start",
        type=float,
        default=30.0,
        help="start of the steady window in s; it runs to the end (default: %(default)s)",
    )
    parser.add_argument("--output-dir", type=Path, default=None, help="directory for the figure (default: results/)")
    parser.add_argument(
        "--fmu-dir", type=Path, default=None, help="directory of the built .fmu files (default: build/fmu)"
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the demo; returns the process exit code."""
    args = build_parser().parse_args(argv)
    directory = args.fmu_dir or fmu_dir()
    plant, controller = plant_fmu_path(directory), controller_fmu_path(directory)
    missing = [str(p) for p in (plant, controller) if not p.is_file()]
    if missing:
        print(f"missing FMU(s): {', '.join(missing)}; build them with `{BUILD_COMMAND}`", file=sys.stderr)
        return 2
    if not args.steady_start < args.duration:
        print("--steady-start must be before the end of the run", file=sys.stderr)
        return 2

    experiment, reference = step_experiment(
        step_deg=args.step,
        duration=args.duration,
        step_size=args.comm_step,
        initial_heading_deg=args.initial_heading,
        strategy="PID",
        sea_state=0,
        disturbance_free=True,
    )
    try:
        result = simulate_closed_loop(experiment, plant, controller)
    except (CoSimulationError, ValueError) as exc:
        print(f"co-simulation failed: {exc}", file=sys.stderr)
        return 1
    m = step_response_metrics(
        result.time,
        result.heading,
        result.reference,
        initial_heading=reference.initial,
        step=reference.step,
        step_time=reference.time,
        steady_window=(args.steady_start, None),
    )
    sse = m.steady_state
    print(
        f"PID heading step {args.step:g} deg from {args.initial_heading:g} deg, no disturbance, "
        f"h = {args.comm_step:g} s, {args.duration:g} s"
    )
    print(f"response time (95 %):  {m.response_time:.3f} s")
    print(f"overshoot:             {m.overshoot_percent:.3f} %")
    print(
        f"steady-state error:    {sse.peak_abs:.4f} deg peak |e| over {args.steady_start:g}-{args.duration:g} s "
        f"(mean |e| {sse.mean_abs:.4f}, |mean e| {sse.abs_mean:.4f}, RMS {sse.rms:.4f} deg)"
    )
    out_dir = args.output_dir or results_dir()
    figure = plot_step_response(
        result,
        out_dir / FIGURE_NAME,
        initial_heading=reference.initial,
        title=f"PID, {args.step:g} deg heading step, no disturbance",
    )
    print(f"figure:                {figure}")
    if math.isnan(m.response_time):
        print("warning: the heading never reached 95 % of the step", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
