#!/usr/bin/env python3
"""``python scripts/step_demo.py``: a PID heading step, its metrics and
``results/step_pid.png`` (:mod:`auvsim.step_demo`)."""

from auvsim.step_demo import main

if __name__ == "__main__":
    raise SystemExit(main())
