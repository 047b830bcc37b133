"""Derive the scenario's ``wave_gain`` (``auvsim.campaign.CALIBRATION``).

``python scripts/calibrate_wave_gain.py [--first-seed 1001] [--seeds 200] [--gain G]``

The paper does not publish its disturbance, so the reproduction scales the
plant's wave yaw moment per metre of significant wave height (``wave_gain``)
once for all cells of Table 3. This script runs the SS3 and SS4 step cases
for PID, ADRC and FOADRC on calibration seeds that the report and the tests
do not use (default 1001-1200; they use 1-100), at gain ``G`` (default: the
campaign's current value), and prints each cell's seed-mean steady error
over the paper's. The cells cannot all sit on the paper (ADRC and FOADRC
ratios differ by about 1.8x), so the gain centres the lowest and the highest
ratio in the +-40 % band: their product is made 0.6 x 1.4. The errors are
nearly, not exactly, proportional to the gain (sensor noise and current do
not scale), so when the centring gain is more than 1 % away the script
re-runs at it and prints the ratios it gives.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence


from auvsim import analysis, paper
from auvsim.campaign import CALIBRATION, Case, run_paper_cases
from auvsim.paths import controller_fmu_path, plant_fmu_path

#: The Table 3 band the cells must fall in (ours / paper).
BAND: tuple[float, float] = (0.6, 1.4)
CASES: tuple[Case, ...] = tuple(Case(sc, st) for sc in ("ss3", "ss4") for st in paper.STRATEGIES)
#: A gain this close (relative) to the centring one is kept: the seed-mean
#: ratios of 200 seeds scatter by a few per cent.
KEEP_WITHIN: float = 0.01


def ratios(gain: float, seeds: range, workers: int | None) -> dict[tuple[str, str], float]:
    """Seed-mean steady error / paper of every SS3 and SS4 cell at `gain`."""
    records = run_paper_cases(
        CASES, seeds, plant_fmu_path(), controller_fmu_path(), workers, calibration={"wave_gain": gain}
    )
    return {key: cell.peak.mean / cell.paper for key, cell in analysis.analyse(records).table3.items()}


def centring_gain(gain: float, measured: dict[tuple[str, str], float]) -> float:
    """The gain that makes min ratio x max ratio = BAND[0] x BAND[1], if the errors scale with the gain."""
    low, high = min(measured.values()), max(measured.values())
    return gain * math.sqrt(BAND[0] * BAND[1] / (low * high))


def show(gain: float, measured: dict[tuple[str, str], float]) -> None:
    cells = ", ".join(f"{st} {sc} {r:.3f}" for (st, sc), r in sorted(measured.items(), key=lambda kv: kv[0][1]))
    print(
        f"wave_gain {gain:.3f}: ours / paper: {cells}; lowest {min(measured.values()):.3f}, "
        f"highest {max(measured.values()):.3f}"
    )


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__.splitlines()[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="\n".join(__doc__.splitlines()[2:]),
    )
    parser.add_argument("--first-seed", type=int, default=1001, help="first calibration seed (default 1001)")
    parser.add_argument("--seeds", type=int, default=200, help="calibration seeds (default 200)")
    parser.add_argument(
        "--gain",
        type=float,
        default=CALIBRATION["wave_gain"][0],
        help=f"gain to start from (default: the campaign's {CALIBRATION['wave_gain'][0]:g})",
    )
    parser.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    args = parser.parse_args(argv)
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    print(f"SS3 and SS4 step cases, PID / ADRC / FOADRC, seeds {seeds.start}-{seeds.stop - 1}")
    measured = ratios(args.gain, seeds, args.workers)
    show(args.gain, measured)
    suggested = centring_gain(args.gain, measured)
    if abs(suggested / args.gain - 1.0) < KEEP_WITHIN:
        gain, check = args.gain, measured
        print(f"centring gain {suggested:.3f}: within {KEEP_WITHIN:.0%} of {args.gain:g}, keep {args.gain:g}")
    else:
        gain = round(suggested, 2)
        check = ratios(gain, seeds, args.workers)
        show(gain, check)
    inside = all(BAND[0] <= r <= BAND[1] for r in check.values())
    print(f"wave_gain {gain:g}: every cell {'inside' if inside else 'NOT inside'} {BAND[0]:g}-{BAND[1]:g}")
    return 0 if inside else 1


if __name__ == "__main__":
    raise SystemExit(main())
