"""Benchmark of the Python co-simulation master on the fused 36 s scenario.

``python scripts/bench_master.py [--runs N] [--strategy fusion] [--loop compiled|python] [--json PATH]``

Times ``ClosedLoop.run(experiment(Case("fused", strategy), seed))`` (3600
communication steps of 0.01 s, both FMUs loaded once, ``fmi2Reset`` between
runs, as the Monte Carlo workers do) with the chosen stepping loop:
``compiled`` (default; the loop of ``libcosim_loop.so``, ``cosim-loop/``) or
``python`` (``ClosedLoop._loop``).  For the Python loop it also splits the
wall time of a run into

* the FMI calls: in the loop the C functions the master calls directly
  (``fmi2DoStep`` and the value blocks' ``fmi2Get*``/``fmi2Set*``: ctypes
  plus the FMU's native code), around it FMPy's methods (parameters, life
  cycle), and
* the master overhead: wall time minus the FMI calls (the loop, the
  exchange, recording, building the result).

Two passes of ``N`` runs each: uninstrumented (the wall time), and with every
FMI call wrapped in a ``perf_counter`` accumulator (the timers' own cost per
call is measured and subtracted). The instrumentation lives in this script
only and wraps the Python-side callables, so this breakdown applies to the
Python loop only: the compiled loop calls the FMUs from native code, out of
the timers' sight, and gets the wall time alone. The native cost of one
``fmi2DoStep`` is what ``cargo bench`` reports (docs/performance.md).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections import defaultdict
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any


from auvsim import strategies
from auvsim.campaign import Case, experiment
from auvsim.cosim import ClosedLoop
from auvsim.paths import controller_fmu_path, plant_fmu_path
from auvsim.slave import ValueBlock


#: The value types of the ``fmi2Get*``/``fmi2Set*`` and ``fmi3Get*``/``fmi3Set*`` functions.
_VALUE_TYPES = ("Real", "Integer", "Boolean", "String", "Float64", "Int32", "Int64")


def kind_of(function: str) -> str:
    """``doStep``, ``get``, ``set`` or ``lifecycle`` for an ``fmi2*`` or ``fmi3*`` name."""
    prefix, rest = function[:4], function[4:]
    if prefix not in ("fmi2", "fmi3"):
        return "lifecycle"
    if rest == "DoStep":
        return "doStep"
    if rest[:3] in ("Get", "Set") and rest[3:] in _VALUE_TYPES:
        return rest[:3].lower()
    return "lifecycle"


class CallTimer:
    """Accumulated ``perf_counter`` time and call count per key."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)
        self.calls: dict[str, int] = defaultdict(int)

    def wrap(self, fn: Callable[..., Any], key: str) -> Callable[..., Any]:
        seconds, calls, clock = self.seconds, self.calls, time.perf_counter

        def timed(*args: Any) -> Any:
            start = clock()
            try:
                return fn(*args)
            finally:
                seconds[key] += clock() - start
                calls[key] += 1

        return timed

    def reset(self) -> None:
        self.seconds.clear()
        self.calls.clear()

    def total(self) -> float:
        return sum(self.seconds.values())


def _value_blocks(obj: Any, depth: int = 2) -> Iterator[ValueBlock]:
    """Every :class:`ValueBlock` reachable from the attributes of ``obj``
    (through lists, tuples and dicts, ``depth`` levels deep)."""
    values = list(vars(obj).values()) if hasattr(obj, "__dict__") else []
    stack = [(v, depth) for v in values]
    seen: set[int] = set()
    while stack:
        value, level = stack.pop()
        if id(value) in seen:
            continue
        seen.add(id(value))
        if isinstance(value, ValueBlock):
            yield value
        elif level > 0 and isinstance(value, (list, tuple)):
            stack.extend((v, level - 1) for v in value)
        elif level > 0 and isinstance(value, dict):
            stack.extend((v, level - 1) for v in value.values())


