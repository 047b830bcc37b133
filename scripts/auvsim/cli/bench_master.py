"""Benchmark of the two co-simulation masters on the fused 36 s scenario.

``python scripts/bench_master.py [--runs N] [--strategy fusion] [--cpu K] [--breakdown] [--json PATH]``

Times ``run(experiment(Case("fused", strategy), seed))`` (3600 communication
steps of 0.01 s, both FMUs loaded once, ``fmi2Reset`` between runs, as the
campaign workers do) in one process pinned to one core, in interleaved
rounds of three runs of one seed each (every other round in reverse order):

1. the Python master (:class:`auvsim.cosim.ClosedLoop`, the reference);
2. the compiled engine (:class:`auvsim.engine.EngineLoop`);
3. the engine again, timing every FMI call it makes (the sum of the time
   inside the calls is the FMUs' own cost of the run): the engine's cost is
   that run's wall time over its FMUs' time.

It prints the figures and the two targets: the engine's run within 1.5 x its
FMUs' time, and at least 5 x the Python master's throughput (the median of
the rounds' Python/engine ratios: on a machine whose speed drifts, runs
minutes apart are not comparable, runs of one round are). With
``--breakdown`` a further pass splits the Python master's run into its FMI
calls (through ctypes and FMPy) and its own overhead, with every call
wrapped in a ``perf_counter`` accumulator (the timers' cost is measured and
subtracted).
"""

from __future__ import annotations

import argparse
import json
import os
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
from auvsim.engine import EngineLoop
from auvsim.paths import controller_fmu_path, plant_fmu_path
from auvsim.slave import ValueBlock

#: Targets: the engine's run over its FMUs' time, and its speed-up over the Python master.
MAX_ENGINE_OVERHEAD: float = 1.5
MIN_SPEED_UP: float = 5.0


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
    loop: ClosedLoop | EngineLoop, strategy: str, seeds: Sequence[int], timer: CallTimer | None = None
) -> tuple[list[float], list[dict[str, float]], list[dict[str, int]]]:
    """Wall seconds of each run and, with a timer, its per-key seconds and
    calls (an engine that measures reports its FMI time as ``fmu``)."""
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
        elif isinstance(loop, EngineLoop) and loop.measure:
            seconds.append({"fmu": loop.last_fmu_seconds})
            calls.append({"fmu": loop.last_calls})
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


def python_breakdown(
    plant: Path, controller: Path, strategy: str, seeds: Sequence[int], warmup: Sequence[int], mean: float
) -> dict[str, Any]:
    """Pass 4: the Python master's run split into its FMI calls and its own overhead."""
    timer = CallTimer()
    with ClosedLoop(plant, controller) as loop:
        blocks = instrument(loop, timer)
        time_runs(loop, strategy, warmup, timer)
        timed_walls, per_run, per_run_calls = time_runs(loop, strategy, seeds, timer)
    calls = {k: float(v) for k, v in median_by_key(per_run_calls).items()}
    inflation = timer_inflation()
    # The timers' own clock reads inside the sums, removed.
    seconds = {k: max(0.0, v - calls.get(k, 0.0) * inflation) for k, v in median_by_key(per_run).items()}
    fmi = sum(seconds.values())
    direct = sum(v for k, v in seconds.items() if not k.endswith("(FMPy)"))
    master = mean - fmi
    print()
    print(
        f"Python master, instrumented: median {statistics.median(timed_walls) * 1e3:.1f} ms per run "
        f"({blocks} value blocks re-pointed; the timers' own {inflation * 1e9:.0f} ns per call are "
        "subtracted from the sums)"
    )
    print("FMI calls per run (median over runs; (FMPy): through FMPy's methods, else the C function directly)")
    print(f"{'role.call':<30} {'calls':>8} {'ms':>8} {'us/call':>8}")
    for key in sorted(seconds, key=lambda k: -seconds[k]):
        print(f"{key:<30} {calls[key]:>8.0f} {seconds[key] * 1e3:>8.2f} {seconds[key] / calls[key] * 1e6:>8.2f}")
    print(f"{'all FMI calls':<30} {sum(calls.values()):>8.0f} {fmi * 1e3:>8.2f}")
    print(
        f"split of the median {mean * 1e3:.1f} ms run: FMI calls {fmi * 1e3:.1f} ms ({fmi / mean:.0%}; "
        f"of which the loop's direct C calls {direct * 1e3:.1f} ms), master overhead {master * 1e3:.1f} ms "
        f"({master / mean:.0%})"
    )
    return {"fmi_s": seconds, "calls": calls, "master_overhead_s": master, "timer_inflation_per_call_s": inflation}


