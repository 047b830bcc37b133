"""Figures of co-simulation results (matplotlib, Agg backend: no display needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after selecting the backend)
import numpy as np  # noqa: E402

from .cosim import CoSimResult  # noqa: E402
from .metrics import relative_heading  # noqa: E402


def plot_step_response(result: CoSimResult, path: Path, initial_heading: float, title: str = "Heading step") -> Path:
    """Write a two-panel PNG: heading and reference (deg), then rudder angle (deg).

    Headings are drawn unwrapped around ``initial_heading`` (rad) so a step
    across 0/360 deg is a step, not a jump.
    """
    t = result.time
    heading = np.degrees(initial_heading + relative_heading(result.heading, initial_heading))
    reference = np.degrees(initial_heading + relative_heading(result.reference, initial_heading))
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(8, 6), constrained_layout=True)
    ax1.plot(t, reference, "k--", lw=1.2, label="reference")
    ax1.plot(t, heading, lw=1.5, label="heading (true)")
    ax1.set_ylabel("heading [deg]")
    ax1.set_title(title)
    ax1.grid(True, alpha=0.4)
    ax1.legend(loc="lower right")
    ax2.plot(t, np.degrees(result["plant.rudder_angle"]), lw=1.2, label="rudder angle (applied)")
    ax2.plot(t, np.degrees(result["controller.rudder_command"]), lw=0.8, alpha=0.7, label="rudder command")
    ax2.set_xlabel("time [s]")
    ax2.set_ylabel("rudder [deg]")
    ax2.grid(True, alpha=0.4)
    ax2.legend(loc="upper right")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
