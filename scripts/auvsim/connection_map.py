"""Connection maps: drive a plant FMU from another vendor through the same master.

The co-simulation master (:mod:`auvsim.cosim`) talks to the plant in
*canonical roles*, in SI units and with the heading wrapped to [0, 2 pi), as
``AuvHeadingPlant`` does.  A connection map says, for one plant FMU, which of
its variables plays each role and how its values convert::

    vendor value = scale * canonical value + offset

(``unit`` gives the scale for the usual cases: ``"deg"`` means
``scale = 180 / pi``), and how the vendor wraps its heading.  The default map
(:func:`default_connection_map`) is the identity on ``AuvHeadingPlant``.
The compiled engine (:class:`auvsim.engine.EngineLoop`) reads the same format
itself (``cosim-engine/src/connection_map.rs``: the same checks, messages and
conversions); keep the two readers in step.

Roles
-----
inputs (the master drives them)
    ``rudder_command`` (required, rad, positive turns to starboard) and
    ``sea_state`` (optional, Integer WMO code; ``null`` if the plant has none).
outputs (the master reads them)
    ``heading`` (required, rad, true heading: the metrics use it),
    ``heading_measured`` (optional, rad, fed to the controller; defaults to
    the ``heading`` variable when the plant has no sensor model), and any other
    role to record in canonical units (``yaw_rate`` in rad/s,
    ``rudder_angle`` in rad, ...).
parameters
    canonical parameter names of :attr:`Experiment.plant_parameters`
    (``initial_heading`` in rad, ``seed`` ...) mapped to the vendor's, with a
    conversion; ``null`` drops the parameter (e.g. ``seed`` for a
    deterministic plant; ``false`` in TOML, which has no null).  Names not in
    the map are passed to the plant unchanged (vendor-native names and units).
fixed_parameters
    vendor variable names and raw values set at the start of every run.

Heading convention (of a heading output, in the vendor's own units)
    ``"[0,360)"`` / ``"[0,2pi)"`` (wrapped, positive), ``"(-180,180]"`` /
    ``"(-pi,pi]"`` (wrapped, signed) or ``"unwrapped"`` (continuous, any
    value; the default).  The master maps every heading to canonical
    [0, 2 pi) before it reaches the controller or the result, and checks after
    each run that the recorded vendor values obey the declared convention
    (a wrong map fails loudly instead of giving plausible nonsense).

File format (JSON; ``.toml`` files with the same structure are read with
``tomllib``)::

    {
      "format": "auvsim.connection_map", "version": 1,
      "description": "...",
      "model_identifier": "NomotoHeadingPlant",
      "inputs":  {"rudder_command": {"variable": "RudderAngleDeg", "unit": "deg"},
                  "sea_state": null},
      "outputs": {"heading": {"variable": "HeadingDeg", "unit": "deg", "convention": "[0,360)"},
                  "yaw_rate": {"variable": "HeadingRateDegS", "unit": "deg/s"}},
      "parameters": {"initial_heading": {"variable": "InitialHeadingDeg", "unit": "deg"},
                     "seed": null},
      "fixed_parameters": {"NomotoGain": 0.916}
    }

A signal may also be just the vendor's variable name (``"rudder_command":
"rudder"``: same unit as the canonical role), or give ``scale`` and
``offset`` explicitly (then ``unit`` only documents and is checked), e.g. a
vendor whose positive rudder turns to port: ``{"variable": "delta", "scale":
-57.29577951308232}``.  When the FMU declares a ``unit`` for a variable and
the map gives one too, they must agree.

Check a map against an FMU without running it, or also close the loop with
the controller FMU (from ``scripts/``)::

    python -m auvsim.check_connection_map MAP.json PLANT.fmu
    python -m auvsim.check_connection_map MAP.json PLANT.fmu --run --initial-deg 0 --reference-deg 300
"""

from __future__ import annotations

import enum
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from .angles import TWO_PI
from .fmi_api import kind_of
from .slave import ScalarValue


