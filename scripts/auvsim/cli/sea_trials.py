"""Reproduce the paper's sea trials (Section 4.2, Tables 6-7) in simulation.

``python scripts/sea_trials.py [--seeds N] [--workers W] [--out DIR]`` runs,
on the built FMUs (build/fmu/, or $AUV_FMU_DIR), for seeds 1..N:

* scenario 1: PID switches to ADRC under sea state 3;
* scenario 2: ADRC switches to FOADRC under sea state 4;

each a 300 deg heading hold at 1.5 m/s after a turn from 0 deg, with the law
switched once within the run. It writes into DIR (default results/, or
$AUV_RESULTS_DIR) sea_trials.md (the tables beside the paper's) and the
figures fig10_sea_trial_overview.png, fig11_sea_trial_ss3.png and
fig12_sea_trial_ss4.png, and prints the headline numbers.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from pathlib import Path


from auvsim.paths import BUILD_COMMAND, controller_fmu_path, plant_fmu_path, results_dir
from auvsim.cli.options import add_master_option
from auvsim.sea_trials import format_summary, plot_sea_trials, report_section, run_sea_trials

REPORT_NAME = "sea_trials.md"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=20, help="seeds per scenario, 1..N (default 20)")
    parser.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    add_master_option(parser)
    parser.add_argument("--out", type=Path, default=None, help="output directory (default results/)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.seeds < 1:
        raise SystemExit("--seeds must be at least 1")
    plant, controller = plant_fmu_path(), controller_fmu_path()
    for path in (plant, controller):
        if not path.is_file():
            raise SystemExit(
                f"FMU not found: {path}\nBuild both FMUs first, from the repository root:\n    {BUILD_COMMAND}"
            )
    out = args.out or results_dir()
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    results = run_sea_trials(range(1, args.seeds + 1), plant, controller, workers=args.workers, master=args.master)
    figures = plot_sea_trials(results, out)
    report = out / REPORT_NAME
    report.write_text(report_section(results, figures, relative_to=out), encoding="utf-8")
    print(format_summary(results))
    print(f"Wrote {report} and {len(figures)} figures in {time.perf_counter() - start:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
