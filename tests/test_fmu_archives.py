"""What is inside each .fmu: the FMI 2.0 layout and a binary that depends on
system libraries only."""

from __future__ import annotations

import re
import subprocess
import zipfile
from pathlib import Path

import pytest

#: Libraries every Linux process has; anything else would have to ship in the FMU.
SYSTEM_LIBRARIES = {"linux-vdso.so.1", "libc.so.6", "libm.so.6", "libgcc_s.so.1",
                    "libpthread.so.0", "libdl.so.2", "ld-linux-x86-64.so.2"}


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
def test_archive_layout_and_system_only_dependencies(which: str, request: pytest.FixtureRequest, tmp_path: Path) -> None:
    fmu: Path = request.getfixturevalue(which)
    identifier = fmu.stem
    with zipfile.ZipFile(fmu) as archive:
        names = set(archive.namelist())
        binary = f"binaries/linux64/{identifier}.so"
        assert {"modelDescription.xml", binary, "documentation/index.html"} <= names, names
        archive.extract(binary, tmp_path)
    ldd = subprocess.run(["ldd", str(tmp_path / binary)], capture_output=True, text=True, check=True).stdout
    libraries = {re.split(r"\s", line.strip())[0].rsplit("/", 1)[-1] for line in ldd.splitlines() if line.strip()}
    assert libraries <= SYSTEM_LIBRARIES, f"{identifier}: non-system dependencies {libraries - SYSTEM_LIBRARIES}"