#: Identifier written to (and expected in) the ``format`` field of a map file.
FORMAT_NAME: str = "auvsim.connection_map"
#: Version of the file format this module reads and writes.
FORMAT_VERSION: int = 1

#: Units understood by ``"unit"``: name -> (SI unit, factor to SI).
UNITS: dict[str, tuple[str, float]] = {
    "rad": ("rad", 1.0),
    "deg": ("rad", math.pi / 180.0),
    "rad/s": ("rad/s", 1.0),
    "deg/s": ("rad/s", math.pi / 180.0),
    "rad/s2": ("rad/s2", 1.0),
    "deg/s2": ("rad/s2", math.pi / 180.0),
    "m": ("m", 1.0),
    "m/s": ("m/s", 1.0),
    "kn": ("m/s", 1852.0 / 3600.0),
    "s": ("s", 1.0),
    "N": ("N", 1.0),
    "N.m": ("N.m", 1.0),
    "1": ("1", 1.0),
}

#: SI unit of each canonical role the master knows (others: give ``scale``).
CANONICAL_UNITS: dict[str, str] = {
    "rudder_command": "rad",
    "sea_state": "1",
    "heading": "rad",
    "heading_measured": "rad",
    "yaw_rate": "rad/s",
    "rudder_angle": "rad",
    "sway_velocity": "m/s",
    "surge_velocity": "m/s",
    "initial_heading": "rad",
    "rudder_limit": "rad",
    "wave_yaw_moment": "N.m",
    "significant_wave_height": "m",
    "current_speed": "m/s",
    "north": "m",
    "east": "m",
}

#: Roles whose values are headings (they take a convention and are wrapped).
HEADING_ROLES: frozenset[str] = frozenset({"heading", "heading_measured"})

REQUIRED_INPUTS: tuple[str, ...] = ("rudder_command",)
OPTIONAL_INPUTS: tuple[str, ...] = ("sea_state",)
REQUIRED_OUTPUTS: tuple[str, ...] = ("heading",)


class ConnectionMapError(ValueError):
    """A connection map is malformed, does not fit its FMU, or the FMU broke it."""


class HeadingConvention(enum.Enum):
    """How a plant reports its heading (in its own units)."""

    POSITIVE = "[0,360)"  #: wrapped to [0, one turn)
    SIGNED = "(-180,180]"  #: wrapped to (-half a turn, half a turn]
    UNWRAPPED = "unwrapped"  #: continuous, any value (not checked)

    @classmethod
    def parse(cls, text: str) -> "HeadingConvention":
        key = "".join(str(text).lower().split())
        aliases = {
            "[0,360)": cls.POSITIVE,
            "[0,2pi)": cls.POSITIVE,
            "positive": cls.POSITIVE,
            "(-180,180]": cls.SIGNED,
            "(-pi,pi]": cls.SIGNED,
            "signed": cls.SIGNED,
            "unwrapped": cls.UNWRAPPED,
            "any": cls.UNWRAPPED,
        }
        try:
            return aliases[key]
        except KeyError:
            raise ConnectionMapError(
                f'unknown heading convention {text!r}; use "[0,360)", "(-180,180]" or "unwrapped"'
            ) from None

    def label(self, unit: str | None) -> str:
        """The convention written for a heading in ``unit`` (``"[0,2pi)"`` for radians)."""
        if unit == "deg" or self is HeadingConvention.UNWRAPPED:
            return self.value
        return "[0,2pi)" if self is HeadingConvention.POSITIVE else "(-pi,pi]"

    def violations(self, values: np.ndarray, full_turn: float) -> np.ndarray:
        """Boolean mask of ``values`` (vendor units, one turn = ``full_turn``) that break it.

        Non-finite values are not a convention problem (the FMU reports those
        itself) and are not flagged.
        """
        tol = 1e-9 * full_turn
        finite = np.isfinite(values)
        if self is HeadingConvention.POSITIVE:
            return finite & ~((values >= -tol) & (values < full_turn + tol))
        if self is HeadingConvention.SIGNED:
            half = 0.5 * full_turn
            return finite & ~((values > -half - tol) & (values <= half + tol))
        return np.zeros(np.shape(values), dtype=bool)


