#!/usr/bin/env python3
"""Build the SSP 1.0 packages of the AUV heading loop from the built FMUs.

Writes, by default into ``build/ssp/``:

``AuvHeadingLoop.ssp``
    ``SystemStructure.ssd`` (``interop/ssp/``): both FMUs as components, the
    two loop connections, the fused scenario's parameter sets
    (``resources/*_fused.ssv``, bound to the components) and a default
    experiment 0-36 s with the OSP fixed-step annotation (0.01 s).  The sea
    state is a start value (SS1); the 12 s / 24 s changes are the importer's
    business (``interop/fused_scenario.json``, a libcosim scenario).  Loads in
    libcosim (``CosimExecution.from_ssp_file``) and in FMPy.

``AuvHeadingLoop_SeaStateInput.ssp``
    The same, plus a top-level ``sea_state`` input connector wired to
    ``plant.sea_state`` and ``controller.sea_state``: the SSP way of exposing
    an external signal, and the only one ``fmpy.ssp.simulate_ssp`` drives
    (``input={"sea_state": f}``).  libcosim cannot load it: its SSP parser
    requires ``startElement`` and ``endElement`` on every connection.

Both archives are derived from the same checked-in sources; the FMUs are
copied in from ``build/fmu`` (or ``$AUV_FMU_DIR``, or ``--fmu-dir``) and never
committed.  Build the FMUs first with ``cargo run --release -p fmu-build``.

Usage::

    .venv/bin/auvsim-build-ssp [--fmu-dir DIR] [--out DIR]
"""

from __future__ import annotations

import argparse
import sys
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path

from . import INTEROP_DIR
from ..paths import (
    BUILD_COMMAND,
    CONTROLLER_MODEL_IDENTIFIER,
    PLANT_MODEL_IDENTIFIER,
    controller_fmu_path,
    fmu_dir,
    plant_fmu_path,
    repo_root,
)


#: Checked-in sources of the archives: ``SystemStructure.ssd`` and ``resources/*.ssv``.
SSP_SOURCE_DIR: Path = INTEROP_DIR / "ssp"

#: libcosim scenario with the sea-state changes of the fused scenario.
SCENARIO_FILE: Path = INTEROP_DIR / "fused_scenario.json"

#: The Open Simulation Platform configuration of the same system.
OSP_CONFIG: Path = INTEROP_DIR / "OspSystemStructure.xml"

#: Default output directory.
DEFAULT_OUT_DIR: Path = repo_root() / "build" / "ssp"

#: File names of the two archives.
SSP_NAME = "AuvHeadingLoop.ssp"
SSP_SEA_STATE_INPUT_NAME = "AuvHeadingLoop_SeaStateInput.ssp"

#: Component names in the SSD (and simulator names in the OSP configuration).
PLANT = "plant"
CONTROLLER = "controller"

#: Name of the top-level input connector of the SeaStateInput variant.
SEA_STATE_CONNECTOR = "sea_state"

NS = {
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
# libcosim reads the SSD with boost::property_tree and matches the literal
# prefixes "ssd:", "ssc:", "ssv:", "osp:": keep them when rewriting.
for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)


@dataclass(frozen=True)
class SspArchives:
    """Paths of the built archives."""

    loop: Path
    sea_state_input: Path


def _q(tag: str) -> str:
    """``"ssd:System"`` -> ``"{uri}System"``."""
    prefix, name = tag.split(":")
    return f"{{{NS[prefix]}}}{name}"


def read_source_ssd() -> bytes:
    """The checked-in ``SystemStructure.ssd``, unchanged."""
    return (SSP_SOURCE_DIR / "SystemStructure.ssd").read_bytes()


