"""Command-line options shared by the campaign commands."""

from __future__ import annotations

import argparse

from auvsim.engine import MASTERS


def add_master_option(parser: argparse.ArgumentParser) -> None:
    """``--master engine|python``: the co-simulation master of every run."""
    parser.add_argument(
        "--master",
        choices=MASTERS,
        default=MASTERS[0],
        help="engine: the compiled co-simulation engine (default); python: the Python reference master, "
        "bit-identical and several times slower (also runs FMUs the engine cannot host, e.g. PythonFMU ones)",
    )