@dataclass(frozen=True)
class Signal:
    """One role mapped to one vendor variable: ``vendor = scale * canonical + offset``."""

    role: str
    variable: str
    scale: float = 1.0
    offset: float = 0.0
    unit: str | None = None
    convention: HeadingConvention | None = None

    @property
    def is_identity(self) -> bool:
        """True when the conversion changes nothing."""
        return self.scale == 1.0 and self.offset == 0.0

    @property
    def full_turn(self) -> float:
        """One turn (2 pi rad) in the vendor's units."""
        return TWO_PI * abs(self.scale)

    def to_vendor(self, canonical: Any) -> Any:
        """Convert a canonical (SI) value or array to the vendor's units."""
        return canonical * self.scale + self.offset if not self.is_identity else canonical

    def to_canonical(self, vendor: Any) -> Any:
        """Convert a vendor value or array to canonical (SI) units (no wrapping)."""
        return (vendor - self.offset) / self.scale if not self.is_identity else vendor

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"variable": self.variable}
        if self.unit is not None:
            out["unit"] = self.unit
        implied = _unit_scale(self.role, self.unit) if self.unit is not None else 1.0
        if implied != self.scale or self.offset:
            out["scale"] = self.scale
            out["offset"] = self.offset
        if self.convention is not None:
            out["convention"] = self.convention.label(self.unit)
        return out


def _unit_scale(role: str, unit: str) -> float:
    """``scale`` of a vendor ``unit`` for ``role`` (vendor = scale * canonical SI)."""
    if unit not in UNITS:
        raise ConnectionMapError(f"{role}: unknown unit {unit!r}; known: {', '.join(UNITS)} (or give scale)")
    si, factor = UNITS[unit]
    canonical = CANONICAL_UNITS.get(role)
    if canonical is not None and UNITS[canonical][0] != si:
        raise ConnectionMapError(f"{role}: unit {unit!r} is not a {canonical} quantity")
    return 1.0 / factor


def _absent(spec: Any) -> bool:
    """``null`` (JSON) or ``false`` / ``""`` (TOML has no null): the role is not mapped."""
    return spec is None or spec is False or spec == ""


def _parse_signal(role: str, spec: Any, heading: bool) -> Signal:
    if isinstance(spec, str):
        spec = {"variable": spec}
    if not isinstance(spec, Mapping):
        raise ConnectionMapError(f"{role}: expected a variable name or an object, got {spec!r}")
    unknown = set(spec) - {"variable", "unit", "scale", "offset", "convention", "description"}
    if unknown:
        raise ConnectionMapError(f"{role}: unknown keys {sorted(unknown)}")
    if "variable" not in spec or not isinstance(spec["variable"], str) or not spec["variable"]:
        raise ConnectionMapError(f"{role}: 'variable' (the vendor's variable name) is required")
    unit = spec.get("unit")
    if "scale" in spec or "offset" in spec:
        scale = float(spec.get("scale", 1.0))
        offset = float(spec.get("offset", 0.0))
        if unit is not None and unit not in UNITS:
            raise ConnectionMapError(f"{role}: unknown unit {unit!r}")
    else:
        scale = _unit_scale(role, unit) if unit is not None else 1.0
        offset = 0.0
    if not (math.isfinite(scale) and scale != 0.0 and math.isfinite(offset)):
        raise ConnectionMapError(f"{role}: scale must be finite and non-zero, offset finite")
    convention = None
    if heading:
        convention = HeadingConvention.parse(spec.get("convention", HeadingConvention.UNWRAPPED.value))
    elif "convention" in spec:
        raise ConnectionMapError(f"{role}: 'convention' applies to heading roles only")
    return Signal(role, spec["variable"], scale, offset, unit, convention)


