"""The checked-in descriptions under ``modelDescription/`` against the FMI
schemas FMPy ships, and the FMI 3.0 view of the variable tables (arrays,
enumerations, value references) as an importer reads it. Fast tier: no FMU
is built or loaded."""

from __future__ import annotations

from pathlib import Path

import fmpy
import pytest
from fmpy import read_model_description
from fmpy.model_description import ModelDescription
from lxml import etree

from auvsim.paths import CONTROLLER_MODEL_IDENTIFIER, PLANT_MODEL_IDENTIFIER, repo_root

DESCRIPTIONS = repo_root() / "modelDescription"
SCHEMAS = Path(fmpy.__file__).parent / "schema"

#: Per FMU: FMI 3.0 array name -> (value reference, the FMI 2.0 scalars it gathers, 10 each).
ARRAYS: dict[str, dict[str, tuple[int, list[str]]]] = {
    PLANT_MODEL_IDENTIFIER: {
        "significant_wave_height_per_code": (231, [f"significant_wave_height_code_{k}" for k in range(10)]),
        "current_speed_per_code": (251, [f"current_speed_code_{k}" for k in range(10)]),
    },
    CONTROLLER_MODEL_IDENTIFIER: {
        "schedule_per_code": (160, [f"schedule_code_{k}" for k in range(10)]),
    },
}

#: Per FMU: Enumeration variable -> its declared type.
ENUMERATIONS: dict[str, dict[str, str]] = {
    PLANT_MODEL_IDENTIFIER: {
        "wave_model": "WaveModel",
        "current_model": "CurrentModel",
        "hull_model": "HullModel",
        "surge_mode": "SurgeMode",
        "wave_spectrum": "WaveSpectrum",
    },
    CONTROLLER_MODEL_IDENTIFIER: {
        "strategy": "Strategy",
        "active_strategy": "Strategy",
        "schedule_per_code": "Strategy",
        "schedule_undecided": "Strategy",
        "fractional_method": "FractionalMethod",
    },
}

MODELS = [PLANT_MODEL_IDENTIFIER, CONTROLLER_MODEL_IDENTIFIER]


def fmi3_path(model: str) -> Path:
    return DESCRIPTIONS / "fmi3" / f"{model}.xml"


def fmi2_path(model: str) -> Path:
    return DESCRIPTIONS / f"{model}.xml"


def read(path: Path) -> ModelDescription:
    """Read as an importer does: FMPy's default validation (schema and FMI rules)."""
    return read_model_description(str(path), validate=True, validate_variable_names=True, validate_model_structure=True)


@pytest.mark.parametrize(("model", "version"), [(m, v) for m in MODELS for v in ("fmi2", "fmi3")])
def test_checked_in_description_is_valid_against_the_schema(model: str, version: str) -> None:
    path = fmi3_path(model) if version == "fmi3" else fmi2_path(model)
    schema = etree.XMLSchema(file=str(SCHEMAS / version / f"{version}ModelDescription.xsd"))
    document = etree.parse(str(path))
    assert schema.validate(document), f"{path}:\n{schema.error_log}"
    assert document.getroot().get("fmiVersion") == ("3.0" if version == "fmi3" else "2.0")


@pytest.mark.parametrize("model", MODELS)
def test_per_code_tables_are_arrays_of_ten(model: str) -> None:
    fmi3 = {v.name: v for v in read(fmi3_path(model)).modelVariables}
    fmi2 = {v.name: v for v in read(fmi2_path(model)).modelVariables}
    for name, (reference, scalars) in ARRAYS[model].items():
        array = fmi3[name]
        assert array.valueReference == reference
        assert [int(d.start) for d in array.dimensions] == [10]
        # The start list is the FMI 2.0 scalars' start values, in order.
        assert array.start.split() == [fmi2[s].start for s in scalars]
        assert not set(scalars) & set(fmi3), f"{name}: the FMI 2.0 scalars are not FMI 3.0 variables"
        assert [fmi2[s].valueReference for s in scalars] == list(range(reference, reference + 10))


@pytest.mark.parametrize("model", MODELS)
def test_element_references_exist_in_fmi2_only(model: str) -> None:
    fmi3_references = [v.valueReference for v in read(fmi3_path(model)).modelVariables]
    assert len(fmi3_references) == len(set(fmi3_references)), "FMI 3.0 value references are unique"
    fmi2_references = {v.valueReference for v in read(fmi2_path(model)).modelVariables}
    for reference, _ in ARRAYS[model].values():
        elements = set(range(reference + 1, reference + 10))
        assert elements <= fmi2_references
        assert not elements & set(fmi3_references)


@pytest.mark.parametrize("model", MODELS)
def test_enumerations_name_their_codes(model: str) -> None:
    description = read(fmi3_path(model))
    enumerations = {v.name: v for v in description.modelVariables if v.type == "Enumeration"}
    assert set(enumerations) == set(ENUMERATIONS[model])
    for name, type_name in ENUMERATIONS[model].items():
        variable = enumerations[name]
        assert variable.declaredType is not None and variable.declaredType.name == type_name
        items = {int(item.value): item.name for item in variable.declaredType.items}
        assert items and all(items.values()), f"{name}: items without names"
        if variable.start is not None:
            assert {int(code) for code in variable.start.split()} <= set(items), f"{name}: a start code is no item"
        if variable.min is not None and variable.max is not None:
            assert set(range(int(variable.min), int(variable.max) + 1)) <= set(items), f"{name}: a code is no item"


@pytest.mark.parametrize("model", MODELS)
def test_outputs_and_initial_unknowns_follow_the_fmi2_description(model: str) -> None:
    fmi3 = read(fmi3_path(model))
    fmi2 = read(fmi2_path(model))
    assert [u.variable.name for u in fmi3.outputs] == [u.variable.name for u in fmi2.outputs]
    assert [u.variable.name for u in fmi3.initialUnknowns] == [u.variable.name for u in fmi2.initialUnknowns]
    discrete_types = {"Int32", "Enumeration", "Boolean"}
    for unknown in fmi3.outputs:
        if unknown.variable.type in discrete_types:
            assert unknown.variable.variability == "discrete", unknown.variable.name
    assert [v.name for v in fmi3.modelVariables if v.causality == "independent"] == ["time"]
    assert fmi3.coSimulation is not None and fmi3.coSimulation.modelIdentifier == model
