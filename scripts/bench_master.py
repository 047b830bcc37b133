#!/usr/bin/env python3
"""``python scripts/bench_master.py --help``: the Python master benchmark (:mod:`auvsim.cli.bench_master`)."""

from auvsim.cli.bench_master import main

if __name__ == "__main__":
    raise SystemExit(main())