@dataclass(frozen=True)
class ConnectionMap:
    """Which plant variable plays which canonical role, and how values convert.

    Build one with :func:`load_connection_map`, :func:`connection_map_from_dict`
    or :func:`default_connection_map`.
    """

    inputs: Mapping[str, Signal]
    outputs: Mapping[str, Signal]
    parameters: Mapping[str, Signal | None] = field(default_factory=dict)
    fixed_parameters: Mapping[str, ScalarValue] = field(default_factory=dict)
    model_identifier: str | None = None
    description: str = ""
    source: Path | None = None

    # ------------------------------------------------------------ accessors

    @property
    def rudder(self) -> Signal:
        return self.inputs["rudder_command"]

    @property
    def sea_state(self) -> Signal | None:
        return self.inputs.get("sea_state")

    @property
    def heading(self) -> Signal:
        return self.outputs["heading"]

    @property
    def heading_measured(self) -> Signal:
        return self.outputs["heading_measured"]

    @property
    def is_identity(self) -> bool:
        """True for a map that renames nothing and converts nothing (our own plant)."""
        signals = [*self.inputs.values(), *self.outputs.values()]
        return (
            all(s.is_identity and s.variable == s.role for s in signals)
            and all(s is None or (s.is_identity and s.variable == k) for k, s in self.parameters.items())
            and not self.fixed_parameters
            and self.heading.convention is HeadingConvention.POSITIVE
            and self.heading_measured.convention is HeadingConvention.POSITIVE
        )

    # ------------------------------------------------------------ parameters

    def translate_parameters(
        self, values: Mapping[str, ScalarValue], declared: Mapping[str, Any] | None = None
    ) -> dict[str, ScalarValue]:
        """Canonical parameter names and values -> the vendor's.

        Mapped names are renamed and converted, names mapped to ``null`` are
        dropped, other names pass unchanged.  With ``declared`` (the vendor's
        variables by name), names the plant does not declare are dropped
        (the ``plant_parameters_if_declared`` semantics).
        """
        out: dict[str, ScalarValue] = {}
        for name, value in values.items():
            if name in self.parameters:
                signal = self.parameters[name]
                if signal is None:
                    continue
                vendor_name = signal.variable
                if not signal.is_identity:
                    if isinstance(value, bool) or not isinstance(value, (int, float)):
                        raise ConnectionMapError(f"parameter {name}: cannot convert {value!r}")
                    value = signal.to_vendor(float(value))
            else:
                vendor_name = name
            if declared is not None and vendor_name not in declared:
                continue
            out[vendor_name] = value
        return out

    # ------------------------------------------------------------ validation

    def check(self, variables: Mapping[str, Any], model_identifier: str | None = None) -> None:
        """Check the map against an FMU's variables (``name -> fmpy ScalarVariable``).

        Raises :class:`ConnectionMapError` listing every problem.
        """
        problems: list[str] = []
        if self.model_identifier and model_identifier and self.model_identifier != model_identifier:
            problems.append(f"the map is for {self.model_identifier!r}, the FMU is {model_identifier!r}")

        def fits(signal: Signal, causalities: tuple[str, ...], types: tuple[str, ...], what: str) -> None:
            var = variables.get(signal.variable)
            if var is None:
                problems.append(f"{what} {signal.role}: the FMU has no variable {signal.variable!r}")
                return
            if var.causality not in causalities:
                problems.append(
                    f"{what} {signal.role}: {signal.variable} has causality {var.causality}, "
                    f"expected {' or '.join(causalities)}"
                )
            # Types by kind: an FMI 3.0 Float64 is a Real, an Int32 an Integer.
            if var.type not in types and kind_of(var.type) not in types:
                problems.append(f"{what} {signal.role}: {signal.variable} is {var.type}, expected {'/'.join(types)}")
            elif kind_of(var.type) != "Real" and not signal.is_identity:
                problems.append(f"{what} {signal.role}: {signal.variable} is {var.type}; only Real converts")
            declared_unit = getattr(var, "unit", None)
            if declared_unit is None and getattr(var, "declaredType", None) is not None:
                declared_unit = getattr(var.declaredType, "unit", None)
            if signal.unit is not None and declared_unit and declared_unit != signal.unit:
                problems.append(
                    f"{what} {signal.role}: the map says {signal.unit!r}, "
                    f"the FMU declares {signal.variable} in {declared_unit!r}"
                )

        fits(self.rudder, ("input",), ("Real",), "input")
        if self.sea_state is not None:
            fits(self.sea_state, ("input",), ("Integer", "Enumeration"), "input")
        for signal in self.outputs.values():
            fits(signal, ("output",), ("Real",), "output")
        for signal in self.parameters.values():
            if signal is not None:
                fits(
                    signal, ("parameter", "input"), ("Real", "Integer", "Boolean", "Enumeration", "String"), "parameter"
                )
        for name in self.fixed_parameters:
            var = variables.get(name)
            if var is None:
                problems.append(f"fixed parameter: the FMU has no variable {name!r}")
            elif var.causality not in ("parameter", "input"):
                problems.append(f"fixed parameter {name} has causality {var.causality}")
        if problems:
            where = f" ({self.source})" if self.source else ""
            raise ConnectionMapError(
                "connection map does not fit the plant FMU" + where + ":\n  " + "\n  ".join(problems)
            )

    def check_headings(self, columns: Mapping[str, np.ndarray], time: np.ndarray, prefix: str) -> None:
        """Check recorded vendor heading columns against their declared convention."""
        for signal in (self.heading, self.heading_measured):
            assert signal.convention is not None
            if signal.convention is HeadingConvention.UNWRAPPED:
                continue
            values = columns[prefix + signal.variable]
            bad = signal.convention.violations(values, signal.full_turn)
            if np.any(bad):
                k = int(np.argmax(bad))
                raise ConnectionMapError(
                    f"plant output {signal.variable} = {values[k]!r} at t = {time[k]:.6g} s breaks "
                    f"the convention {signal.convention.value} declared for {signal.role} "
                    f"(one turn = {signal.full_turn:.6g} in its units); fix the connection map"
                    + (f" {self.source}" if self.source else "")
                )

    # ------------------------------------------------------------ (de)serialization

    def to_dict(self) -> dict[str, Any]:
        """The map as the JSON-ready structure :func:`connection_map_from_dict` reads."""
        out: dict[str, Any] = {"format": FORMAT_NAME, "version": FORMAT_VERSION}
        if self.description:
            out["description"] = self.description
        if self.model_identifier:
            out["model_identifier"] = self.model_identifier
        out["inputs"] = {
            "rudder_command": self.rudder.to_dict(),
            "sea_state": self.sea_state.to_dict() if self.sea_state else None,
        }
        out["outputs"] = {role: s.to_dict() for role, s in self.outputs.items()}
        out["parameters"] = {k: (s.to_dict() if s else None) for k, s in self.parameters.items()}
        out["fixed_parameters"] = dict(self.fixed_parameters)
        return out

    def save(self, path: str | Path) -> Path:
        """Write the map as JSON."""
        path = Path(path)
        path.write_text(json.dumps(self.to_dict(), indent=2) + "\n")
        return path


