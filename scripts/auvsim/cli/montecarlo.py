"""Monte Carlo campaigns of the closed loop on Dask or a local process pool.

``python scripts/montecarlo.py [--scenario fused] [--seeds 1000] [--strategies fusion ...]
[--sea-states 1 3 4] [--grid FILE] [--workers 2 | --scheduler ADDRESS] [--backend dask|pool] [--out DIR]``

Runs seeds x sea states x strategies (x every point of a parameter grid) on
``--workers`` worker processes of this machine (a process pool by default;
``--backend dask`` for a Dask LocalCluster), or on an existing Dask cluster
with ``--scheduler ADDRESS`` (its workers get the auvsim package and both
FMUs sent over; they need Python with the pinned requirements). On one
machine the pool is the default because it is the lighter of the two: a
LocalCluster adds a scheduler and a nanny per worker that compete with the
runs for the cores (docs/performance.md, section 8). Each worker loads the FMUs once and reuses the instances with
fmi2Reset; the metrics are computed on the workers. Shows a progress bar and
writes into DIR (default results/montecarlo/):

* ``runs.csv``: every run's metrics, one row per run (``--parquet``: also runs.parquet, needs pyarrow);
* ``summary.md``: the results table (mean and 95 % confidence interval of the
  mean of each metric per scenario, sea state, strategy and grid point), the
  2.5-97.5 % percentiles of the runs, and the throughput;
* ``boxplots.png``: box plots of the main metrics per group;
* ``summary.json``: throughput and the campaign's settings.

A grid file (JSON or TOML) maps ``controller.<parameter>`` or
``plant.<parameter>`` to a list of values, e.g.
``{"controller.foadrc_kfp": [20, 21.7, 24], "plant.wave_gain": [3.7, 3.91]}``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from auvsim import montecarlo as mc
from auvsim import strategies
from auvsim.paths import controller_fmu_path, plant_fmu_path, results_dir
from auvsim.cli.options import add_master_option
from auvsim.runners import Backend, ProcessPool


def parse_seeds(text: str) -> list[int]:
    """``N`` (seeds 1..N), ``A-B`` (inclusive) or ``a,b,c``."""
    text = text.strip()
    if "," in text:
        return [int(x) for x in text.split(",") if x.strip()]
    if "-" in text[1:]:
        a, b = text.split("-", 1)
        return list(range(int(a), int(b) + 1))
    n = int(text)
    if n < 1:
        raise argparse.ArgumentTypeError("--seeds N needs N >= 1")
    return list(range(1, n + 1))


def build_parser() -> argparse.ArgumentParser:
    lines = (__doc__ or "").splitlines()
    parser = argparse.ArgumentParser(
        prog="montecarlo.py",
        description=lines[0],
        epilog="\n".join(lines[2:]),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--scenario",
        choices=mc.SCENARIOS,
        default="fused",
        help="fused: the paper's 36 s SS1/SS3/SS4 run (default); step: the 8 deg step "
        "at each sea state; hold: 36 s heading hold at each sea state",
    )
    parser.add_argument(
        "--seeds", type=parse_seeds, default=parse_seeds("20"), help="plant seeds: N (1..N), A-B or a,b,c (default 20)"
    )
    parser.add_argument(
        "--strategies",
        nargs="+",
        choices=mc.STRATEGIES,
        default=list(mc.STRATEGIES),
        help="controller strategies (default: all four)",
    )
    parser.add_argument(
        "--sea-states",
        nargs="+",
        type=int,
        default=[1, 3, 4],
        metavar="CODE",
        help="WMO codes 0..9 for the step and hold scenarios (default 1 3 4; the fused scenario has its own schedule)",
    )
    parser.add_argument(
        "--grid", type=Path, default=None, help="JSON or TOML file: controller.<name> / plant.<name> -> list of values"
    )
    cluster = parser.add_mutually_exclusive_group()
    cluster.add_argument(
        "--workers", type=int, default=2, help="worker processes on this machine (default 2, one thread each)"
    )
    cluster.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        default=None,
        help="use the existing Dask cluster at ADDRESS (e.g. tcp://10.0.0.5:8786)",
    )
    parser.add_argument(
        "--backend",
        choices=("dask", "pool"),
        default=None,
        help="pool: a process pool on this machine (default without --scheduler); "
        "dask: a Dask cluster (a LocalCluster of --workers, or the --scheduler's)",
    )
    add_master_option(parser)
    parser.add_argument(
        "--batch",
        type=int,
        default=None,
        help="runs per Dask task (default: about 16 tasks per worker thread, at most 8 runs)",
    )
    parser.add_argument("--out", type=Path, default=None, help="output directory (default results/montecarlo)")
    parser.add_argument("--parquet", action="store_true", help="also write runs.parquet (needs pyarrow)")
    parser.add_argument("--plant-fmu", type=Path, default=None, help="default build/fmu/AuvHeadingPlant.fmu")
    parser.add_argument("--controller-fmu", type=Path, default=None, help="default build/fmu/AuvHeadingController.fmu")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--no-plots", action="store_true", help="skip boxplots.png")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    plant = (args.plant_fmu or plant_fmu_path()).resolve()
    controller = (args.controller_fmu or controller_fmu_path()).resolve()
    for path in (plant, controller):
        if not path.is_file():
            print(f"FMU not found: {path}\nbuild both FMUs first: cargo run --release -p fmu-build", file=sys.stderr)
            return 2
    if args.scheduler is None and args.workers < 1:
        print("--workers must be at least 1", file=sys.stderr)
        return 2
    if args.backend is None:
        args.backend = "pool" if args.scheduler is None else "dask"
    if args.batch is not None and args.backend == "pool":
        print("--batch sets the runs per Dask task: use it with --backend dask or --scheduler", file=sys.stderr)
        return 2
    if args.scheduler is not None and args.backend == "pool":
        print("--scheduler needs the dask back-end", file=sys.stderr)
        return 2
    grid = mc.load_grid(args.grid) if args.grid else {}
    try:
        strategies.check_declared(controller)
        mc.check_grid(grid, plant, controller)
        for code in args.sea_states:
            if not 0 <= code <= 9:
                raise ValueError(f"sea state {code} is outside 0..9")
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    jobs = mc.build_jobs(args.scenario, args.strategies, args.seeds, args.sea_states, grid)
    grid_names = list(grid)
    out = args.out or results_dir() / "montecarlo"
    out.mkdir(parents=True, exist_ok=True)
    if args.backend == "pool":
        backend: Backend = ProcessPool(args.workers)
        where = f"process pool of {args.workers} workers"
    else:
        # Imported here: the pool's fork server imports this module, and its
        # workers need no Dask.
        from auvsim.runners.dask_cluster import DaskCluster

        backend = DaskCluster(args.workers, args.scheduler, args.batch)
        where = f"scheduler {args.scheduler}" if args.scheduler else f"LocalCluster of {args.workers} worker processes"
    print(
        f"{len(jobs)} runs ({args.scenario}; {len(args.seeds)} seeds x "
        f"{1 if args.scenario == 'fused' else len(args.sea_states)} sea states x {len(args.strategies)} "
        f"strategies x {len(mc.grid_points(grid))} grid points) on a {where}",
        flush=True,
    )

    started = time.perf_counter()
    rows, result = mc.run_montecarlo(
        jobs, plant, controller, backend, progress=not args.no_progress, master=args.master
    )
    total = time.perf_counter() - started
    load_average = os.getloadavg()[0]

    csv_path = mc.write_csv(rows, out / "runs.csv")
    if args.parquet:
        mc.write_parquet(rows, out / "runs.parquet")
    summary = mc.summarise(rows, grid_names)
    table = mc.results_table(summary, grid_names, mc.TABLE_METRICS)
    spread = mc.results_table(summary, grid_names, percentiles=True)
    full = mc.results_table(summary, grid_names)
    throughput = (
        f"{len(rows)} runs in {result.wall_s:.1f} s on {result.workers} workers "
        f"({result.threads} threads): {result.runs_per_s:.2f} runs/s "
        f"({result.wall_s * result.threads / max(1, len(rows)) * 1e3:.1f} ms per run per worker thread; "
        f"{result.extra['tasks']} tasks of {result.extra['batch']} runs; "
        f"{result.loads} closed loops loaded; {total:.1f} s with cluster start and stop; "
        f"workers on a CPU {result.worker_busy:.0%} of the time, "
        f"load average {load_average:.2f})"
    )
    failures = [r for r in rows if r["error"]]
    md = [
        f"# Monte Carlo: {args.scenario}, {len(rows)} runs",
        "",
        throughput,
        "",
        "Cells: mean [95 % confidence interval of the mean] over the runs of each group "
        "(degrees, seconds; switches per run).",
        "",
        table,
        "",
        "## All metrics, mean [95 % CI of the mean]",
        "",
        full,
        "",
        "## Spread of the runs: mean [2.5 %, 97.5 % percentiles]",
        "",
        spread,
    ]
    if failures:
        md += ["", f"## {len(failures)} failed runs", ""] + [
            f"- run {r['index']} ({r['scenario']}, {r['strategy']}, seed {r['seed']}"
            + (f", t = {r['failed_at_s']:.2f} s" if r["failed_at_s"] == r["failed_at_s"] else "")
            + f"): {r['error']}"
            for r in failures[:50]
        ]
    (out / "summary.md").write_text("\n".join(md) + "\n")
    (out / "summary.json").write_text(
        json.dumps(
            {
                "scenario": args.scenario,
                "runs": len(rows),
                "failed": len(failures),
                "workers": result.workers,
                "threads": result.threads,
                "wall_s": result.wall_s,
                "runs_per_s": result.runs_per_s,
                "total_s": total,
                "loads": result.loads,
                "batch": result.extra["batch"],
                "tasks": result.extra["tasks"],
                "worker_cpu_s": result.worker_cpu_s,
                "worker_busy": result.worker_busy,
                "load_average": load_average,
                "backend": args.backend,
                "scheduler": args.scheduler,
                "strategies": args.strategies,
                "sea_states": args.sea_states if args.scenario != "fused" else [mc.FUSED_SEA_STATE],
                "seeds": [min(args.seeds), max(args.seeds), len(args.seeds)],
                "grid": grid,
            },
            indent=2,
            default=lambda x: None if isinstance(x, float) and math.isnan(x) else str(x),
        )
    )
    if not args.no_plots:
        mc.plot_boxplots(rows, grid_names, out / "boxplots.png", title=f"{args.scenario}: {len(rows)} runs")
    print()
    print(table)
    print(throughput)
    print(
        f"wrote {csv_path}, {out / 'summary.md'}, {out / 'summary.json'}"
        + ("" if args.no_plots else f", {out / 'boxplots.png'}")
    )
    if failures:
        print(f"{len(failures)} runs failed; first: {failures[0]['error']}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
