#!/usr/bin/env python3
"""``python scripts/reproduce_paper.py --help``: reproduce the paper (the first README command) (:mod:`auvsim.cli.reproduce_paper`)."""

from auvsim.cli.reproduce_paper import main

if __name__ == "__main__":
    raise SystemExit(main())
