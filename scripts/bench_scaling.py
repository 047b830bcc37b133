#!/usr/bin/env python3
"""``python scripts/bench_scaling.py --help``: how far this machine scales FMU-bound runs to two cores (:mod:`auvsim.cli.bench_scaling`)."""

from auvsim.cli.bench_scaling import main

if __name__ == "__main__":
    raise SystemExit(main())
