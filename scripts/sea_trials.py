#!/usr/bin/env python3
"""``python scripts/sea_trials.py --help``: the sea trials of Section 4.2 alone (:mod:`auvsim.cli.sea_trials`)."""

from auvsim.cli.sea_trials import main

if __name__ == "__main__":
    raise SystemExit(main())
