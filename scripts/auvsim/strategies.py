"""The controller's strategies: their names, the codes of its ``strategy``
parameter and ``active_strategy`` output, and the fusion's schedule, checked
against what the controller FMU declares."""

from __future__ import annotations

import re
from pathlib import Path

#: The automatic, hysteresis-switched fusion of the three laws.
FUSION: str = "fusion"
#: The fixed laws, in the order of the paper's tables.
FIXED: tuple[str, ...] = ("PID", "ADRC", "FOADRC")
#: Every strategy, the fusion first.
ALL: tuple[str, ...] = (FUSION, *FIXED)
#: The controller's ``strategy`` parameter code of each strategy (the fixed
#: laws' codes are also the values of its ``active_strategy`` output).
CODES: dict[str, int] = {name: code for code, name in enumerate(ALL)}


def name_of(code: int) -> str:
    """The strategy of a ``strategy`` / ``active_strategy`` code."""
    for name, value in CODES.items():
        if value == code:
            return name
    raise ValueError(f"no strategy has code {code}; codes: {CODES}")


def declared_codes(controller_fmu: str | Path) -> dict[str, int]:
    """The strategy codes the controller's modelDescription declares, read
    from the ``strategy`` parameter's description ("0 fusion (...), 1 PID, ...")."""
    from fmpy import read_model_description

    variables = {v.name: v for v in read_model_description(str(controller_fmu)).modelVariables}
    text = variables["strategy"].description or ""
    return {name: int(code) for code, name in re.findall(r"(\d+)\s+([A-Za-z]+)", text)}


def check_declared(controller_fmu: str | Path) -> None:
    """Raise ``ValueError`` if the controller FMU numbers its strategies
    otherwise than :data:`CODES` (an FMU built from other sources)."""
    declared = declared_codes(controller_fmu)
    if declared != CODES:
        raise ValueError(f"{controller_fmu} declares the strategy codes {declared}, this tooling uses {CODES}")


def declared_schedule(controller_fmu: str | Path) -> dict[int, int]:
    """The fusion's strategy code per sea-state code, from the controller's
    modelDescription (``schedule_code_N`` start values)."""
    from fmpy import read_model_description

    variables = {v.name: v for v in read_model_description(str(controller_fmu)).modelVariables}
    return {code: int(variables[f"schedule_code_{code}"].start) for code in range(10)}


__all__ = ["ALL", "CODES", "FIXED", "FUSION", "check_declared", "declared_codes", "declared_schedule", "name_of"]