def connection_map_from_dict(data: Mapping[str, Any], source: Path | None = None) -> ConnectionMap:
    """Parse the structure of a map file (see the module documentation)."""
    where = f"{source}: " if source else ""
    if not isinstance(data, Mapping):
        raise ConnectionMapError(f"{where}a connection map is an object")
    fmt = data.get("format", FORMAT_NAME)
    if fmt != FORMAT_NAME:
        raise ConnectionMapError(f"{where}format {fmt!r}, expected {FORMAT_NAME!r}")
    version = data.get("version", FORMAT_VERSION)
    if version != FORMAT_VERSION:
        raise ConnectionMapError(f"{where}version {version!r}, this reader handles {FORMAT_VERSION}")
    unknown = set(data) - {
        "format",
        "version",
        "description",
        "model_identifier",
        "inputs",
        "outputs",
        "parameters",
        "fixed_parameters",
    }
    if unknown:
        raise ConnectionMapError(f"{where}unknown keys {sorted(unknown)}")
    try:
        inputs_spec = dict(data.get("inputs") or {})
        outputs_spec = dict(data.get("outputs") or {})
        for role in REQUIRED_INPUTS:
            if _absent(inputs_spec.get(role)):
                raise ConnectionMapError(f"input {role!r} is required")
        for role in REQUIRED_OUTPUTS:
            if _absent(outputs_spec.get(role)):
                raise ConnectionMapError(f"output {role!r} is required")
        extra_inputs = set(inputs_spec) - set(REQUIRED_INPUTS) - set(OPTIONAL_INPUTS)
        if extra_inputs:
            raise ConnectionMapError(
                f"unknown input roles {sorted(extra_inputs)}; the master drives "
                f"{', '.join(REQUIRED_INPUTS + OPTIONAL_INPUTS)} (set others with fixed_parameters)"
            )
        inputs = {r: _parse_signal(r, s, False) for r, s in inputs_spec.items() if not _absent(s)}
        outputs = {r: _parse_signal(r, s, r in HEADING_ROLES) for r, s in outputs_spec.items() if not _absent(s)}
        if "heading_measured" not in outputs:  # no sensor model: the controller gets the true heading
            outputs["heading_measured"] = replace(outputs["heading"], role="heading_measured")
        parameters = {
            name: (None if _absent(s) else _parse_signal(name, s, False))
            for name, s in dict(data.get("parameters") or {}).items()
        }
        fixed = dict(data.get("fixed_parameters") or {})
        for name, value in fixed.items():
            if not isinstance(value, (int, float, str, bool)):
                raise ConnectionMapError(f"fixed parameter {name}: {value!r} is not a scalar")
    except ConnectionMapError as exc:
        raise ConnectionMapError(f"{where}{exc}") from None
    return ConnectionMap(
        inputs=inputs,
        outputs=outputs,
        parameters=parameters,
        fixed_parameters=fixed,
        model_identifier=data.get("model_identifier"),
        description=str(data.get("description", "")),
        source=source,
    )


