"""What is inside each .fmu: the FMI 2.0 layout and a binary that depends on
system libraries only; the FMI 3.0 archive beside it with the checked-in FMI 3.0
description and the same binary."""

from __future__ import annotations

import os
import re
import subprocess
import zipfile
from pathlib import Path

import pytest

from auvsim.paths import repo_root

#: Libraries every Linux process has; anything else would have to ship in the FMU.
SYSTEM_LIBRARIES = {
    "linux-vdso.so.1",
    "libc.so.6",
    "libm.so.6",
    "libgcc_s.so.1",
    "libpthread.so.0",
    "libdl.so.2",
    "ld-linux-x86-64.so.2",
}


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
def test_archive_layout_and_system_only_dependencies(
    which: str, request: pytest.FixtureRequest, tmp_path: Path
) -> None:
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


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
def test_fmi3_archive_beside_the_fmi2_one(which: str, request: pytest.FixtureRequest) -> None:
    """``<id>-fmi3.fmu``: the checked-in FMI 3.0 description and documentation, and
    the FMI 2.0 archive's binary under the FMI 3.0 platform name."""
    fmu: Path = request.getfixturevalue(which)
    identifier = fmu.stem
    fmi3 = fmu.with_name(f"{identifier}-fmi3.fmu")
    assert fmi3.is_file(), f"{fmi3} missing: fmu-build writes it beside {fmu.name}"
    checked_in = repo_root() / "modelDescription" / "fmi3"
    with zipfile.ZipFile(fmi3) as archive, zipfile.ZipFile(fmu) as fmi2_archive:
        linux = f"binaries/x86_64-linux/{identifier}.so"
        names = set(archive.namelist())
        assert {"modelDescription.xml", linux, "documentation/index.html"} <= names, names
        assert all(not n.startswith("binaries/") or "/x86_64-" in n for n in names), names
        assert archive.read("modelDescription.xml") == (checked_in / f"{identifier}.xml").read_bytes()
        assert archive.read("documentation/index.html") == (checked_in / f"{identifier}.html").read_bytes()
        assert archive.read(linux) == fmi2_archive.read(f"binaries/linux64/{identifier}.so")


#: Set by scripts/test-platforms.sh for the portable release FMUs (fmu-build --platforms linux64,win64).
PORTABLE = os.environ.get("AUV_PORTABLE_FMUS") == "1"

#: The oldest glibc the portable linux64 binaries load on.
OLDEST_GLIBC = (2, 17)

#: Windows system DLLs (Windows 10 and later; bcryptprimitives.dll is where the
#: Rust standard library takes its random seed from since Windows 10).
WINDOWS_SYSTEM_DLLS = {
    "kernel32.dll",
    "msvcrt.dll",
    "ntdll.dll",
    "userenv.dll",
    "ws2_32.dll",
    "api-ms-win-core-synch-l1-2-0.dll",
    "bcryptprimitives.dll",
}

#: The 34 functions of the FMI 2.0 co-simulation API and the 75 of fmi3Functions.h, and nothing else.
FMI2_FUNCTION_COUNT = 34
FMI3_FUNCTION_COUNT = 75


def _glibc_versions(binary: Path) -> set[tuple[int, int]]:
    dynamic = subprocess.run(["objdump", "-T", str(binary)], capture_output=True, text=True, check=True).stdout
    return {(int(major), int(minor)) for major, minor in re.findall(r"GLIBC_(\d+)\.(\d+)", dynamic)}


@pytest.mark.skipif(not PORTABLE, reason="the portable release FMUs are tested by scripts/test-platforms.sh")
@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
def test_portable_archive_has_both_platforms(which: str, request: pytest.FixtureRequest, tmp_path: Path) -> None:
    """linux64 needs no glibc newer than 2.17; win64 imports Windows system DLLs only
    and exports exactly the FMI 2.0 and FMI 3.0 co-simulation functions."""
    fmu: Path = request.getfixturevalue(which)
    identifier = fmu.stem
    linux, windows = f"binaries/linux64/{identifier}.so", f"binaries/win64/{identifier}.dll"
    with zipfile.ZipFile(fmu) as archive:
        assert {linux, windows} <= set(archive.namelist())
        archive.extract(linux, tmp_path)
        archive.extract(windows, tmp_path)
    versions = _glibc_versions(tmp_path / linux)
    assert versions and max(versions) <= OLDEST_GLIBC, f"{identifier}: needs GLIBC_{max(versions)}"

    pe = subprocess.run(
        ["x86_64-w64-mingw32-objdump", "-p", str(tmp_path / windows)], capture_output=True, text=True, check=True
    ).stdout
    imports = {name.lower() for name in re.findall(r"DLL Name: (\S+)", pe)}
    assert imports <= WINDOWS_SYSTEM_DLLS, f"{identifier}: non-system imports {imports - WINDOWS_SYSTEM_DLLS}"
    export_table = pe.split("[Ordinal/Name Pointer] Table", 1)[1].split("\n\n", 1)[0]
    exports = set(re.findall(r"^\s*\[\s*\d+\] (\w+)$", export_table, re.MULTILINE))
    fmi2 = {e for e in exports if e.startswith("fmi2")}
    fmi3 = {e for e in exports if e.startswith("fmi3")}
    assert (len(fmi2), len(fmi3)) == (FMI2_FUNCTION_COUNT, FMI3_FUNCTION_COUNT) and exports == fmi2 | fmi3, exports
