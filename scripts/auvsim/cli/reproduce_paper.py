"""Reproduce the paper's results on the built FMUs.

``python scripts/reproduce_paper.py [--seeds N] [--workers W] [--out DIR]``
runs the step scenarios (no disturbance, SS1, SS3, SS4) for PID, ADRC and
FOADRC and the fused 36 s scenario for each fixed strategy and for fusion
(with its default supervisor settings and with the costs alone deciding),
over N seeds; then the manoeuvre matrix (steps, a turn through north, a
zig-zag and sea-state changes in a turn at codes 0-5) and the sea trials of
Section 4.2 (Tables 6-7). It writes into DIR (default results/): report.md
with the paper's Tables 3-7 and Fig. 9 statistics beside ours and the
manoeuvre matrix, figures/*.png, metrics.csv (one row per paper run) and
runs/*.csv (every paper run's signals).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from auvsim import analysis, export, figures, manoeuvre_report, manoeuvres, paper, report, sea_trials, strategies
from auvsim.campaign import (
    CALIBRATION,
    TUNED_DEFAULTS,
    fused_cases,
    run_paper_cases,
    step_cases,
    switching_variant_cases,
)
from auvsim.cli.options import add_master_option
from auvsim.runners import run_jobs
from auvsim.paths import controller_fmu_path, plant_fmu_path, results_dir
from fmpy import read_model_description


def format_summary(tables: analysis.PaperTables) -> str:
    """The headline numbers for the terminal (the report has everything)."""
    lines = [f"Steady-state error, peak |e| over 30-60 s, mean of {tables.seeds} seeds (deg; paper in brackets):"]
    for strategy in paper.STRATEGIES:
        cells = [
            f"{scenario} {tables.table3[(strategy, scenario)].peak.mean:.3f} ({tables.table3[(strategy, scenario)].paper:g})"
            for scenario in ("no_disturbance", "ss1", "ss3", "ss4")
        ]
        lines.append(f"  {strategy:7s} " + ", ".join(cells))
    lines.append(
        "Response time to 95 % (s; paper): "
        + ", ".join(
            f"{s} {tables.table4[s]:.2f} ({paper_value:g})"
            for s, paper_value in (("PID", 10), ("ADRC", 10), ("FOADRC", 6))
        )
    )
    lines.append(
        "Overshoot (%): "
        + ", ".join(
            f"{s}/{c} {tables.table5[(s, c)]:.2f}"
            for s in paper.STRATEGIES
            for c in ("no_disturbance", "ss1", "ss3", "ss4")
        )
    )
    fusion = tables.fused["fusion"]
    lines.append(
        f"Fusion (36 s, SS1/SS3/SS4): switches per seed {sorted(set(fusion.switch_counts))}, "
        f"RMSE {fusion.rmse.mean:.3f} deg vs PID {tables.fused['PID'].rmse.mean:.3f}, "
        f"ADRC {tables.fused['ADRC'].rmse.mean:.3f}, FOADRC {tables.fused['FOADRC'].rmse.mean:.3f}"
    )
    best = analysis.best_fixed_strategies(tables)
    to_scheduled = analysis.segment_ratios(fusion, tables, paper.FUSED_SCHEDULED_STRATEGIES)
    to_best = analysis.segment_ratios(fusion, tables, best)
    lines.append(
        "Fusion steady error per segment (SS1 / SS3 / SS4) over the scheduled strategy "
        f"({' / '.join(paper.FUSED_SCHEDULED_STRATEGIES)}): {' / '.join(f'{r:.2f}' for r in to_scheduled)}; "
        f"over the best fixed one ({' / '.join(best)}): {' / '.join(f'{r:.2f}' for r in to_best)}"
    )
    return "\n".join(lines)


def run_manoeuvres(
    seeds: int, workers: int | None, plant: Path, controller: Path, master: str
) -> list[manoeuvres.ManoeuvreRun]:
    """The manoeuvre matrix's runs over seeds 1..`seeds`."""
    cases = manoeuvres.matrix_cases()
    return run_jobs(
        cases, range(1, seeds + 1), manoeuvres.experiment, manoeuvres.keep, plant, controller, workers, master=master
    )


