"""Check a plant-swap connection map against a vendor FMU, and optionally
co-simulate it with the controller (a command line over
:mod:`auvsim.connection_map` and :mod:`auvsim.cosim`)::

    python -m auvsim.check_connection_map MAP.json PLANT.fmu
    python -m auvsim.check_connection_map MAP.json PLANT.fmu --run --initial-deg 0 --reference-deg 300
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np
from fmpy import read_model_description

from .angles import heading_error_deg
from .connection_map import ConnectionMapError, load_connection_map
from .cosim import Experiment, simulate_closed_loop


def main(argv: list[str] | None = None) -> int:
    """``python -m auvsim.check_connection_map MAP PLANT.fmu [--run]``: check a map against an FMU."""
    parser = argparse.ArgumentParser(description=main.__doc__)
    parser.add_argument("map", help="connection map file (.json or .toml)")
    parser.add_argument("fmu", help="plant FMU (.fmu or extracted directory)")
    parser.add_argument("--run", action="store_true", help="co-simulate with the controller FMU")
    parser.add_argument("--controller", help="controller FMU (default build/fmu/AuvHeadingController.fmu)")
    parser.add_argument("--initial-deg", type=float, default=0.0, help="initial heading (deg)")
    parser.add_argument("--reference-deg", type=float, default=8.0, help="heading reference from t = 0 (deg)")
    parser.add_argument("--stop-time", type=float, default=60.0)
    parser.add_argument(
        "--strategy", type=int, default=0, help="controller strategy (0 fusion, 1 PID, 2 ADRC, 3 FOADRC)"
    )
    args = parser.parse_args(argv)
    try:
        cmap = load_connection_map(args.map)
        md = read_model_description(args.fmu)
        identifier = md.coSimulation.modelIdentifier if md.coSimulation else md.modelName
        cmap.check({v.name: v for v in md.modelVariables}, identifier)
    except ConnectionMapError as exc:
        print(exc, file=sys.stderr)
        return 1
    for role, s in [*cmap.inputs.items(), *cmap.outputs.items()]:
        conv = f", {s.convention.label(s.unit)}" if s.convention else ""
        print(f"{role:18s} -> {s.variable} (vendor = {s.scale:.10g} * canonical + {s.offset:.10g}{conv})")
    print("OK")
    if args.run:
        experiment = Experiment(
            stop_time=args.stop_time,
            reference=math.radians(args.reference_deg),
            plant_parameters={"initial_heading": math.radians(args.initial_deg)},
            controller_parameters={"strategy": args.strategy},
        )
        result = simulate_closed_loop(experiment, args.fmu, args.controller, connection_map=args.map)
        error = heading_error_deg(result.reference, result.heading)
        late = result.time >= 0.5 * args.stop_time
        print(
            f"final heading {math.degrees(float(result.heading[-1])):.4f} deg, "
            f"peak |error| over the second half {np.abs(error[late]).max():.4g} deg"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