def instrument(loop: ClosedLoop, timer: CallTimer) -> int:
    """Time every FMI call of both instances: FMPy's ``fmi2*`` methods
    (``<role>.<kind> (FMPy)``), the C functions the loop fetches with
    ``raw_function`` and those the value blocks captured when the master
    wired the loop (``<role>.<kind>``). Returns the blocks re-pointed."""
    roles = []
    for role, slave in (("plant", loop.plant), ("controller", loop.controller)):
        fmu = slave.fmu
        assert fmu is not None
        roles.append((slave.component_pointer.value, role))
        for name in list(fmu._functions):
            setattr(fmu, name, timer.wrap(getattr(fmu, name), f"{role}.{kind_of(name)} (FMPy)"))
        fetch = slave.raw_function
        slave.raw_function = lambda name, fetch=fetch, role=role: timer.wrap(fetch(name), f"{role}.{kind_of(name)}")
    blocks = 0
    for block in _value_blocks(loop):
        role = next((r for component, r in roles if component == block._component.value), "?")
        for segment in block._segments:
            segment.get_fn = timer.wrap(segment.get_fn, f"{role}.get")
            segment.set_fn = timer.wrap(segment.set_fn, f"{role}.set")
        blocks += 1
    return blocks


class _NoOp:
    def __call__(self, *args: Any) -> None:
        return None


def timer_inflation(n: int = 200_000) -> float:
    """Seconds that one timed call adds to the accumulated sums beyond the
    call itself: the sum per call of a wrapped no-op minus the cost of calling
    the no-op directly."""
    noop = _NoOp()
    timer = CallTimer()
    wrapped = timer.wrap(noop, "noop")
    for _ in range(n):
        wrapped()
    start = time.perf_counter()
    for _ in range(n):
        noop()
    bare = (time.perf_counter() - start) / n
    return max(0.0, timer.total() / n - bare)


def time_runs(
    loop: ClosedLoop, strategy: str, seeds: Sequence[int], timer: CallTimer | None = None
) -> tuple[list[float], list[dict[str, float]], list[dict[str, int]]]:
    """Wall seconds of each run and, with a timer, its per-key seconds and calls."""
    walls, seconds, calls = [], [], []
    for seed in seeds:
        exp = experiment(Case("fused", strategy), seed)
        if timer is not None:
            timer.reset()
        start = time.perf_counter()
        loop.run(exp)
        walls.append(time.perf_counter() - start)
        if timer is not None:
            seconds.append(dict(timer.seconds))
            calls.append(dict(timer.calls))
    return walls, seconds, calls


def summarise(walls: list[float]) -> dict[str, float]:
    return {
        "mean_s": statistics.fmean(walls),
        "median_s": statistics.median(walls),
        "min_s": min(walls),
        "max_s": max(walls),
    }


