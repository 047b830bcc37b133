"""A heading plant from "another vendor": first-order Nomoto model, degrees everywhere.

Built with PyPI's pythonfmu (a different toolchain from the Rust FMUs)::

    .venv/bin/pythonfmu build -f interop/plant_swap/NomotoHeadingPlant.py -d build/plant_swap

Model (Nomoto 1957, first order; Fossen, *Handbook of Marine Craft
Hydrodynamics and Motion Control*, 2011, Sec. 7.2)::

    psi_dot = r
    T r_dot + r = K delta,        delta = clamp(RudderAngleDeg, +-RudderLimitDeg)

K = 0.916 1/s and T = 3.91 s are the Nomoto constants of the default
AuvHeadingPlant (docs/design.md, plant defaults).  The model is linear, so it is the same
in degrees as in radians.  The rudder is held constant over a communication
step and the step is integrated exactly (zero-order hold, matrix exponential):

    r(t+h)   = K delta + (r - K delta) e^(-h/T)
    psi(t+h) = psi + K delta h + (r - K delta) T (1 - e^(-h/T))

so any communication step size gives the same samples.  Deliberately unlike
AuvHeadingPlant: its own variable names, degrees instead of radians,
no sea-state input, no sensor model (the heading output is the true heading),
heading wrapped to [0, 360).
"""

from __future__ import annotations

import math

from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class NomotoHeadingPlant(Fmi2Slave):
    """First-order Nomoto heading model with degree inputs and outputs."""

    author = "auvsim interop test (plant-swap vendor stand-in)"
    description = "First-order Nomoto heading model T r' + r = K delta, psi' = r; degrees; heading wrapped to [0, 360)"
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=36.0, step_size=0.01)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # Parameters.
        self.NomotoGain = 0.916  # K, 1/s
        self.NomotoTimeConstant = 3.91  # T, s
        self.RudderLimitDeg = 25.0
        self._initial_heading_deg = 0.0
        # Input.
        self.RudderAngleDeg = 0.0
        # State: unwrapped heading (deg) and heading rate (deg/s).
        self._psi = 0.0
        self._r = 0.0
        self._stepping = False

        self.register_variable(
            Real(
                "RudderAngleDeg",
                causality=Fmi2Causality.input,
                variability=Fmi2Variability.continuous,
                description="Rudder angle, degrees, positive turns to starboard (saturated at RudderLimitDeg)",
            )
        )
        self.register_variable(
            Real(
                "HeadingDeg",
                causality=Fmi2Causality.output,
                variability=Fmi2Variability.continuous,
                description="Heading, degrees, wrapped to [0, 360)",
                getter=lambda: self._psi % 360.0,
            )
        )
        self.register_variable(
            Real(
                "HeadingRateDegS",
                causality=Fmi2Causality.output,
                variability=Fmi2Variability.continuous,
                description="Heading rate r, degrees per second",
                getter=lambda: self._r,
            )
        )
        self.register_variable(
            Real(
                "NomotoGain",
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                description="Nomoto gain K, 1/s",
            )
        )
        self.register_variable(
            Real(
                "NomotoTimeConstant",
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                description="Nomoto time constant T, s",
            )
        )
        self.register_variable(
            Real(
                "RudderLimitDeg",
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                description="Rudder saturation, degrees",
            )
        )
        self.register_variable(
            Real(
                "InitialHeadingDeg",
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                description="Heading at the start time, degrees",
                getter=lambda: self._initial_heading_deg,
                setter=self._set_initial_heading,
            )
        )

    def _set_initial_heading(self, value: float) -> None:
        self._initial_heading_deg = float(value)
        if not self._stepping:  # the heading read during initialization follows it
            self._psi = self._initial_heading_deg
            self._r = 0.0

    def exit_initialization_mode(self):
        self._psi = self._initial_heading_deg
        self._r = 0.0
        self._stepping = True

    def do_step(self, current_time: float, step_size: float) -> bool:
        K, T = self.NomotoGain, self.NomotoTimeConstant
        limit = self.RudderLimitDeg
        delta = min(max(self.RudderAngleDeg, -limit), limit)
        r_ss = K * delta
        decay = math.exp(-step_size / T)
        dr = self._r - r_ss
        self._psi += r_ss * step_size + dr * T * (1.0 - decay)
        self._r = r_ss + dr * decay
        return True
