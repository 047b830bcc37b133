"""Shared fixtures: the built FMUs (never skipped), and the two test tiers.

The FMUs are looked up in ``build/fmu`` (or ``$AUV_FMU_DIR``).  If one is
missing the depending tests FAIL with the command that builds them: a green
run must mean the FMUs were exercised.  The same holds for the FMI 3.0
archives the packager writes beside them (``<id>-fmi3.fmu``, fixtures
``plant_fmu3``, ``controller_fmu3``, ``fmu3_pair``).

Tiers: every test that asks for an FMU fixture (directly or through another
fixture) is marked ``fmu``; the rest are the fast tier, which needs no FMU
(``pytest -m "not fmu"``, a few seconds). ``pytest -m fmu`` runs the FMU tier.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from auvsim.paths import (
    BUILD_COMMAND,
    controller_fmu_fmi3,
    controller_fmu_path,
    plant_fmu_fmi3,
    plant_fmu_path,
    repo_root,
)

#: The second vendor's plant: a pythonfmu Nomoto model (interop/plant_swap/).
NOMOTO_SOURCE = repo_root() / "interop" / "plant_swap" / "NomotoHeadingPlant.py"


#: The fixtures that hand out a built FMU: a test using any of them is in the FMU tier.
FMU_FIXTURES: frozenset[str] = frozenset(
    {"plant_fmu", "controller_fmu", "fmu_pair", "nomoto_fmu", "plant_fmu3", "controller_fmu3", "fmu3_pair"}
)


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "fmu: needs the built FMUs (the FMU tier; the rest is the fast tier)")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        # Also a fixture named by a parameter and fetched with request.getfixturevalue.
        params = getattr(getattr(item, "callspec", None), "params", {})
        wanted = set(getattr(item, "fixturenames", ())) | {v for v in params.values() if isinstance(v, str)}
        if FMU_FIXTURES.intersection(wanted):
            item.add_marker(pytest.mark.fmu)


def _require(path: Path) -> Path:
    if not path.is_file():
        pytest.fail(
            f"FMU not found: {path}\nBuild both FMUs first, from the repository root:\n    {BUILD_COMMAND}",
            pytrace=False,
        )
    return path


@pytest.fixture(scope="session")
def plant_fmu() -> Path:
    """Path of the built ``AuvHeadingPlant.fmu``."""
    return _require(plant_fmu_path())


@pytest.fixture(scope="session")
def controller_fmu() -> Path:
    """Path of the built ``AuvHeadingController.fmu``."""
    return _require(controller_fmu_path())


@pytest.fixture(scope="session")
def fmu_pair(plant_fmu: Path, controller_fmu: Path) -> tuple[Path, Path]:
    """``(plant, controller)`` paths, for the closed-loop tests."""
    return plant_fmu, controller_fmu


@pytest.fixture(scope="session")
def plant_fmu3() -> Path:
    """Path of the built FMI 3.0 ``AuvHeadingPlant-fmi3.fmu``."""
    return _require(plant_fmu_fmi3())


@pytest.fixture(scope="session")
def controller_fmu3() -> Path:
    """Path of the built FMI 3.0 ``AuvHeadingController-fmi3.fmu``."""
    return _require(controller_fmu_fmi3())


@pytest.fixture(scope="session")
def fmu3_pair(plant_fmu3: Path, controller_fmu3: Path) -> tuple[Path, Path]:
    """``(plant, controller)`` paths of the FMI 3.0 archives, for the closed-loop tests."""
    return plant_fmu3, controller_fmu3


@pytest.fixture(scope="session")
def nomoto_fmu() -> Path:
    """Build the pythonfmu plant into build/plant_swap/ (atomically: concurrent sessions are safe).

    One copy per test session: a second copy of the pythonfmu binary loaded
    into the same process (it hooks into the running interpreter) is the
    suspect of a heap corruption seen once at interpreter exit."""
    out_dir = repo_root() / "build" / "plant_swap"
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / "NomotoHeadingPlant.fmu"
    with tempfile.TemporaryDirectory(dir=out_dir, prefix="build-") as tmp:
        proc = subprocess.run(
            [sys.executable, "-m", "pythonfmu", "build", "-f", str(NOMOTO_SOURCE), "-d", tmp],
            capture_output=True,
            text=True,
            timeout=120,
        )
        built = Path(tmp) / "NomotoHeadingPlant.fmu"
        if proc.returncode != 0 or not built.is_file():
            pytest.fail(f"pythonfmu build failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}", pytrace=False)
        os.replace(built, target)
    return target