def median_by_key(per_run: list[dict[str, float]]) -> dict[str, float]:
    """Median over runs of each key (robust to a run the OS preempted)."""
    keys = {k for run in per_run for k in run}
    return {k: statistics.median(run.get(k, 0.0) for run in per_run) for k in keys}


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__.splitlines()[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="\n".join(__doc__.splitlines()[2:]),
    )
    parser.add_argument("--runs", type=int, default=20, help="runs per pass (default 20)")
    parser.add_argument("--warmup", type=int, default=2, help="untimed runs first (default 2)")
    parser.add_argument(
        "--strategy",
        default="fusion",
        choices=strategies.ALL,
        help="controller strategy of the fused scenario (default fusion)",
    )
    parser.add_argument("--plant-fmu", type=Path, default=None, help="default build/fmu/AuvHeadingPlant.fmu")
    parser.add_argument("--controller-fmu", type=Path, default=None, help="default build/fmu/AuvHeadingController.fmu")
    parser.add_argument(
        "--loop",
        default="compiled",
        choices=("compiled", "python"),
        help="stepping loop of the master (default compiled; the per-call breakdown applies to the python loop only)",
    )
    parser.add_argument("--json", type=Path, default=None, help="also write the figures as JSON")
    args = parser.parse_args(argv)

    plant = args.plant_fmu or plant_fmu_path()
    controller = args.controller_fmu or controller_fmu_path()
    for path in (plant, controller):
        if not path.is_file():
            print(f"FMU not found: {path} (build with: cargo run --release -p fmu-build)", file=sys.stderr)
            return 2
    exp = experiment(Case("fused", args.strategy), 1)
    steps = exp.n_steps()
    seeds = list(range(1, args.runs + 1))

    warmup = range(1000, 1000 + args.warmup)
    # Pass 1: wall time, uninstrumented.
    with ClosedLoop(plant, controller, loop=args.loop) as loop:
        time_runs(loop, args.strategy, warmup)
        walls, _, _ = time_runs(loop, args.strategy, seeds)
        ran, unavailable = loop.last_loop, loop.compiled_unavailable
    wall = summarise(walls)
    mean = wall["median_s"]

    loop_name = {"compiled": "compiled loop (libcosim_loop.so)", "python": "Python loop"}[ran]
    print(
        f"Python master, {loop_name}, fused 36 s scenario ({steps} steps of {exp.step_size} s), "
        f"strategy {args.strategy}, {args.runs} runs per pass, FMUs: {plant.name}, {controller.name}"
    )
    if ran != args.loop:
        print(f"note: the {args.loop} loop was asked for but the {ran} loop ran: {unavailable}")
    print(
        f"wall time per run: median {mean * 1e3:.1f} ms, mean {wall['mean_s'] * 1e3:.1f} ms, "
        f"min {wall['min_s'] * 1e3:.1f} ms, max {wall['max_s'] * 1e3:.1f} ms "
        f"({mean / steps * 1e6:.2f} us per step, {1 / mean:.2f} runs/s)"
    )
    figures: dict[str, Any] = {
        "strategy": args.strategy,
        "loop": ran,
        "steps": steps,
        "runs": args.runs,
        "wall": wall,
        "ms_per_run": mean * 1e3,
    }

    if ran != "python":
        print()
        print(
            "per-call breakdown: not measured for the compiled loop (it calls the FMUs from native code, "
            "where this script's timers cannot see the calls); run with --loop python for it"
        )
    else:
        # Pass 2: every FMI call timed.
        timer = CallTimer()
        with ClosedLoop(plant, controller, loop="python") as loop:
            blocks = instrument(loop, timer)
            time_runs(loop, args.strategy, warmup, timer)
            timed_walls, per_run, per_run_calls = time_runs(loop, args.strategy, seeds, timer)
        calls = {k: float(v) for k, v in median_by_key(per_run_calls).items()}
        inflation = timer_inflation()
        # The timers' own clock reads inside the sums, removed.
        seconds = {k: max(0.0, v - calls.get(k, 0.0) * inflation) for k, v in median_by_key(per_run).items()}
        fmi = sum(seconds.values())
        direct = sum(v for k, v in seconds.items() if not k.endswith("(FMPy)"))
        master = mean - fmi

        print(
            f"instrumented wall time per run: median {statistics.median(timed_walls) * 1e3:.1f} ms "
            f"({blocks} value blocks re-pointed; the timers' own {inflation * 1e9:.0f} ns per call are "
            "subtracted from the sums)"
        )
        print()
        print("FMI calls per run (median over runs; (FMPy): through FMPy's methods, else the C function directly)")
        print(f"{'role.call':<30} {'calls':>8} {'ms':>8} {'us/call':>8}")
        for key in sorted(seconds, key=lambda k: -seconds[k]):
            print(f"{key:<30} {calls[key]:>8.0f} {seconds[key] * 1e3:>8.2f} {seconds[key] / calls[key] * 1e6:>8.2f}")
        print(f"{'all FMI calls':<30} {sum(calls.values()):>8.0f} {fmi * 1e3:>8.2f}")
        print()
        print(
            f"split of the median {mean * 1e3:.1f} ms run: FMI calls {fmi * 1e3:.1f} ms ({fmi / mean:.0%}; "
            f"of which the loop's direct C calls {direct * 1e3:.1f} ms), master overhead {master * 1e3:.1f} ms "
            f"({master / mean:.0%})"
        )
        figures.update(
            {"fmi_s": seconds, "calls": calls, "master_overhead_s": master, "timer_inflation_per_call_s": inflation}
        )

    if args.json:
        args.json.write_text(json.dumps(figures, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