def pin_to_one_core(cpu: int | None) -> int | None:
    """Pin this process to core `cpu` (default: the last one it may use); None where unsupported."""
    if not hasattr(os, "sched_setaffinity"):
        return None
    allowed = sorted(os.sched_getaffinity(0))
    chosen = cpu if cpu is not None else allowed[-1]
    os.sched_setaffinity(0, {chosen})
    return chosen


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__.splitlines()[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="\n".join(__doc__.splitlines()[2:]),
    )
    parser.add_argument("--runs", type=int, default=20, help="rounds, one run of each master per round (default 20)")
    parser.add_argument("--warmup", type=int, default=2, help="untimed runs first (default 2)")
    parser.add_argument(
        "--strategy",
        default="fusion",
        choices=strategies.ALL,
        help="controller strategy of the fused scenario (default fusion)",
    )
    parser.add_argument("--cpu", type=int, default=None, help="the core to run on (default: the last allowed one)")
    parser.add_argument("--plant-fmu", type=Path, default=None, help="default build/fmu/AuvHeadingPlant.fmu")
    parser.add_argument("--controller-fmu", type=Path, default=None, help="default build/fmu/AuvHeadingController.fmu")
    parser.add_argument("--breakdown", action="store_true", help="also split the Python master's run into FMI calls")
    parser.add_argument("--json", type=Path, default=None, help="also write the figures as JSON")
    args = parser.parse_args(argv)

    plant = args.plant_fmu or plant_fmu_path()
    controller = args.controller_fmu or controller_fmu_path()
    for path in (plant, controller):
        if not path.is_file():
            print(f"FMU not found: {path} (build with: cargo run --release -p fmu-build)", file=sys.stderr)
            return 2
    cpu = pin_to_one_core(args.cpu)
    exp = experiment(Case("fused", args.strategy), 1)
    steps = exp.n_steps()
    seeds = list(range(1, args.runs + 1))
    warmup = range(1000, 1000 + args.warmup)

    # Interleaved rounds (Python master, engine, engine timing its calls, for
    # one seed each; every other round in the reverse order, so neither master
    # always follows the other): a machine whose speed drifts during the
    # benchmark slows both masters alike instead of one pass, and the speed-up
    # is the median of the rounds' own ratios.
    python_walls: list[float] = []
    engine_walls: list[float] = []
    measured_walls: list[float] = []
    measured: list[dict[str, float]] = []
    measured_calls: list[dict[str, int]] = []
    with ClosedLoop(plant, controller) as loop, EngineLoop(plant, controller) as engine:
        time_runs(loop, args.strategy, warmup)
        for measure in (True, False):  # both engine modes warm
            engine.measure = measure
            time_runs(engine, args.strategy, warmup)
        for k, seed in enumerate(seeds):
            for role in ("python", "engine", "measured") if k % 2 == 0 else ("measured", "engine", "python"):
                if role == "python":
                    python_walls += time_runs(loop, args.strategy, [seed])[0]
                    continue
                engine.measure = role == "measured"
                walls, seconds, calls_made = time_runs(engine, args.strategy, [seed])
                if role == "engine":
                    engine_walls += walls
                else:
                    measured_walls += walls
                    measured += seconds
                    measured_calls += calls_made
    python, engine_wall = summarise(python_walls), summarise(engine_walls)
    # The engine's cost in each measured run: its wall time over its FMUs' time.
    overheads = [wall / run["fmu"] for wall, run in zip(measured_walls, measured)]
    overhead = statistics.median(overheads)
    fmu_ms = statistics.median(run["fmu"] for run in measured) * 1e3
    round_ratios = [p / e for p, e in zip(python_walls, engine_walls)]
    speed_up = statistics.median(round_ratios)

    core = f"core {cpu}" if cpu is not None else "unpinned"
    print(
        f"Fused 36 s scenario ({steps} steps of {exp.step_size} s), strategy {args.strategy}, "
        f"{args.runs} interleaved rounds, one process on {core}, FMUs: {plant.name}, {controller.name}"
    )
    print(f"{'master':<32} {'median ms':>10} {'min ms':>8} {'max ms':>8} {'runs/s':>8}")
    for name, w in (("Python master (reference)", python), ("engine", engine_wall)):
        print(
            f"{name:<32} {w['median_s'] * 1e3:>10.2f} {w['min_s'] * 1e3:>8.2f} {w['max_s'] * 1e3:>8.2f} "
            f"{1 / w['median_s']:>8.1f}"
        )
    measured_wall = statistics.median(measured_walls) * 1e3
    calls = statistics.median(run["fmu"] for run in measured_calls)
    print(
        f"engine, FMI calls timed: run {measured_wall:.2f} ms, inside the {calls:.0f} FMI calls {fmu_ms:.2f} ms: "
        f"the run costs {overhead:.2f} x its FMUs' time (target <= {MAX_ENGINE_OVERHEAD}: "
        f"{'met' if overhead <= MAX_ENGINE_OVERHEAD else 'NOT met'})"
    )
    quartiles = statistics.quantiles(round_ratios, n=4) if len(round_ratios) > 1 else [speed_up] * 3
    print(
        f"engine throughput: {speed_up:.1f} x the Python master's, median of the rounds' ratios "
        f"(quartiles {quartiles[0]:.1f}-{quartiles[2]:.1f}; ratio of the medians "
        f"{python['median_s'] / engine_wall['median_s']:.1f}) (target >= {MIN_SPEED_UP}: "
        f"{'met' if speed_up >= MIN_SPEED_UP else 'NOT met'})"
    )
    figures: dict[str, Any] = {
        "strategy": args.strategy,
        "steps": steps,
        "runs": args.runs,
        "cpu": cpu,
        "python_master": python,
        "engine": engine_wall,
        "engine_measured_ms": measured_wall,
        "engine_fmu_ms": fmu_ms,
        "engine_fmi_calls": calls,
        "engine_over_fmu_time": overhead,
        "speed_up": speed_up,
        "speed_up_per_round": round_ratios,
    }
    if args.breakdown:
        figures["python_breakdown"] = python_breakdown(
            plant, controller, args.strategy, seeds, warmup, python["median_s"]
        )
    if args.json:
        args.json.write_text(json.dumps(figures, indent=2))
    return 0
