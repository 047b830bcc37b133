"""The closed loop as an SSP 1.0 package and an OSP configuration, run by two
independent importers (FMPy's SSP master, libcosim with FMI Library) and
compared with our master on the paper's fused scenario.

The archives are built from ``interop/`` and the built FMUs into
``build/ssp/``.  Coupling of each tool and the tolerances:
``auvsim.interop.importers`` (module docstring).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest

from auvsim import paper
from auvsim.interop import importers, system_files

PID, ADRC, FOADRC = 1, 2, 3
STEP = importers.STEP_SIZE


@pytest.fixture(scope="module")
def archives(fmu_pair: tuple[Path, Path]) -> system_files.SspArchives:
    """Both .ssp files, built into build/ssp from the FMUs under test."""
    return system_files.build_ssp(fmu_directory=fmu_pair[0].parent)


@pytest.fixture(scope="module")
def master(fmu_pair: tuple[Path, Path]) -> importers.Trace:
    return importers.run_master()


def assert_fused_switching(
    trace: importers.Trace, master: importers.Trace, tolerance: float = importers.SWITCH_TIME_TOLERANCE
) -> None:
    """Exactly two switches, PID -> ADRC after 12 s and ADRC -> FOADRC after 24 s,
    within `tolerance` of the master's samples."""
    got = importers.switches(trace)
    assert [(s.before, s.after) for s in got] == [(PID, ADRC), (ADRC, FOADRC)], got
    assert 12.0 < got[0].time <= 12.0 + 1.0 and 24.0 < got[1].time <= 24.0 + 1.0, got
    for s, m in zip(got, importers.switches(master), strict=True):
        assert abs(s.time - m.time) <= tolerance, (s, m)
    assert int(trace["controller.switch_count"][-1]) == 2
    t = trace.time
    assert np.all(trace["controller.active_strategy"][t < 12.0] == PID)


def test_archives_hold_the_loop_and_validate(archives: system_files.SspArchives, fmu_pair) -> None:
    from fmpy.ssp.ssd import read_ssd

    plant, controller = fmu_pair
    for path in (archives.loop, archives.sea_state_input):
        assert path.parent == system_files.DEFAULT_OUT_DIR
        with zipfile.ZipFile(path) as zf:
            names = set(zf.namelist())
            assert {
                "SystemStructure.ssd",
                "resources/plant_fused.ssv",
                "resources/controller_fused.ssv",
                "resources/AuvHeadingPlant.fmu",
                "resources/AuvHeadingController.fmu",
            } <= names
            assert zf.read("resources/AuvHeadingPlant.fmu") == plant.read_bytes()
            assert zf.read("resources/AuvHeadingController.fmu") == controller.read_bytes()
        ssd = read_ssd(str(path))  # validates against the SSP 1.0 schemas FMPy ships
        components = {c.name: c for c in ssd.system.elements}
        assert set(components) == {"plant", "controller"}
        assert all(len(c.parameterBindings) == 1 for c in components.values())
    top = read_ssd(str(archives.sea_state_input)).system.connectors
    assert [(c.name, c.kind) for c in top] == [("sea_state", "input")]
    assert read_ssd(str(archives.loop)).system.connectors == []


