"""Run the plant FMU alone (open loop): a constant rudder command and a
sea-state schedule, recording chosen outputs at every communication point.

Used to check the disturbance environment (waves, current, sensor) on the
built FMU without a controller in the loop.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from .profiles import SeaStateSchedule, sea_state_series
from .slave import FmuSlave, ScalarValue


def run_plant(
    plant: FmuSlave | str | Path,
    outputs: Sequence[str],
    duration: float,
    step_size: float = 0.01,
    parameters: Mapping[str, ScalarValue] | None = None,
    rudder_command: float = 0.0,
    sea_state: SeaStateSchedule = ((0.0, 0),),
) -> dict[str, np.ndarray]:
    """Simulate the plant for ``duration`` s and return ``time`` plus ``outputs``.

    ``plant`` is an FMU path (instantiated and freed here) or an existing,
    not yet initialized :class:`FmuSlave` (left open, e.g. to read its state).
    Values are recorded at ``t_k = k h`` for ``k = 0 .. N``, after each step.
    """
    owned = not isinstance(plant, FmuSlave)
    slave = FmuSlave(plant, "plant") if owned else plant
    try:
        n = int(round(duration / step_size))
        times = np.arange(n + 1) * step_size
        codes = sea_state_series(sea_state, times)
        slave.set_values(dict(parameters or {}))
        slave.set_values({"rudder_command": rudder_command, "sea_state": int(codes[0])})
        slave.setup_experiment(0.0, None)
        slave.enter_initialization_mode()
        slave.exit_initialization_mode()
        reals = slave.block(list(outputs), "Real")
        code_input = slave.block(["sea_state"], "Integer")
        record = np.empty((n + 1, len(outputs)))
        reals.get()
        record[0] = reals.array
        step = slave.step_function(step_size)
        code_input.array[0] = codes[0]
        for k in range(1, n + 1):
            if codes[k - 1] != code_input.array[0]:  # the code in force over [t_k-1, t_k)
                code_input.array[0] = codes[k - 1]
                code_input.put()
            step((k - 1) * step_size)
            reals.get()
            record[k] = reals.array
        return {"time": times, **{name: record[:, i] for i, name in enumerate(outputs)}}
    finally:
        if owned:
            slave.close()


__all__ = ["run_plant"]
