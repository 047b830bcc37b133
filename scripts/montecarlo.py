#!/usr/bin/env python3
"""``python scripts/montecarlo.py --help``: Monte Carlo campaigns (:mod:`auvsim.cli.montecarlo`)."""

from auvsim.cli.montecarlo import main

if __name__ == "__main__":
    raise SystemExit(main())
