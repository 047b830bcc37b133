"""How far this machine lets FMU-bound runs scale from one core to two.

``python scripts/bench_scaling.py [--runs N] [--strategy fusion]``

Runs the fused 36 s scenario in the compiled engine (no campaign back-end,
no scheduler, no result transfer): first in one process pinned to core 0,
then in two processes at once, pinned to cores 0 and 1, started together.
The ratio of the two throughputs is the best 1-to-2-worker scaling any
campaign back-end can reach here: on a machine whose two cores share their
caches or their memory bandwidth (or are two hyperthreads of one core on
the host), two copies of the same run slow each other down, and no back-end
can make up for that. ``scripts/montecarlo.py`` reports its own scaling;
this figure is what to hold it against.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import queue
import statistics
import time
from collections.abc import Sequence
from multiprocessing.synchronize import Barrier

from auvsim import strategies
from auvsim.campaign import Case, experiment
from auvsim.engine import EngineLoop


#: Seconds a benchmark process may take to load, start or report.
TIMEOUT_S: float = 600.0


def _time_runs(
    cpu: int, runs: int, strategy: str, start: Barrier, results: "multiprocessing.Queue[tuple[float, float]]"
) -> None:
    """One process: pin to `cpu`, load the engine, warm up, wait for the
    others, run `runs` runs; report when they began and ended (the system's
    monotonic clock, the same in every process)."""
    os.sched_setaffinity(0, {cpu})
    experiments = [experiment(Case("fused", strategy), seed) for seed in range(1, runs + 1)]
    with EngineLoop() as engine:
        engine.run(experiments[0])
        start.wait(TIMEOUT_S)
        began = time.monotonic()
        for exp in experiments:
            engine.run(exp)
        results.put((began, time.monotonic()))


def measure(cpus: Sequence[int], runs: int, strategy: str) -> float:
    """Runs/s of ``len(cpus)`` processes running at once, one per core: all
    their runs over the span from the first start to the last end (a process
    that finishes early leaves the other alone on the machine; counting each
    over its own span would credit that)."""
    context = multiprocessing.get_context("spawn")
    start = context.Barrier(len(cpus))
    results: multiprocessing.Queue[tuple[float, float]] = context.Queue()
    processes = [context.Process(target=_time_runs, args=(cpu, runs, strategy, start, results)) for cpu in cpus]
    for process in processes:
        process.start()
    try:
        spans = [results.get(timeout=TIMEOUT_S) for _ in processes]
    except queue.Empty:
        codes = [p.exitcode for p in processes]
        raise RuntimeError(
            f"a benchmark process did not report within {TIMEOUT_S:.0f} s (exit codes {codes})"
        ) from None
    finally:
        for process in processes:
            process.join(TIMEOUT_S)
            if process.is_alive():
                process.kill()
    if any(p.exitcode for p in processes):
        raise RuntimeError(f"a benchmark process failed (exit codes {[p.exitcode for p in processes]})")
    return len(cpus) * runs / (max(end for _, end in spans) - min(began for began, _ in spans))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__.splitlines()[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="\n".join(__doc__.splitlines()[2:]),
    )
    parser.add_argument("--runs", type=int, default=200, help="runs per process and measurement (default 200)")
    parser.add_argument("--repeat", type=int, default=3, help="alternate the two measurements this often (default 3)")
    parser.add_argument("--strategy", default="fusion", choices=strategies.ALL, help="default fusion")
    args = parser.parse_args(argv)
    if len(os.sched_getaffinity(0)) < 2:
        print("this process may use only one core: nothing to compare")
        return 2
    first, second = sorted(os.sched_getaffinity(0))[:2]
    alone: list[float] = []
    together: list[float] = []
    for _ in range(args.repeat):
        alone.append(measure([first], args.runs, args.strategy))
        together.append(measure([first, second], args.runs, args.strategy))
    one, two = statistics.median(alone), statistics.median(together)
    print(
        f"fused 36 s scenario, strategy {args.strategy}, engine, {args.runs} runs per process, "
        f"{args.repeat} alternating measurements (medians)"
    )
    print(f"one process on core {first}:           {one:7.1f} runs/s  (each: {', '.join(f'{r:.1f}' for r in alone)})")
    print(
        f"two processes on cores {first} and {second}: {two:7.1f} runs/s  "
        f"(each pair, first start to last end: {', '.join(f'{r:.1f}' for r in together)})"
    )
    print(f"the machine scales these runs {two / one:.2f} x from one core to two")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