def sea_state_input_ssd(ssd: bytes) -> bytes:
    """Derive the SeaStateInput variant: a top-level ``sea_state`` input connector
    and the connections from it to ``sea_state`` of both components."""
    root = ET.fromstring(ssd)
    system = root.find("ssd:System", NS)
    if system is None:
        raise ValueError("SystemStructure.ssd has no ssd:System")
    if system.find("ssd:Connectors", NS) is not None:
        raise ValueError("the source SSD already has top-level connectors")

    def connector(parent: ET.Element, name: str) -> None:
        c = ET.SubElement(parent, _q("ssd:Connector"), {"name": name, "kind": "input"})
        ET.SubElement(c, _q("ssc:Integer"))

    # TSystem: Connectors come first (before Elements).
    top = ET.Element(_q("ssd:Connectors"))
    connector(top, SEA_STATE_CONNECTOR)
    system.insert(0, top)
    system.set("description", (system.get("description") or "") + "; sea_state is a top-level input")
    components = {c.get("name"): c for c in system.findall("ssd:Elements/ssd:Component", NS)}
    connections = system.find("ssd:Connections", NS)
    if connections is None:
        raise ValueError("SystemStructure.ssd has no ssd:Connections")
    for name in (PLANT, CONTROLLER):
        connectors = components[name].find("ssd:Connectors", NS)
        if connectors is None:
            raise ValueError(f"component {name} has no ssd:Connectors")
        connector(connectors, "sea_state")
        # No startElement: the start is a connector of the enclosing system.
        ET.SubElement(
            connections,
            _q("ssd:Connection"),
            {"startConnector": SEA_STATE_CONNECTOR, "endElement": name, "endConnector": "sea_state"},
        )
    ET.indent(root, space="  ")
    body = ET.tostring(root, encoding="unicode")
    note = (
        "<!-- Derived by auvsim.interop.system_files from interop/ssp/SystemStructure.ssd: plus a\n"
        "     top-level sea_state input connector wired to plant.sea_state and\n"
        "     controller.sea_state (for fmpy.ssp.simulate_ssp(..., input=...)). -->\n"
    )
    return ('<?xml version="1.0" encoding="UTF-8"?>\n' + note + body + "\n").encode("utf-8")


def _check_fmu(path: Path) -> Path:
    if not path.is_file():
        raise FileNotFoundError(f"FMU not found: {path}; build both FMUs first: {BUILD_COMMAND}")
    return path


def _write_archive(target: Path, ssd: bytes, fmus: dict[str, Path]) -> Path:
    """Zip ``ssd`` as ``SystemStructure.ssd`` with the parameter sets and the FMUs.

    Written to a temporary name and renamed, so a reader never sees half an archive.
    """
    target.parent.mkdir(parents=True, exist_ok=True)
    partial = target.with_name(target.name + ".partial")
    with zipfile.ZipFile(partial, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", ssd)
        for ssv in sorted((SSP_SOURCE_DIR / "resources").glob("*.ssv")):
            zf.write(ssv, f"resources/{ssv.name}")
        for name, fmu in fmus.items():
            zf.write(fmu, f"resources/{name}.fmu")
    partial.replace(target)
    return target


def build_ssp(out_dir: Path | None = None, fmu_directory: Path | None = None) -> SspArchives:
    """Build both archives into ``out_dir`` (default ``build/ssp``) from the FMUs in
    ``fmu_directory`` (default ``build/fmu`` or ``$AUV_FMU_DIR``)."""
    out = Path(out_dir) if out_dir is not None else DEFAULT_OUT_DIR
    directory = Path(fmu_directory) if fmu_directory is not None else fmu_dir()
    fmus = {
        PLANT_MODEL_IDENTIFIER: _check_fmu(plant_fmu_path(directory)),
        CONTROLLER_MODEL_IDENTIFIER: _check_fmu(controller_fmu_path(directory)),
    }
    ssd = read_source_ssd()
    return SspArchives(
        loop=_write_archive(out / SSP_NAME, ssd, fmus),
        sea_state_input=_write_archive(out / SSP_SEA_STATE_INPUT_NAME, sea_state_input_ssd(ssd), fmus),
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog=(
            f"Writes {SSP_NAME} (libcosim and FMPy; sea state changed by the importer, "
            f"see interop/fused_scenario.json) and {SSP_SEA_STATE_INPUT_NAME} (top-level "
            "sea_state input, for fmpy.ssp.simulate_ssp). Run them with .venv/bin/auvsim-run-interop."
        ),
    )
    parser.add_argument(
        "--fmu-dir",
        type=Path,
        default=None,
        help="directory of the built .fmu files (default: build/fmu or $AUV_FMU_DIR)",
    )
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT_DIR, help="output directory (default: build/ssp)")
    args = parser.parse_args(argv)
    try:
        archives = build_ssp(args.out, args.fmu_dir)
    except FileNotFoundError as exc:
        print(f"auvsim-build-ssp: {exc}", file=sys.stderr)
        return 1
    for path in (archives.loop, archives.sea_state_input):
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
