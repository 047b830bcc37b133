"""FMI cross-check artifacts for the two FMUs, and the cross-check comparison rule.

For each FMU this writes, following the FMI Cross-Check rules
(github.com/modelica/fmi-cross-check, FMI-CROSS-CHECK-RULES.md, 9.1.4 and
Appendix B), into ``<out>/<Model>/``:

``<Model>_in.csv``
    time + every input of the FMU (a rudder schedule and the paper's sea-state
    schedule for the plant; a heading reference with a step and a 300 deg
    turn, a seeded heading signal and the sea state for the controller).
    Continuous inputs are linearly interpolated; a repeated time is a
    discontinuity.
``<Model>_ref.csv``
    time + at most 10 important outputs, simulated with FMPy from the two
    files above and nothing else (default parameters: the plant keeps its
    default ``seed`` and sensor noise, so the result is deterministic).
``<Model>_ref.opt``
    ``StartTime``, ``StopTime``, ``StepSize`` (the communication step and
    output interval), ``RelTol``.
``README.md``
    what the FMU is, how the reference was made, how to re-simulate it.

CSV format: comma separator, quoted names in the first line, unquoted C
floating-point literals (Python ``repr``: round-trip exact), time first and
increasing.  Each file stays far below the rules' 1 MB (below 100 KB).

The comparison (:func:`validate_result`) is the cross-check rule as FMPy
implements it (``fmpy.util.validate_signal``, used by
``fmpy.cross_check``), ported to numpy because scipy is not a dependency
here: the reference is resampled on 1000 points, a band of +-10 % of its
range is put around it, widened by the min/max over 20 of those points (2 %
of the time span), and a result passes if at most 10 % of its samples lie
outside the band.

Usage (from the repository root)::

    .venv/bin/auvsim-cross-check            # write interop/cross_check/<Model>/
    .venv/bin/auvsim-cross-check --check    # re-simulate, compare with the rule
    .venv/bin/auvsim-cross-check --out build/cross_check --layout
        # a complete cross-check tree fmus/2.0/cs/linux64/<tool>/<version>/<Model>/ including the .fmu
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..paths import repo_root
from . import INTEROP_DIR

#: Where the committed artifacts live: ``interop/cross_check/<Model>/``.
HERE = INTEROP_DIR / "cross_check"
REPO = repo_root()

#: Simulation settings written to every ``_ref.opt`` (the controller needs a
#: multiple of its 0.01 s sample period; 0.1 s keeps the CSVs small).
START_TIME = 0.0
STOP_TIME = 36.0
STEP_SIZE = 0.1
REL_TOL = 1e-4

#: The cross-check rule: band half-width as a fraction of the signal range,
#: horizontal width in resampled points, resampling points, allowed outliers.
BAND_FRACTION = 0.1
BAND_SAMPLES = 20
BAND_POINTS = 1000
MAX_OUTSIDE_FRACTION = 0.1

#: Sea-state schedule: calm for 2 s (so the plant's true heading leaves 0 without
#: wrapping to 2 pi), then the paper's 36 s run (Section 4.1): SS1, SS3, SS4.
SEA_STATE_SCHEDULE = ((0.0, 0), (2.0, 1), (12.0, 3), (24.0, 4))

#: Seed of the controller's synthetic heading signal (noise and phase).
HEADING_SIGNAL_SEED = 20240611


# ----------------------------------------------------------------- CSV and opt


def write_csv(path: Path, data: np.ndarray) -> None:
    """Write a structured array as a cross-check CSV (quoted header, repr numbers)."""
    names = data.dtype.names
    assert names is not None and names[0] == "time"
    lines = [",".join(f'"{n}"' for n in names)]
    kinds = [data.dtype[n].kind for n in names]
    for row in data:
        cells = []
        for value, kind in zip(row, kinds):
            if kind in "iub":
                cells.append(str(int(value)))
            else:
                cells.append(repr(float(value)))
        lines.append(",".join(cells))
    path.write_text("\n".join(lines) + "\n")


def read_csv(path: Path) -> np.ndarray:
    """Read a cross-check CSV into a structured float array (as ``fmpy.cross_check`` does)."""
    data = np.genfromtxt(path, delimiter=",", names=True, deletechars="", dtype=np.float64)
    time = data[data.dtype.names[0]]
    if data.size > 1 and np.any(np.diff(time) < 0):
        raise ValueError(f"{path}: time is not monotonically increasing")
    return data


def write_ref_opt(path: Path) -> None:
    path.write_text(
        f"StartTime, {START_TIME!r}\nStopTime, {STOP_TIME!r}\nStepSize, {STEP_SIZE!r}\nRelTol, {REL_TOL!r}\n"
    )


def read_ref_opt(path: Path) -> dict[str, float]:
    """Read a ``_ref.opt`` file (``Name, value`` lines); checks the required entries."""
    opts: dict[str, float] = {}
    for line in path.read_text().splitlines():
        parts = line.split(",")
        if len(parts) == 2:
            opts[parts[0].strip()] = float(parts[1])
    for key in ("StartTime", "StopTime", "StepSize", "RelTol"):
        if key not in opts:
            raise ValueError(f"{path}: missing {key}")
    return opts


# ---------------------------------------------------------------- the inputs


def _grid() -> np.ndarray:
    n = int(round((STOP_TIME - START_TIME) / STEP_SIZE))
    return np.round(START_TIME + np.arange(n + 1) * STEP_SIZE, 12)


def _sea_state(times: np.ndarray) -> np.ndarray:
    starts = np.array([t for t, _ in SEA_STATE_SCHEDULE])
    codes = np.array([c for _, c in SEA_STATE_SCHEDULE], dtype=np.int32)
    return codes[np.searchsorted(starts, times + 1e-9, side="right") - 1]


def plant_inputs() -> np.ndarray:
    """Rudder (rad): a zig-zag of ramps that keeps the heading clear of 0/360,
    and the sea-state schedule SS0 / SS1 / SS3 / SS4."""
    rudder_deg = [  # (time, deg): piecewise linear
        (0.0, 15.0),
        (8.0, 15.0),
        (9.0, -10.0),
        (16.0, -10.0),
        (17.0, 5.0),
        (26.0, 5.0),
        (27.0, -5.0),
        (33.0, -5.0),
        (34.0, 0.0),
        (36.0, 0.0),
    ]
    knots_t = np.array([t for t, _ in rudder_deg])
    knots_v = np.radians([v for _, v in rudder_deg])
    times = _grid()
    rudder = np.interp(times, knots_t, knots_v)
    data = np.zeros(len(times), dtype=[("time", np.float64), ("rudder_command", np.float64), ("sea_state", np.int32)])
    data["time"] = times
    data["rudder_command"] = rudder
    data["sea_state"] = _sea_state(times)
    return data


def controller_inputs() -> np.ndarray:
    """Heading reference 30 deg, an 8 deg step at 1 s, a turn to 300 deg at 18 s
    (across 0/360 the short way); the heading follows it with a 3 s lag, plus
    a wave-like sinusoid growing with the sea state and seeded sensor noise,
    wrapped to [0, 360) like a plant's output; sea state SS0 / SS1 / SS3 / SS4;
    no wave-height measurement (-1)."""
    rng = np.random.default_rng(HEADING_SIGNAL_SEED)
    times = _grid()
    segments = [(0.0, 30.0), (1.0, 38.0), (18.0, 300.0)]  # (from time, reference deg)
    reference = np.empty_like(times)
    heading = np.empty_like(times)
    previous = 30.0
    for i, (t0, ref) in enumerate(segments):
        t1 = segments[i + 1][0] if i + 1 < len(segments) else math.inf
        mask = (times >= t0 - 1e-9) & (times < t1 - 1e-9)
        reference[mask] = ref
        delta = (ref - previous + 180.0) % 360.0 - 180.0  # the short way round
        heading[mask] = previous + delta * (1.0 - np.exp(-(times[mask] - t0) / 3.0))
        previous = ref
    code = _sea_state(times)
    amplitude = np.choose(np.clip(code, 0, 4), [0.0, 0.1, 0.4, 1.0, 2.0])  # deg
    phase = rng.uniform(0.0, 2.0 * math.pi)
    heading += amplitude * np.sin(0.8 * times + phase) + rng.normal(0.0, 0.05, len(times))
    heading_rad = np.radians(heading) % (2.0 * math.pi)
    reference_rad = np.radians(reference)
    # A repeated time marks the reference step as a discontinuity.
    step = int(np.argmin(np.abs(times - 1.0)))
    rows = list(range(len(times)))
    rows.insert(step, step)
    data = np.zeros(
        len(rows),
        dtype=[
            ("time", np.float64),
            ("heading_reference", np.float64),
            ("heading_measured", np.float64),
            ("sea_state", np.int32),
            ("wave_height", np.float64),
        ],
    )
    data["time"] = times[rows]
    data["heading_reference"] = reference_rad[rows]
    data["heading_measured"] = heading_rad[rows]
    data["sea_state"] = code[rows]
    data["wave_height"] = -1.0
    data["heading_reference"][step] = np.radians(30.0)  # left-hand value of the step
    return data


@dataclass(frozen=True)
class Case:
    """One FMU's cross-check case."""

    model: str
    inputs: Callable[[], np.ndarray]
    outputs: tuple[str, ...]
    summary: str


