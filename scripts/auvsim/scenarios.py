"""The experiment builders: a heading step (:func:`step_experiment`) and a
heading hold that starts on the reference (:func:`hold_experiment`), from
which the paper's scenarios (docs/design.md, Scenarios and metrics), the
Monte Carlo runs and the demos are made.

"No disturbance" means no waves, no current and no sensor noise: sea state 0
(no waves, no current) plus the plant parameters in
:data:`NO_DISTURBANCE_PLANT_PARAMETERS`, each applied only if the plant
declares it (a plant without a sensor model needs nothing switched off).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from . import paper, strategies
from .cosim import DEFAULT_STEP_SIZE, Experiment
from .profiles import SeaStateSchedule, StepReference
from .slave import ScalarValue

#: Plant parameters that switch every disturbance off (waves, current, sensor
#: noise and bias); applied only where the plant declares them.
NO_DISTURBANCE_PLANT_PARAMETERS: dict[str, ScalarValue] = {
    "wave_model": 0,
    "current_model": 0,
    "heading_noise_std": 0.0,
    "heading_bias": 0.0,
}


def step_experiment(
    step_deg: float = paper.STEP_DEG,
    duration: float = 60.0,
    step_size: float = DEFAULT_STEP_SIZE,
    initial_heading_deg: float = 0.0,
    step_time: float = 0.0,
    strategy: str = "PID",
    sea_state: int = 0,
    disturbance_free: bool = True,
    plant_parameters: Mapping[str, ScalarValue] | None = None,
    controller_parameters: Mapping[str, ScalarValue] | None = None,
) -> tuple[Experiment, StepReference]:
    """A heading-step run and its reference.

    Parameters:
        step_deg: signed step (deg).
        duration: stop time (s).
        step_size: communication step (s).
        initial_heading_deg: plant ``initial_heading`` and reference before the step (deg).
        step_time: time of the step (s).
        strategy: the controller's strategy (:data:`auvsim.strategies.ALL`).
        sea_state: constant sea state code for the whole run.
        disturbance_free: also apply :data:`NO_DISTURBANCE_PLANT_PARAMETERS`.
        plant_parameters: extra plant parameters by name (override the above).
        controller_parameters: extra controller parameters by name.
    """
    reference = StepReference(initial=math.radians(initial_heading_deg), step=math.radians(step_deg), time=step_time)
    plant: dict[str, ScalarValue] = {"initial_heading": reference.initial % (2 * math.pi)}
    plant.update(plant_parameters or {})
    controller: dict[str, ScalarValue] = {"strategy": strategies.CODES[strategy]}
    controller.update(controller_parameters or {})
    experiment = Experiment(
        stop_time=duration,
        step_size=step_size,
        reference=reference,
        sea_state=((0.0, sea_state),),
        plant_parameters=plant,
        controller_parameters=controller,
        plant_parameters_if_declared=NO_DISTURBANCE_PLANT_PARAMETERS if disturbance_free else {},
    )
    return experiment, reference


def hold_experiment(
    heading_deg: float,
    sea_state: SeaStateSchedule,
    duration: float,
    strategy: str = "fusion",
    plant_parameters: Mapping[str, ScalarValue] | None = None,
    controller_parameters: Mapping[str, ScalarValue] | None = None,
) -> Experiment:
    """A heading hold that starts on the reference: the plant's
    ``initial_heading`` and the constant reference are `heading_deg`, under
    the `sea_state` schedule, with the controller's `strategy`; extra
    parameters by name (the plant's override ``initial_heading``)."""
    heading = math.radians(heading_deg)
    return Experiment(
        stop_time=duration,
        reference=heading,
        sea_state=tuple(sea_state),
        plant_parameters={"initial_heading": heading, **(plant_parameters or {})},
        controller_parameters={"strategy": strategies.CODES[strategy], **(controller_parameters or {})},
    )
