#!/usr/bin/env python3
"""``python scripts/calibrate_wave_gain.py --help``: re-derive the wave-gain calibration (:mod:`auvsim.cli.calibrate_wave_gain`)."""

from auvsim.cli.calibrate_wave_gain import main

if __name__ == "__main__":
    raise SystemExit(main())