def manoeuvre_section(runs: Sequence[manoeuvres.ManoeuvreRun], seeds: int, controller: Path, out: Path) -> str:
    """The manoeuvre matrix's report section with links to its figures."""
    schedule = strategies.declared_schedule(str(controller))
    verdicts = manoeuvres.criteria(manoeuvres.group(runs), schedule)
    print(
        f"Manoeuvre matrix: {sum(not v.failures for v in verdicts)} of {len(verdicts)} fusion cases meet "
        f"every criterion ({seeds} seeds)"
    )
    pictures = manoeuvre_report.plot_manoeuvres(runs, out / "figures")
    links = "\n".join(f"![{p.stem}]({p.relative_to(out).as_posix()})" for p in pictures)
    return manoeuvre_report.format_manoeuvre_section(runs, schedule) + "\n\n" + links


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument(
        "--seeds",
        type=int,
        default=100,
        help="seeds per case, 1..N (default 100; overshoot under waves needs >= 40; "
        "the wave gain was calibrated on seeds 1001-1200)",
    )
    parser.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    add_master_option(parser)
    parser.add_argument("--out", type=Path, default=None, help="output directory (default results/)")
    parser.add_argument(
        "--manoeuvre-seeds",
        type=int,
        default=10,
        help="seeds per case of the manoeuvre matrix (default 10; 0 skips it)",
    )
    parser.add_argument(
        "--trial-seeds", type=int, default=20, help="seeds per sea-trial scenario (default 20; 0 skips them)"
    )
    parser.add_argument(
        "--csv-decimation",
        type=int,
        default=10,
        help="write every Nth communication point to runs/*.csv (default 10: 0.1 s)",
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    out = args.out or results_dir()
    (out / "runs").mkdir(parents=True, exist_ok=True)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    plant, controller = plant_fmu_path(), controller_fmu_path()
    strategies.check_declared(controller)
    start = time.perf_counter()
    cases = step_cases() + fused_cases() + switching_variant_cases()
    records = run_paper_cases(cases, range(1, args.seeds + 1), plant, controller, args.workers, master=args.master)
    # The manoeuvre matrix and then the sea trials run on their worker processes
    # while this process writes the paper's part and then the matrix's figures:
    # single-threaded work that would leave a core idle.
    with ThreadPoolExecutor(max_workers=1) as background:
        matrix = trials = None
        if args.manoeuvre_seeds > 0:
            matrix = background.submit(
                run_manoeuvres, args.manoeuvre_seeds, args.workers, plant, controller, args.master
            )
        if args.trial_seeds > 0:
            trial_seeds = range(1, args.trial_seeds + 1)
            trials = background.submit(
                sea_trials.run_sea_trials, trial_seeds, plant, controller, workers=args.workers, master=args.master
            )
        tables = analysis.analyse(records)
        for run in records:
            export.write_run(run, out / "runs", args.csv_decimation)
        export.write_metrics(records, out / "metrics.csv")
        pictures = figures.all_figures(records, out / "figures")
        run_info = {
            "command": "python scripts/reproduce_paper.py " + " ".join(argv if argv is not None else sys.argv[1:]),
            "runs": str(len(records)),
            "plant FMU": f"{plant.name} {read_model_description(str(plant)).guid}",
            "controller FMU": f"{controller.name} {read_model_description(str(controller)).guid}",
        }
        extra = []
        if matrix is not None:
            extra.append(manoeuvre_section(matrix.result(), args.manoeuvre_seeds, controller, out))
        if trials is not None:
            results = trials.result()
            trial_figures = sea_trials.plot_sea_trials(results, out / "figures")
            extra.append(sea_trials.report_section(results, trial_figures, relative_to=out))
            print(sea_trials.format_summary(results))
    run_info["wall time"] = f"{time.perf_counter() - start:.1f} s"
    calibration = {
        **{f"{name} (scenario)": entry for name, entry in CALIBRATION.items()},
        **{f"{name} (FMU default)": entry for name, entry in TUNED_DEFAULTS.items()},
    }
    path = report.write_report(tables, pictures, out / "report.md", calibration, run_info, extra)
    print(format_summary(tables))
    print(f"report: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