def load_connection_map(path: str | Path) -> ConnectionMap:
    """Read a connection map file (``.json``, or ``.toml`` with the same structure)."""
    path = Path(path)
    try:
        if path.suffix.lower() == ".toml":
            import tomllib

            data = tomllib.loads(path.read_text())
        else:
            data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ConnectionMapError(f"{path}: cannot read the connection map: {exc}") from exc
    return connection_map_from_dict(data, source=path)


def default_connection_map() -> ConnectionMap:
    """The identity map on ``AuvHeadingPlant`` (the master's default)."""
    positive = HeadingConvention.POSITIVE
    return ConnectionMap(
        inputs={
            "rudder_command": Signal("rudder_command", "rudder_command", unit="rad"),
            "sea_state": Signal("sea_state", "sea_state"),
        },
        outputs={
            "heading": Signal("heading", "heading", unit="rad", convention=positive),
            "heading_measured": Signal("heading_measured", "heading_measured", unit="rad", convention=positive),
        },
        # No model_identifier: any plant with these variables fits (as before plant swap).
        description="AuvHeadingPlant as it is: SI units, heading wrapped to [0, 2 pi) (identity)",
    )


def resolve_connection_map(connection_map: "ConnectionMap | str | Path | None") -> ConnectionMap:
    """A map object, a map file path, or None (the default identity map)."""
    if connection_map is None:
        return default_connection_map()
    if isinstance(connection_map, ConnectionMap):
        return connection_map
    return load_connection_map(connection_map)


__all__ = [
    "ConnectionMap",
    "ConnectionMapError",
    "HeadingConvention",
    "Signal",
    "connection_map_from_dict",
    "default_connection_map",
    "load_connection_map",
    "resolve_connection_map",
]