CASES: dict[str, Case] = {
    "AuvHeadingPlant": Case(
        "AuvHeadingPlant",
        plant_inputs,
        (
            "heading",
            "heading_measured",
            "yaw_rate",
            "sway_velocity",
            "rudder_angle",
            "wave_yaw_moment",
            "significant_wave_height",
            "current_speed",
        ),
        "rudder zig-zag of ramps (+15, -10, +5, -5 deg) under the sea-state schedule "
        "SS0 0-2 s, then the paper's SS1 2-12 s, SS3 12-24 s, SS4 24-36 s; default parameters, so "
        "paper-mode waves, Gauss-Markov current and 0.05 deg sensor noise are on, all from the "
        "default seed 1. The default initial heading is 0: the rudder turns the vehicle to "
        "starboard from the start in calm water, so the true heading never wraps to 2 pi, and "
        "with seed 1 the noisy `heading_measured` stays above 0 too (a wrapped sample would "
        "widen that signal's comparison band to the whole [0, 2 pi))",
    ),
    "AuvHeadingController": Case(
        "AuvHeadingController",
        controller_inputs,
        (
            "rudder_command",
            "active_strategy",
            "heading_error",
            "disturbance_estimate",
            "sea_state_used",
            "switch_count",
            "cost_pid",
            "cost_adrc",
            "cost_foadrc",
        ),
        "open loop: heading reference 30 deg, an 8 deg step at 1 s and a turn to 300 deg at 18 s "
        "(across 0/360); a `heading_measured` input that follows it with a 3 s lag plus a wave-like "
        "sinusoid and seeded noise, wrapped to [0, 2 pi); sea state SS0 / SS1 / SS3 / SS4 as "
        "for the plant; default parameters (strategy 0: the hysteresis-switched fusion)",
    ),
}


