"""Well-known locations of the repository: its root, the built FMUs, the results.

Every path is derived from this file's location, so the scripts work from any
current working directory.  ``AUV_FMU_DIR`` and ``AUV_RESULTS_DIR`` override the
defaults (useful in CI, or to test FMUs built elsewhere); the compiled
co-simulation loop is looked up in cargo's target directory
(``CARGO_TARGET_DIR`` if set, as cargo does).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

#: The command that builds and packages both FMUs into :func:`fmu_dir`.
BUILD_COMMAND: str = "cargo run --release -p fmu-build"

#: The command that builds the compiled co-simulation loop (:func:`cosim_loop_library_path`).
COSIM_LOOP_BUILD_COMMAND: str = "cargo build --release -p cosim-loop"

#: modelIdentifier (and file stem) of the plant FMU.
PLANT_MODEL_IDENTIFIER: str = "AuvHeadingPlant"

#: modelIdentifier (and file stem) of the controller FMU.
CONTROLLER_MODEL_IDENTIFIER: str = "AuvHeadingController"


def repo_root() -> Path:
    """Return the repository root (the directory holding ``scripts/``)."""
    return Path(__file__).resolve().parents[2]


def fmu_dir() -> Path:
    """Return the directory of the built ``.fmu`` files (default ``build/fmu``)."""
    override = os.environ.get("AUV_FMU_DIR")
    return Path(override).resolve() if override else repo_root() / "build" / "fmu"


def plant_fmu_path(directory: Path | None = None) -> Path:
    """Return the path of ``AuvHeadingPlant.fmu`` in ``directory`` (default :func:`fmu_dir`)."""
    return (directory or fmu_dir()) / f"{PLANT_MODEL_IDENTIFIER}.fmu"


def controller_fmu_path(directory: Path | None = None) -> Path:
    """Return the path of ``AuvHeadingController.fmu`` in ``directory`` (default :func:`fmu_dir`)."""
    return (directory or fmu_dir()) / f"{CONTROLLER_MODEL_IDENTIFIER}.fmu"


def plant_fmu_fmi3(directory: Path | None = None) -> Path:
    """Return the path of the FMI 3.0 ``AuvHeadingPlant-fmi3.fmu`` in ``directory`` (default :func:`fmu_dir`)."""
    return (directory or fmu_dir()) / f"{PLANT_MODEL_IDENTIFIER}-fmi3.fmu"


def controller_fmu_fmi3(directory: Path | None = None) -> Path:
    """Return the path of the FMI 3.0 ``AuvHeadingController-fmi3.fmu`` in ``directory`` (default :func:`fmu_dir`)."""
    return (directory or fmu_dir()) / f"{CONTROLLER_MODEL_IDENTIFIER}-fmi3.fmu"


def cargo_target_dir() -> Path:
    """Return cargo's target directory: ``$CARGO_TARGET_DIR`` (relative to the
    current directory, as cargo reads it) or ``target/`` in the repository."""
    override = os.environ.get("CARGO_TARGET_DIR")
    return Path(override).resolve() if override else repo_root() / "target"


def cosim_loop_library_path() -> Path:
    """Return the path of the compiled co-simulation loop built by
    :data:`COSIM_LOOP_BUILD_COMMAND` (``target/release/libcosim_loop.so`` on Linux)."""
    if sys.platform == "win32":
        name = "cosim_loop.dll"
    elif sys.platform == "darwin":
        name = "libcosim_loop.dylib"
    else:
        name = "libcosim_loop.so"
    return cargo_target_dir() / "release" / name


def results_dir(create: bool = False) -> Path:
    """Return the directory for figures and tables (default ``results/``).

    Parameters:
        create: create the directory (and its parents) if it does not exist.
    """
    override = os.environ.get("AUV_RESULTS_DIR")
    path = Path(override).resolve() if override else repo_root() / "results"
    if create:
        path.mkdir(parents=True, exist_ok=True)
    return path