def test_interop_files_match_the_fused_scenario() -> None:
    """The .ssv files, the OSP InitialValues and the libcosim scenario are the
    parameters of campaign.experiment(fused, fusion, seed 1) and paper Fig. 9."""
    experiment = importers.fused_experiment()
    code0 = paper.FUSED_SCHEDULE[0][1]
    reference = float(experiment.reference)  # a constant in the fused scenario
    want = {
        "plant": {**experiment.plant_parameters, "sea_state": code0},
        "controller": {**experiment.controller_parameters, "heading_reference": reference, "sea_state": code0},
    }
    ns = {"ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
    resources = system_files.SSP_SOURCE_DIR / "resources"
    for component, params in want.items():
        root = ET.parse(resources / f"{component}_fused.ssv").getroot()
        got = {}
        for p in root.findall("ssv:Parameters/ssv:Parameter", ns):
            (value,) = list(p)
            got[p.get("name")] = int(value.get("value")) if value.tag.endswith("Integer") else float(value.get("value"))
        # The controller's heading_measured start value (for FMPy, which does
        # not exchange at initialization) is the plant's initial heading.
        if component == "controller":
            assert math.isclose(got.pop("heading_measured"), float(experiment.plant_parameters["initial_heading"]))
        assert got == params, component

    osp = {"o": "http://opensimulationplatform.com/MSMI/OSPSystemStructure"}
    root = ET.parse(system_files.OSP_CONFIG).getroot()
    assert float(root.findtext("o:BaseStepSize", namespaces=osp)) == STEP
    for sim in root.findall("o:Simulators/o:Simulator", osp):
        got = {}
        for iv in sim.findall("o:InitialValues/o:InitialValue", osp):
            (value,) = list(iv)
            got[iv.get("variable")] = (
                int(value.get("value")) if value.tag.endswith("Integer") else float(value.get("value"))
            )
        assert got == want[sim.get("name")], sim.get("name")

    scenario = json.loads(system_files.SCENARIO_FILE.read_text())
    events = sorted(
        (e["time"], e["model"], e.get("variable", scenario["defaults"]["variable"]), e["value"])
        for e in scenario["events"]
    )
    assert events == sorted((t, m, "sea_state", c) for t, c in paper.FUSED_SCHEDULE[1:] for m in want)
    assert scenario["end"] >= paper.FUSED_DURATION


def test_fmpy_simulate_ssp_runs_the_fused_scenario(archives, master) -> None:
    """FMPy's SSP master: the same switches (within the controller's wait for
    the laws to agree); the heading differs only by the decaying response to
    FMPy's zero-initialized connectors in the first step."""
    trace = importers.run_fmpy_ssp(archives.sea_state_input)
    assert trace.steps[0] == 1 and trace.steps[-1] == round(paper.FUSED_DURATION / STEP)
    assert_fused_switching(trace, master, importers.FMPY_SWITCH_TIME_TOLERANCE)
    agreement = importers.compare(trace, master)
    for start, tolerance in importers.FMPY_TOLERANCES_DEG.items():
        assert agreement.max_heading_diff_deg[start] <= tolerance, (start, agreement)
    # The plant saw the schedule at the master's samples (input shifted by one step).
    assert np.array_equal(trace["plant.sea_state"], master["plant.sea_state"][1:])


def test_fmpy_runs_the_plain_archive_at_constant_sea_state(archives) -> None:
    """AuvHeadingLoop.ssp (no top-level input) also runs in FMPy: SS1 throughout,
    so fusion keeps PID and never switches."""
    trace = importers.run_fmpy_ssp(archives.loop, sea_state=None)
    assert importers.switches(trace) == ()
    assert np.all(trace["controller.active_strategy"] == PID)
    error = np.degrees(np.abs(trace["plant.heading"][trace.time > 20.0] - math.radians(paper.STEP_DEG)))
    assert error.max() < 2.0  # holds the 8 deg heading at SS1


def run_libcosim_like_master(execution, tool: str, master):
    """Run a loaded libcosim execution and check it against our master: same
    steps, same switching, headings within LIBCOSIM_TOLERANCE_RAD."""
    assert execution.num_slaves() == 2
    trace = importers.run_libcosim(execution, tool)
    assert np.array_equal(trace.steps, master.steps)
    assert_fused_switching(trace, master)
    t, d = importers.heading_difference_deg(trace, master)
    assert math.radians(d.max()) <= importers.LIBCOSIM_TOLERANCE_RAD
    return trace


def test_libcosim_runs_the_ssp_like_our_master(archives, master) -> None:
    trace = run_libcosim_like_master(importers.open_libcosim_ssp(archives.loop), "libcosim-ssp", master)
    for name in ("controller.active_strategy", "controller.switch_count"):
        assert np.array_equal(trace[name], master[name]), name
    # libcosim samples an input after the step that used it; the master records
    # the value it sets for the next step: the same schedule, one sample apart.
    for name in ("plant.sea_state", "controller.sea_state"):
        assert np.array_equal(trace[name][1:], master[name][:-1]), name


def test_libcosim_runs_the_osp_configuration_like_our_master(fmu_pair, master, tmp_path) -> None:
    config = importers.osp_config(fmu_pair[0].parent, tmp_path)
    trace = run_libcosim_like_master(importers.open_libcosim_osp(config), "libcosim-osp", master)
    assert np.array_equal(trace["controller.active_strategy"], master["controller.active_strategy"])


def test_libcosim_rejects_top_level_connections(archives) -> None:
    """Why there are two archives: libcosim's SSP parser needs a startElement
    on every connection, so the SeaStateInput variant (FMPy's) does not load."""
    with pytest.raises(RuntimeError, match="startElement"):
        importers.open_libcosim_ssp(archives.sea_state_input)


def test_build_script_has_help() -> None:
    command = Path(sys.executable).parent / "auvsim-build-ssp"
    out = subprocess.run([str(command), "--help"], capture_output=True, text=True, check=True).stdout
    assert "--fmu-dir" in out and "--out" in out