# ----------------------------------------------------------------- simulation


def simulate(fmu: Path, inputs: np.ndarray, opts: dict[str, float], outputs: list[str]) -> np.ndarray:
    """Simulate ``fmu`` with FMPy from the input table and the ``_ref.opt`` settings only."""
    from fmpy import simulate_fmu

    return simulate_fmu(
        str(fmu),
        start_time=opts["StartTime"],
        stop_time=opts["StopTime"],
        output_interval=opts["StepSize"],
        relative_tolerance=opts["RelTol"],
        input=inputs,
        output=outputs,
    )


# ------------------------------------------------------------ the comparison


def _running(values: np.ndarray, size: int, fn: Callable) -> np.ndarray:
    """``scipy.ndimage.{minimum,maximum}_filter1d(values, size)`` (mode 'reflect', origin 0)."""
    left = size // 2
    right = size - 1 - left
    padded = np.concatenate([values[:left][::-1], values, values[len(values) - right :][::-1]])
    return fn(np.lib.stride_tricks.sliding_window_view(padded, size), axis=1)


def validate_signal(
    t: np.ndarray,
    y: np.ndarray,
    t_ref: np.ndarray,
    y_ref: np.ndarray,
    num: int = BAND_POINTS,
    dx: int = BAND_SAMPLES,
    dy: float = BAND_FRACTION,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Band around ``y_ref`` and the mask of ``y`` samples outside it (``fmpy.util.validate_signal``)."""
    t_ref = np.array(t_ref, dtype=np.float64)
    for i in range(1, len(t_ref)):  # strictly increasing (duplicate times)
        while t_ref[i - 1] >= t_ref[i]:
            t_ref[i] += 1e-13
    t_band = np.linspace(t_ref[0], t_ref[-1], num)
    y_band = np.interp(t_band, t_ref, np.asarray(y_ref, dtype=np.float64))
    lo, hi = float(np.min(y_band)), float(np.max(y_band))
    if lo == hi:
        w = 0.5 if lo == 0 else abs(lo) * dy
    else:
        w = (hi - lo) * dy
    y_min = _running(y_band, dx, np.min) - w
    y_max = _running(y_band, dx, np.max) + w
    y = np.asarray(y, dtype=np.float64)
    outside = (y < np.interp(t, t_band, y_min)) | (y > np.interp(t, t_band, y_max))
    outside &= (t > t_band[0]) & (t < t_band[-1])
    return t_band, y_min, y_max, outside


@dataclass(frozen=True)
class SignalCheck:
    name: str
    outside_fraction: float
    max_deviation: float  # max |y - y_ref| at common times
    signal_range: float

    @property
    def passed(self) -> bool:
        return self.outside_fraction <= MAX_OUTSIDE_FRACTION


def validate_result(result: np.ndarray, reference: np.ndarray) -> list[SignalCheck]:
    """Check every reference signal of ``result`` with the cross-check rule."""
    t = np.asarray(result["time"], dtype=np.float64)
    t_ref = np.asarray(reference["time"], dtype=np.float64)
    checks = []
    for name in reference.dtype.names[1:]:
        if name not in result.dtype.names:
            checks.append(SignalCheck(name, 1.0, math.inf, math.nan))
            continue
        y = np.asarray(result[name], dtype=np.float64)
        y_ref = np.asarray(reference[name], dtype=np.float64)
        _, _, _, outside = validate_signal(t, y, t_ref, y_ref)
        deviation = np.abs(np.interp(t_ref, t, y) - y_ref)
        checks.append(
            SignalCheck(
                name,
                float(np.count_nonzero(outside)) / len(outside),
                float(np.max(deviation)),
                float(np.ptp(y_ref)),
            )
        )
    return checks


# ---------------------------------------------------------------- generation


README_TEMPLATE = """# {model}: FMI cross-check files

Files in the layout of the FMI Cross-Check (github.com/modelica/fmi-cross-check,
`fmus/2.0/cs/linux64/<tool>/<version>/{model}/`), made by
`.venv/bin/auvsim-cross-check` (`auvsim.interop.cross_check`) with FMPy {fmpy_version} from the
FMU built by `cargo run --release -p fmu-build` (`build/fmu/{model}.fmu`,
GUID `{guid}`).

| file | content |
|---|---|
| `{model}_in.csv` | time + the inputs {inputs} ({n_in} rows; continuous inputs are interpolated linearly, a repeated time is a discontinuity) |
| `{model}_ref.csv` | time + the outputs {outputs} ({n_ref} rows) |
| `{model}_ref.opt` | StartTime {start}, StopTime {stop}, StepSize {step} (communication step and output interval), RelTol {rtol} |

Scenario: {summary}.

Units are SI as in the modelDescription (angles in rad). No parameter is set:
the reference is reproducible from these three files and the FMU alone.

Re-simulate and compare (the cross-check rule: at most 10 % of the samples
outside a band of +-10 % of the reference signal's range, widened over 2 % of
the time span):

```sh
.venv/bin/auvsim-cross-check --check
# or by hand:
.venv/bin/fmpy simulate build/fmu/{model}.fmu --input-file {model}_in.csv \\
    --start-time {start} --stop-time {stop} --output-interval {step} --output-file {model}_out.csv
```
"""


def generate_model(fmu: Path, case: Case, model_dir: Path, copy_fmu: bool = False) -> dict[str, Path]:
    """Write the four files of ``case`` (and the ``.fmu`` if ``copy_fmu``) into ``model_dir``."""
    import fmpy
    from fmpy import read_model_description

    model_dir.mkdir(parents=True, exist_ok=True)
    md = read_model_description(str(fmu))
    inputs = case.inputs()
    declared_inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    if list(inputs.dtype.names[1:]) != declared_inputs:
        raise ValueError(f"{case.model}: inputs {inputs.dtype.names[1:]} != declared {declared_inputs}")
    paths = {
        "in": model_dir / f"{case.model}_in.csv",
        "ref": model_dir / f"{case.model}_ref.csv",
        "opt": model_dir / f"{case.model}_ref.opt",
        "readme": model_dir / "README.md",
    }
    write_csv(paths["in"], inputs)
    write_ref_opt(paths["opt"])
    opts = read_ref_opt(paths["opt"])
    # Simulate from the files as written, exactly as an importer would.
    result = simulate(fmu, read_csv_as_input(paths["in"], md), opts, list(case.outputs))
    write_csv(paths["ref"], result)
    paths["readme"].write_text(
        README_TEMPLATE.format(
            model=case.model,
            fmpy_version=fmpy.__version__,
            guid=md.guid,
            inputs=", ".join(f"`{n}`" for n in inputs.dtype.names[1:]),
            outputs=", ".join(f"`{n}`" for n in case.outputs),
            n_in=len(inputs),
            n_ref=len(result),
            start=opts["StartTime"],
            stop=opts["StopTime"],
            step=opts["StepSize"],
            rtol=opts["RelTol"],
            summary=case.summary,
        )
    )
    if copy_fmu:
        paths["fmu"] = model_dir / f"{case.model}.fmu"
        shutil.copyfile(fmu, paths["fmu"])
    return paths


def read_csv_as_input(path: Path, model_description) -> np.ndarray:
    """Read an ``_in.csv`` with each column in its declared type (Integer inputs as int32)."""
    data = read_csv(path)
    types = {v.name: v.type for v in model_description.modelVariables}
    dtype = [("time", np.float64)] + [
        (n, np.int32 if types.get(n) in ("Integer", "Enumeration", "Boolean") else np.float64)
        for n in data.dtype.names[1:]
    ]
    out = np.zeros(data.shape, dtype=dtype)
    for n in data.dtype.names:
        out[n] = data[n]
    return out


def check_model(fmu: Path, model_dir: Path, model: str) -> list[SignalCheck]:
    """Re-simulate ``fmu`` from ``_in.csv`` and ``_ref.opt`` and compare with ``_ref.csv``."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu))
    opts = read_ref_opt(model_dir / f"{model}_ref.opt")
    reference = read_csv(model_dir / f"{model}_ref.csv")
    inputs_path = model_dir / f"{model}_in.csv"
    inputs = read_csv_as_input(inputs_path, md) if inputs_path.exists() else None
    result = simulate(fmu, inputs, opts, list(reference.dtype.names[1:]))
    if result["time"][-1] < opts["StopTime"] - 1e-9:
        raise AssertionError(f"{model}: the simulation stopped at {result['time'][-1]} s")
    return validate_result(result, reference)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--fmu-dir", type=Path, default=Path(os.environ.get("AUV_FMU_DIR", REPO / "build" / "fmu")))
    parser.add_argument(
        "--out", type=Path, default=HERE, help="where <Model>/ folders go (default: interop/cross_check)"
    )
    parser.add_argument(
        "--layout",
        action="store_true",
        help="full cross-check tree fmus/2.0/cs/linux64/<tool>/<version>/<Model>/ with the .fmu",
    )
    parser.add_argument("--check", action="store_true", help="re-simulate and compare instead of generating")
    parser.add_argument("models", nargs="*", default=list(CASES))
    args = parser.parse_args(argv)
    failed = False
    for model in args.models:
        case = CASES[model]
        fmu = args.fmu_dir / f"{model}.fmu"
        model_dir = args.out / model
        if args.layout:
            from fmpy import read_model_description

            md = read_model_description(str(fmu))
            tool, _, version = (md.generationTool or "unknown 0").partition(" ")
            model_dir = args.out / "fmus" / "2.0" / "cs" / "linux64" / tool / (version or "0") / model
        if args.check:
            for c in check_model(fmu, model_dir, model):
                failed |= not c.passed
                print(
                    f"{model}.{c.name}: {100 * c.outside_fraction:.1f} % outside the band, "
                    f"max |deviation| {c.max_deviation:.3g} (range {c.signal_range:.3g}) "
                    f"{'passed' if c.passed else 'FAILED'}"
                )
        else:
            paths = generate_model(fmu, case, model_dir, copy_fmu=args.layout)
            for p in paths.values():
                print(f"wrote {p} ({p.stat().st_size} bytes)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
