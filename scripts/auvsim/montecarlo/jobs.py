"""The runs of a Monte Carlo campaign: scenarios x sea states x strategies x
seeds x the points of a parameter grid (:func:`build_jobs`), and the grid
files (:func:`load_grid`, checked against the FMUs by :func:`check_grid`)."""

from __future__ import annotations

import itertools
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import paper
from ..campaign import paper_step, plant_parameters
from ..scenarios import hold_experiment
from ..cosim import Experiment
from ..strategies import ALL as STRATEGIES

#: Scenario names.
SCENARIOS: tuple[str, ...] = ("fused", "step", "hold")
#: Label of the fused scenario's sea-state axis.
FUSED_SEA_STATE = "1-3-4"
#: Duration of the hold scenario, s.
HOLD_DURATION: float = 36.0
#: Grid prefixes and the FMU they address.
GRID_PREFIXES: tuple[str, ...] = ("controller.", "plant.")


@dataclass(frozen=True)
class RunSpec:
    """One co-simulation of a Monte Carlo campaign."""

    index: int
    scenario: str
    sea_state: str
    """Sea-state code as text (``"4"``), or ``"1-3-4"`` for the fused schedule."""
    strategy: str
    seed: int
    grid: tuple[tuple[str, Any], ...] = ()
    """``(prefixed name, value)`` pairs of this job's grid point."""

    def experiment(self) -> Experiment:
        """The :class:`~auvsim.cosim.Experiment` of this job."""
        return build_experiment(self.scenario, self.sea_state, self.strategy, self.seed, dict(self.grid))


def build_experiment(
    scenario: str, sea_state: str, strategy: str, seed: int, grid: Mapping[str, Any] | None = None
) -> Experiment:
    """The experiment of one run: the campaign's scenario, then the grid point's parameters."""
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r}; choose from {', '.join(STRATEGIES)}")
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; choose from {', '.join(SCENARIOS)}")
    plant_grid, controller = split_grid(grid or {})
    plant = {**plant_parameters(seed), **plant_grid}
    if scenario == "fused":
        schedule = paper.FUSED_SCHEDULE
        return hold_experiment(paper.STEP_DEG, schedule, paper.FUSED_DURATION, strategy, plant, controller)
    code = int(sea_state)
    if not 0 <= code <= 9:
        raise ValueError(f"sea state {code} is outside 0..9")
    if scenario == "step":
        return paper_step(code, strategy, plant, controller)
    return hold_experiment(paper.STEP_DEG, ((0.0, code),), HOLD_DURATION, strategy, plant, controller)


def split_grid(point: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(plant parameters, controller parameters)`` of a grid point (prefixes removed)."""
    plant: dict[str, Any] = {}
    controller: dict[str, Any] = {}
    for name, value in point.items():
        if name.startswith("plant."):
            plant[name[len("plant.") :]] = value
        elif name.startswith("controller."):
            controller[name[len("controller.") :]] = value
        else:
            raise ValueError(f"grid parameter {name!r} must start with 'controller.' or 'plant.'")
    return plant, controller


def load_grid(path: str | Path) -> dict[str, list[Any]]:
    """Read a parameter grid: a JSON or TOML table of ``prefix.name -> list of values``
    (a scalar counts as a one-value list)."""
    path = Path(path)
    text = path.read_text()
    if path.suffix.lower() == ".toml":
        import tomllib

        raw = tomllib.loads(text)
        # TOML writes "controller.pid_kp" either quoted or as a nested table.
        flat: dict[str, Any] = {}
        for key, value in raw.items():
            if isinstance(value, dict):
                flat.update({f"{key}.{k}": v for k, v in value.items()})
            else:
                flat[key] = value
        raw = flat
    else:
        raw = json.loads(text)
    if not isinstance(raw, dict):
        raise ValueError(f"{path}: a grid is a table of parameter name -> list of values")
    grid: dict[str, list[Any]] = {}
    for name, values in raw.items():
        if not name.startswith(GRID_PREFIXES):
            raise ValueError(f"{path}: grid parameter {name!r} must start with 'controller.' or 'plant.'")
        values = list(values) if isinstance(values, (list, tuple)) else [values]
        if not values:
            raise ValueError(f"{path}: grid parameter {name!r} has no values")
        grid[name] = values
    return grid


def check_grid(grid: Mapping[str, Sequence[Any]], plant_fmu: str | Path, controller_fmu: str | Path) -> None:
    """Raise ``ValueError`` naming any grid parameter that the FMU does not
    declare as a parameter or input (read from the modelDescription)."""
    from fmpy import read_model_description

    declared: dict[str, set[str]] = {}
    for prefix, fmu in (("plant.", plant_fmu), ("controller.", controller_fmu)):
        md = read_model_description(str(fmu))
        declared[prefix] = {v.name for v in md.modelVariables if v.causality in ("parameter", "input")}
    for name in grid:
        prefix = next(p for p in GRID_PREFIXES if name.startswith(p))
        if name[len(prefix) :] not in declared[prefix]:
            known = ", ".join(sorted(declared[prefix]))
            raise ValueError(
                f"grid parameter {name!r}: the {prefix[:-1]} FMU has no parameter or input "
                f"{name[len(prefix) :]!r}; known: {known}"
            )


def grid_points(grid: Mapping[str, Sequence[Any]]) -> list[tuple[tuple[str, Any], ...]]:
    """Every combination of the grid's values (one empty point for no grid)."""
    names = list(grid)
    return [tuple(zip(names, values)) for values in itertools.product(*(grid[n] for n in names))]


def build_jobs(
    scenario: str,
    strategies: Sequence[str],
    seeds: Sequence[int],
    sea_states: Sequence[int] = (1, 3, 4),
    grid: Mapping[str, Sequence[Any]] | None = None,
) -> list[RunSpec]:
    """All jobs: grid points x sea states x strategies x seeds (seeds innermost)."""
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; choose from {', '.join(SCENARIOS)}")
    for s in strategies:
        if s not in STRATEGIES:
            raise ValueError(f"unknown strategy {s!r}; choose from {', '.join(STRATEGIES)}")
    states = [FUSED_SEA_STATE] if scenario == "fused" else [str(int(c)) for c in sea_states]
    jobs: list[RunSpec] = []
    for point in grid_points(grid or {}):
        for state in states:
            for strategy in strategies:
                for seed in seeds:
                    jobs.append(RunSpec(len(jobs), scenario, state, strategy, int(seed), point))
    return jobs
