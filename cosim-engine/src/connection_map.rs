//! Connection maps: which plant variable plays each of the master's roles,
//! and how its values convert (`vendor = scale * canonical + offset`).
//!
//! The file format is the Python master's (documented at the top of
//! `scripts/auvsim/connection_map.py`): a JSON object, or a TOML document
//! with the same structure (where `false` or `""` stands for JSON's `null`).
//! This module reads it as `auvsim.connection_map.connection_map_from_dict`
//! does, refusing what it refuses with the same messages, checks a map
//! against the plant's modelDescription as `ConnectionMap.check` does, and
//! translates the canonical plant parameters of a run as
//! `ConnectionMap.translate_parameters` and `cosim.parameter_groups` do.
//! The scales are computed with the same floating-point operations as
//! Python's, so a converted value has the same bits.

use crate::description::{ModelDescription, VarType};
use crate::master::{Conversion, ParameterGroup, Roles, Target, Value};
use serde_json::Value as Json;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Identifier expected in the `format` field of a map.
pub const FORMAT_NAME: &str = "auvsim.connection_map";
/// Version of the file format this module reads.
pub const FORMAT_VERSION: i64 = 1;

/// Units understood by `"unit"`: name, SI unit, factor to SI.
pub const UNITS: [(&str, &str, f64); 13] = [
    ("rad", "rad", 1.0),
    ("deg", "rad", PI / 180.0),
    ("rad/s", "rad/s", 1.0),
    ("deg/s", "rad/s", PI / 180.0),
    ("rad/s2", "rad/s2", 1.0),
    ("deg/s2", "rad/s2", PI / 180.0),
    ("m", "m", 1.0),
    ("m/s", "m/s", 1.0),
    ("kn", "m/s", 1852.0 / 3600.0),
    ("s", "s", 1.0),
    ("N", "N", 1.0),
    ("N.m", "N.m", 1.0),
    ("1", "1", 1.0),
];

/// Unit of each canonical role the master knows (others: give `scale`).
pub const CANONICAL_UNITS: [(&str, &str); 15] = [
    ("rudder_command", "rad"),
    ("sea_state", "1"),
    ("heading", "rad"),
    ("heading_measured", "rad"),
    ("yaw_rate", "rad/s"),
    ("rudder_angle", "rad"),
    ("sway_velocity", "m/s"),
    ("surge_velocity", "m/s"),
    ("initial_heading", "rad"),
    ("rudder_limit", "rad"),
    ("wave_yaw_moment", "N.m"),
    ("significant_wave_height", "m"),
    ("current_speed", "m/s"),
    ("north", "m"),
    ("east", "m"),
];

/// Roles whose values are headings (they take a convention).
pub const HEADING_ROLES: [&str; 2] = ["heading", "heading_measured"];
pub const REQUIRED_INPUTS: [&str; 1] = ["rudder_command"];
pub const OPTIONAL_INPUTS: [&str; 1] = ["sea_state"];
pub const REQUIRED_OUTPUTS: [&str; 1] = ["heading"];

const MAP_KEYS: [&str; 8] = [
    "format",
    "version",
    "description",
    "model_identifier",
    "inputs",
    "outputs",
    "parameters",
    "fixed_parameters",
];
const SIGNAL_KEYS: [&str; 6] = [
    "variable",
    "unit",
    "scale",
    "offset",
    "convention",
    "description",
];

fn unit_factor(unit: &str) -> Option<(&'static str, f64)> {
    UNITS
        .iter()
        .find(|(name, _, _)| *name == unit)
        .map(|&(_, si, factor)| (si, factor))
}

fn canonical_unit(role: &str) -> Option<&'static str> {
    CANONICAL_UNITS
        .iter()
        .find(|(r, _)| *r == role)
        .map(|&(_, unit)| unit)
}

/// How a plant reports its heading (in its own units).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeadingConvention {
    /// Wrapped to [0, one turn).
    Positive,
    /// Wrapped to (-half a turn, half a turn].
    Signed,
    /// Continuous, any value (not checked).
    Unwrapped,
}

impl HeadingConvention {
    /// The Python enum's value.
    pub fn value(self) -> &'static str {
        match self {
            HeadingConvention::Positive => "[0,360)",
            HeadingConvention::Signed => "(-180,180]",
            HeadingConvention::Unwrapped => "unwrapped",
        }
    }

    /// A convention from its text (whitespace and case ignored, with the
    /// Python reader's aliases).
    pub fn parse(text: &str) -> Result<HeadingConvention, String> {
        let key: String = text.to_lowercase().split_whitespace().collect();
        match key.as_str() {
            "[0,360)" | "[0,2pi)" | "positive" => Ok(HeadingConvention::Positive),
            "(-180,180]" | "(-pi,pi]" | "signed" => Ok(HeadingConvention::Signed),
            "unwrapped" | "any" => Ok(HeadingConvention::Unwrapped),
            _ => Err(HeadingConvention::unknown(&py_repr_str(text))),
        }
    }

    /// The message for an unknown convention (`shown`: its Python repr).
    fn unknown(shown: &str) -> String {
        format!(
            "unknown heading convention {shown}; use \"[0,360)\", \"(-180,180]\" or \"unwrapped\""
        )
    }
}

/// One role mapped to one vendor variable: `vendor = scale * canonical + offset`.
#[derive(Clone, Debug, PartialEq)]
pub struct Signal {
    pub role: String,
    pub variable: String,
    pub scale: f64,
    pub offset: f64,
    pub unit: Option<String>,
    /// Heading roles only.
    pub convention: Option<HeadingConvention>,
}

impl Signal {
    /// True when the conversion changes nothing.
    pub fn is_identity(&self) -> bool {
        self.scale == 1.0 && self.offset == 0.0
    }

    /// A canonical (SI) value in the vendor's units (Python's `to_vendor`).
    pub fn to_vendor(&self, canonical: f64) -> f64 {
        if self.is_identity() {
            canonical
        } else {
            canonical * self.scale + self.offset
        }
    }
}

/// A plant's connection map (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct ConnectionMap {
    pub rudder: Signal,
    pub sea_state: Option<Signal>,
    /// The output roles in document order, `heading_measured` last when the
    /// map does not give it (then it is the `heading` signal).
    pub outputs: Vec<Signal>,
    /// Canonical parameter names in document order; None drops the parameter.
    pub parameters: Vec<(String, Option<Signal>)>,
    /// Vendor variable names and raw values (numbers, strings, booleans).
    pub fixed_parameters: Vec<(String, Json)>,
    pub model_identifier: Option<String>,
    pub description: String,
    /// The file it was read from (named in messages).
    pub source: Option<PathBuf>,
}

/// `null` (JSON) or `false` / `""` (TOML has no null): the role is not mapped.
fn absent(spec: Option<&Json>) -> bool {
    matches!(spec, None | Some(Json::Null) | Some(Json::Bool(false)))
        || matches!(spec, Some(Json::String(s)) if s.is_empty())
}

/// Python's truth value of a JSON value.
fn truthy(value: &Json) -> bool {
    match value {
        Json::Null => false,
        Json::Bool(b) => *b,
        Json::Number(n) => n.as_f64().is_some_and(|x| x != 0.0),
        Json::String(s) => !s.is_empty(),
        Json::Array(a) => !a.is_empty(),
        Json::Object(o) => !o.is_empty(),
    }
}

/// Python's `dict(data.get(key) or {})`: an object, or nothing when falsy.
fn section<'a>(
    data: &'a serde_json::Map<String, Json>,
    key: &str,
) -> Result<Vec<(&'a str, &'a Json)>, String> {
    match data.get(key) {
        Some(Json::Object(o)) => Ok(o.iter().map(|(k, v)| (k.as_str(), v)).collect()),
        Some(other) if truthy(other) => {
            Err(format!("{key}: expected an object, got {}", py_repr(other)))
        }
        _ => Ok(Vec::new()),
    }
}

/// The spec of `role` in a section.
fn get<'a>(spec: &[(&str, &'a Json)], role: &str) -> Option<&'a Json> {
    spec.iter().find(|(r, _)| *r == role).map(|&(_, s)| s)
}

/// `['a', 'b']`: the sorted keys of `object` not in `known`, as Python lists them.
fn unknown_keys(object: &serde_json::Map<String, Json>, known: &[&str]) -> Option<String> {
    let mut unknown: Vec<&str> = object
        .keys()
        .map(String::as_str)
        .filter(|k| !known.contains(k))
        .collect();
    if unknown.is_empty() {
        return None;
    }
    unknown.sort_unstable();
    let items: Vec<String> = unknown.iter().map(|k| py_repr_str(k)).collect();
    Some(format!("[{}]", items.join(", ")))
}

/// Python's `float(value)` of a JSON value.
fn py_float(role: &str, key: &str, value: &Json) -> Result<f64, String> {
    match value {
        Json::Number(n) => n
            .as_f64()
            .ok_or_else(|| format!("{role}: {key} {n} is out of range")),
        Json::Bool(b) => Ok(f64::from(u8::from(*b))),
        Json::String(s) => s.trim().parse::<f64>().map_err(|_| {
            format!(
                "{role}: {key}: could not convert string to float: {}",
                py_repr_str(s)
            )
        }),
        other => Err(format!(
            "{role}: {key} must be a number, got {}",
            py_repr(other)
        )),
    }
}

/// `scale` of a vendor `unit` for `role` (vendor = scale * canonical SI).
fn unit_scale(role: &str, unit: &Json) -> Result<f64, String> {
    let known = unit.as_str().and_then(unit_factor);
    let Some((si, factor)) = known else {
        let names: Vec<&str> = UNITS.iter().map(|(name, _, _)| *name).collect();
        return Err(format!(
            "{role}: unknown unit {}; known: {} (or give scale)",
            py_repr(unit),
            names.join(", ")
        ));
    };
    if let Some(canonical) = canonical_unit(role) {
        let canonical_si = unit_factor(canonical).map(|(si, _)| si);
        if canonical_si != Some(si) {
            return Err(format!(
                "{role}: unit {} is not a {canonical} quantity",
                py_repr(unit)
            ));
        }
    }
    Ok(1.0 / factor)
}

fn parse_signal(role: &str, spec: &Json, heading: bool) -> Result<Signal, String> {
    let named;
    let spec = match spec {
        Json::String(variable) => {
            named = serde_json::json!({ "variable": variable });
            &named
        }
        other => other,
    };
    let Json::Object(spec) = spec else {
        return Err(format!(
            "{role}: expected a variable name or an object, got {}",
            py_repr(spec)
        ));
    };
    if let Some(unknown) = unknown_keys(spec, &SIGNAL_KEYS) {
        return Err(format!("{role}: unknown keys {unknown}"));
    }
    let variable = match spec.get("variable") {
        Some(Json::String(v)) if !v.is_empty() => v.clone(),
        _ => {
            return Err(format!(
                "{role}: 'variable' (the vendor's variable name) is required"
            ))
        }
    };
    let unit = spec.get("unit").filter(|u| !u.is_null());
    let (scale, offset) = if spec.contains_key("scale") || spec.contains_key("offset") {
        let scale = spec
            .get("scale")
            .map_or(Ok(1.0), |v| py_float(role, "scale", v))?;
        let offset = spec
            .get("offset")
            .map_or(Ok(0.0), |v| py_float(role, "offset", v))?;
        if let Some(unit) = unit {
            if unit.as_str().and_then(unit_factor).is_none() {
                return Err(format!("{role}: unknown unit {}", py_repr(unit)));
            }
        }
        (scale, offset)
    } else {
        (unit.map_or(Ok(1.0), |u| unit_scale(role, u))?, 0.0)
    };
    if !(scale.is_finite() && scale != 0.0 && offset.is_finite()) {
        return Err(format!(
            "{role}: scale must be finite and non-zero, offset finite"
        ));
    }
    let convention = if heading {
        let convention = match spec.get("convention") {
            None => Ok(HeadingConvention::Unwrapped),
            // Python's `parse(str(text))`, whose message shows `repr(text)`.
            Some(text) => HeadingConvention::parse(&py_str(text))
                .map_err(|_| HeadingConvention::unknown(&py_repr(text))),
        };
        Some(convention.map_err(|e| format!("{role}: {e}"))?)
    } else if spec.contains_key("convention") {
        return Err(format!(
            "{role}: 'convention' applies to heading roles only"
        ));
    } else {
        None
    };
    Ok(Signal {
        role: role.to_string(),
        variable,
        scale,
        offset,
        // A unit that is not a known name was refused above.
        unit: unit.and_then(Json::as_str).map(str::to_string),
        convention,
    })
}

impl ConnectionMap {
    /// Parse the structure of a map file; `source` (the file) prefixes the messages.
    pub fn from_value(data: &Json, source: Option<&Path>) -> Result<ConnectionMap, String> {
        let place = source.map_or_else(String::new, |s| format!("{}: ", s.display()));
        Self::parse(data, source).map_err(|e| format!("{place}{e}"))
    }

    /// Parse a map from its JSON text.
    pub fn from_json(text: &str) -> Result<ConnectionMap, String> {
        let data: Json = serde_json::from_str(text)
            .map_err(|e| format!("cannot read the connection map: {e}"))?;
        Self::from_value(&data, None)
    }

    /// Read a map file: `.toml` (the same structure), else JSON.
    pub fn load(path: impl AsRef<Path>) -> Result<ConnectionMap, String> {
        let path = path.as_ref();
        let cannot = |e: &dyn std::fmt::Display| {
            format!("{}: cannot read the connection map: {e}", path.display())
        };
        let text = std::fs::read_to_string(path).map_err(|e| cannot(&e))?;
        let is_toml = path
            .extension()
            .is_some_and(|e| e.to_string_lossy().to_lowercase() == "toml");
        let data = if is_toml {
            let table: toml::Table = toml::from_str(&text).map_err(|e| cannot(&e))?;
            toml_to_json(toml::Value::Table(table))
        } else {
            serde_json::from_str(&text).map_err(|e| cannot(&e))?
        };
        Self::from_value(&data, Some(path))
    }

    fn parse(data: &Json, source: Option<&Path>) -> Result<ConnectionMap, String> {
        let Json::Object(data) = data else {
            return Err("a connection map is an object".into());
        };
        if let Some(format) = data.get("format") {
            if format.as_str() != Some(FORMAT_NAME) {
                return Err(format!(
                    "format {}, expected {}",
                    py_repr(format),
                    py_repr_str(FORMAT_NAME)
                ));
            }
        }
        if let Some(version) = data.get("version") {
            // Python's `version != 1`: 1.0 and true are 1 too.
            let one = match version {
                Json::Number(n) => n.as_f64() == Some(FORMAT_VERSION as f64),
                Json::Bool(b) => *b,
                _ => false,
            };
            if !one {
                return Err(format!(
                    "version {}, this reader handles {FORMAT_VERSION}",
                    py_repr(version)
                ));
            }
        }
        if let Some(unknown) = unknown_keys(data, &MAP_KEYS) {
            return Err(format!("unknown keys {unknown}"));
        }
        let inputs_spec = section(data, "inputs")?;
        let outputs_spec = section(data, "outputs")?;
        for role in REQUIRED_INPUTS {
            if absent(get(&inputs_spec, role)) {
                return Err(format!("input {} is required", py_repr_str(role)));
            }
        }
        for role in REQUIRED_OUTPUTS {
            if absent(get(&outputs_spec, role)) {
                return Err(format!("output {} is required", py_repr_str(role)));
            }
        }
        let mut extra: Vec<&str> = inputs_spec
            .iter()
            .map(|&(r, _)| r)
            .filter(|r| !REQUIRED_INPUTS.contains(r) && !OPTIONAL_INPUTS.contains(r))
            .collect();
        if !extra.is_empty() {
            extra.sort_unstable();
            let items: Vec<String> = extra.iter().map(|r| py_repr_str(r)).collect();
            let driven: Vec<&str> = REQUIRED_INPUTS
                .iter()
                .chain(&OPTIONAL_INPUTS)
                .copied()
                .collect();
            return Err(format!(
                "unknown input roles [{}]; the master drives {} (set others with fixed_parameters)",
                items.join(", "),
                driven.join(", ")
            ));
        }
        let mut rudder = None;
        let mut sea_state = None;
        for &(role, spec) in &inputs_spec {
            if !absent(Some(spec)) {
                let signal = parse_signal(role, spec, false)?;
                if role == "rudder_command" {
                    rudder = Some(signal);
                } else {
                    sea_state = Some(signal);
                }
            }
        }
        let rudder = rudder.expect("required above");
        let mut outputs = Vec::new();
        for &(role, spec) in &outputs_spec {
            if !absent(Some(spec)) {
                outputs.push(parse_signal(role, spec, HEADING_ROLES.contains(&role))?);
            }
        }
        if !outputs.iter().any(|s| s.role == "heading_measured") {
            // No sensor model: the controller gets the true heading.
            let heading = outputs.iter().find(|s| s.role == "heading");
            let mut measured = heading.expect("required above").clone();
            measured.role = "heading_measured".into();
            outputs.push(measured);
        }
        let mut parameters = Vec::new();
        for (name, spec) in section(data, "parameters")? {
            let signal = if absent(Some(spec)) {
                None
            } else {
                Some(parse_signal(name, spec, false)?)
            };
            parameters.push((name.to_string(), signal));
        }
        let mut fixed_parameters = Vec::new();
        for (name, value) in section(data, "fixed_parameters")? {
            if !matches!(value, Json::Number(_) | Json::String(_) | Json::Bool(_)) {
                return Err(format!(
                    "fixed parameter {name}: {} is not a scalar",
                    py_repr(value)
                ));
            }
            fixed_parameters.push((name.to_string(), value.clone()));
        }
        let model_identifier = match data.get("model_identifier") {
            None | Some(Json::Null) => None,
            Some(Json::String(s)) => (!s.is_empty()).then(|| s.clone()),
            Some(other) => {
                return Err(format!(
                    "model_identifier: expected a string, got {}",
                    py_repr(other)
                ))
            }
        };
        Ok(ConnectionMap {
            rudder,
            sea_state,
            outputs,
            parameters,
            fixed_parameters,
            model_identifier,
            description: data.get("description").map_or_else(String::new, py_str),
            source: source.map(Path::to_path_buf),
        })
    }

    /// The output signal of `role`.
    pub fn output(&self, role: &str) -> Option<&Signal> {
        self.outputs.iter().find(|s| s.role == role)
    }

    pub fn heading(&self) -> &Signal {
        self.output("heading").expect("a parsed map has a heading")
    }

    pub fn heading_measured(&self) -> &Signal {
        self.output("heading_measured")
            .expect("a parsed map has a measured heading")
    }

    /// The coupled roles, with the conversion of the master's loop (None:
    /// the identity with a [0, 2 pi) measured heading, whose values are copied).
    pub fn roles(&self) -> Roles {
        let (rudder, measured) = (&self.rudder, self.heading_measured());
        let copies = rudder.is_identity()
            && measured.is_identity()
            && measured.convention == Some(HeadingConvention::Positive);
        Roles {
            rudder_command: rudder.variable.clone(),
            sea_state: self.sea_state.as_ref().map(|s| s.variable.clone()),
            heading_measured: measured.variable.clone(),
            conversion: (!copies).then_some(Conversion {
                heading_scale: measured.scale,
                heading_offset: measured.offset,
                rudder_scale: rudder.scale,
                rudder_offset: rudder.offset,
            }),
        }
    }

    /// Check the map against the plant's modelDescription; the error lists
    /// every problem.
    pub fn check(&self, description: &ModelDescription) -> Result<(), String> {
        let mut problems: Vec<String> = Vec::new();
        let fmu_id = description.co_simulation_identifier.as_str();
        if let Some(id) = &self.model_identifier {
            if !fmu_id.is_empty() && id != fmu_id {
                problems.push(format!(
                    "the map is for {}, the FMU is {}",
                    py_repr_str(id),
                    py_repr_str(fmu_id)
                ));
            }
        }
        let mut fits = |signal: &Signal, causalities: &[&str], types: &[&str], what: &str| {
            let (role, name) = (&signal.role, &signal.variable);
            let Some(var) = description.variable(name) else {
                problems.push(format!(
                    "{what} {role}: the FMU has no variable {}",
                    py_repr_str(name)
                ));
                return;
            };
            if !causalities.contains(&var.causality.as_str()) {
                problems.push(format!(
                    "{what} {role}: {name} has causality {}, expected {}",
                    var.causality,
                    causalities.join(" or ")
                ));
            }
            let type_name = var.var_type.name();
            let kind = match var.var_type {
                VarType::Enumeration => VarType::Integer,
                other => other,
            };
            if !types.contains(&type_name) && !types.contains(&kind.name()) {
                problems.push(format!(
                    "{what} {role}: {name} is {type_name}, expected {}",
                    types.join("/")
                ));
            } else if kind != VarType::Real && !signal.is_identity() {
                problems.push(format!(
                    "{what} {role}: {name} is {type_name}; only Real converts"
                ));
            }
            if let (Some(unit), Some(declared)) = (&signal.unit, &var.unit) {
                if !declared.is_empty() && declared != unit {
                    problems.push(format!(
                        "{what} {role}: the map says {}, the FMU declares {name} in {}",
                        py_repr_str(unit),
                        py_repr_str(declared)
                    ));
                }
            }
        };
        fits(&self.rudder, &["input"], &["Real"], "input");
        if let Some(sea_state) = &self.sea_state {
            fits(sea_state, &["input"], &["Integer", "Enumeration"], "input");
        }
        for signal in &self.outputs {
            fits(signal, &["output"], &["Real"], "output");
        }
        for signal in self.parameters.iter().filter_map(|(_, s)| s.as_ref()) {
            fits(
                signal,
                &["parameter", "input"],
                &["Real", "Integer", "Boolean", "Enumeration", "String"],
                "parameter",
            );
        }
        for (name, _) in &self.fixed_parameters {
            match description.variable(name) {
                None => problems.push(format!(
                    "fixed parameter: the FMU has no variable {}",
                    py_repr_str(name)
                )),
                Some(var) if !["parameter", "input"].contains(&var.causality.as_str()) => problems
                    .push(format!(
                        "fixed parameter {name} has causality {}",
                        var.causality
                    )),
                Some(_) => {}
            }
        }
        if problems.is_empty() {
            return Ok(());
        }
        let place = self
            .source
            .as_ref()
            .map_or_else(String::new, |s| format!(" ({})", s.display()));
        Err(format!(
            "connection map does not fit the plant FMU{place}:\n  {}",
            problems.join("\n  ")
        ))
    }

    /// Canonical parameter names and values -> the vendor's: mapped names
    /// are renamed and converted, names mapped to null are dropped, other
    /// names pass unchanged; with `declared`, names the plant does not
    /// declare are dropped (the `plant_parameters_if_declared` semantics).
    pub fn translate_parameters(
        &self,
        values: &[(String, Value)],
        declared: Option<&ModelDescription>,
    ) -> Result<Vec<(String, Value)>, String> {
        let mut out: Vec<(String, Value)> = Vec::with_capacity(values.len());
        for (name, value) in values {
            let (vendor_name, value) = match self.parameters.iter().find(|(n, _)| n == name) {
                Some((_, None)) => continue,
                Some((_, Some(signal))) => {
                    let value = if signal.is_identity() {
                        *value
                    } else {
                        let x = match *value {
                            Value::Real(x) => x,
                            Value::Integer(i) => i as f64,
                            Value::Boolean(b) => {
                                return Err(format!(
                                    "parameter {name}: cannot convert {}",
                                    if b { "True" } else { "False" }
                                ))
                            }
                        };
                        Value::Real(signal.to_vendor(x))
                    };
                    (&signal.variable, value)
                }
                None => (name, *value),
            };
            if declared.is_some_and(|d| d.variable(vendor_name).is_none()) {
                continue;
            }
            // A dict's assignment: a repeated name keeps its first place.
            match out.iter_mut().find(|(n, _)| n == vendor_name) {
                Some((_, v)) => *v = value,
                None => out.push((vendor_name.clone(), value)),
            }
        }
        Ok(out)
    }

    /// The fixed parameters as the engine sets them (numbers and booleans).
    pub fn fixed_values(&self) -> Result<Vec<(String, Value)>, String> {
        self.fixed_parameters
            .iter()
            .map(|(name, value)| {
                json_value(value).map(|v| (name.clone(), v)).ok_or_else(|| {
                    format!(
                        "fixed parameter {name}: the engine sets numbers and booleans, got {} \
                             (the Python master sets other values)",
                        py_repr(value)
                    )
                })
            })
            .collect()
    }

    /// The parameter groups of a run, in the order they are set (the Python
    /// master's `cosim.parameter_groups`): the map's fixed parameters, the
    /// plant parameters the plant declares, the plant parameters (both
    /// translated), the controller parameters.
    pub fn parameter_groups(
        &self,
        plant: &ModelDescription,
        plant_if_declared: &[(String, Value)],
        plant_parameters: &[(String, Value)],
        controller_parameters: &[(String, Value)],
    ) -> Result<Vec<ParameterGroup>, String> {
        let group = |target, values| ParameterGroup { target, values };
        Ok(vec![
            group(Target::Plant, self.fixed_values()?),
            group(
                Target::Plant,
                self.translate_parameters(plant_if_declared, Some(plant))?,
            ),
            group(
                Target::Plant,
                self.translate_parameters(plant_parameters, None)?,
            ),
            group(Target::Controller, controller_parameters.to_vec()),
        ])
    }
}

/// A JSON number or boolean as a parameter value (an integral number is an
/// Integer, as Python's `int`); None for anything else.
pub fn json_value(value: &Json) -> Option<Value> {
    match value {
        Json::Bool(b) => Some(Value::Boolean(*b)),
        Json::Number(n) => match n.as_i64() {
            Some(i) => Some(Value::Integer(i)),
            None => n.as_f64().map(Value::Real),
        },
        _ => None,
    }
}

/// A TOML document as the JSON structure Python's `tomllib` gives (a
/// non-finite float becomes its Python text, which `float()` reads back;
/// a date-time its TOML text).
pub fn toml_to_json(value: toml::Value) -> Json {
    match value {
        toml::Value::String(s) => Json::String(s),
        toml::Value::Integer(i) => Json::from(i),
        toml::Value::Float(x) => serde_json::Number::from_f64(x)
            .map_or_else(|| Json::String(py_float_repr(x)), Json::Number),
        toml::Value::Boolean(b) => Json::Bool(b),
        toml::Value::Datetime(d) => Json::String(d.to_string()),
        toml::Value::Array(a) => Json::Array(a.into_iter().map(toml_to_json).collect()),
        toml::Value::Table(t) => {
            Json::Object(t.into_iter().map(|(k, v)| (k, toml_to_json(v))).collect())
        }
    }
}

/// Python's `repr` of a string.
fn py_repr_str(s: &str) -> String {
    let quote = if s.contains('\'') && !s.contains('"') {
        '"'
    } else {
        '\''
    };
    let mut out = String::with_capacity(s.len() + 2);
    out.push(quote);
    for c in s.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if c == quote => {
                out.push('\\');
                out.push(c);
            }
            c if (c as u32) < 0x20 || c as u32 == 0x7f => {
                let _ = write!(out, "\\x{:02x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push(quote);
    out
}

/// Python's `repr` of a float.
fn py_float_repr(x: f64) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.into();
    }
    let sci = format!("{x:e}");
    let (mantissa, exponent) = sci.split_once('e').expect("{:e} has an exponent");
    let exponent: i32 = exponent.parse().expect("an integer exponent");
    if (-4..16).contains(&exponent) {
        let fixed = format!("{x}");
        if fixed.contains('.') {
            fixed
        } else {
            fixed + ".0"
        }
    } else {
        let sign = if exponent < 0 { '-' } else { '+' };
        format!("{mantissa}e{sign}{:02}", exponent.abs())
    }
}

/// Python's `repr` of the value `json.loads` gives.
fn py_repr(value: &Json) -> String {
    match value {
        Json::Null => "None".into(),
        Json::Bool(b) => if *b { "True" } else { "False" }.into(),
        Json::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.to_string(),
            (None, Some(u)) => u.to_string(),
            _ => py_float_repr(n.as_f64().unwrap_or(f64::NAN)),
        },
        Json::String(s) => py_repr_str(s),
        Json::Array(a) => {
            let items: Vec<String> = a.iter().map(py_repr).collect();
            format!("[{}]", items.join(", "))
        }
        Json::Object(o) => {
            let items: Vec<String> = o
                .iter()
                .map(|(k, v)| format!("{}: {}", py_repr_str(k), py_repr(v)))
                .collect();
            format!("{{{}}}", items.join(", "))
        }
    }
}

/// Python's `str` of the value `json.loads` gives.
fn py_str(value: &Json) -> String {
    match value {
        Json::String(s) => s.clone(),
        other => py_repr(other),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    const NOMOTO: &str = include_str!("../../interop/plant_swap/NomotoHeadingPlant.map.json");
    const IDENTITY: &str = include_str!("../../interop/plant_swap/AuvHeadingPlant.map.json");

    /// A plant like the Nomoto one, with a declared type and wrong-unit traps.
    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="N" guid="{1}" generationTool="T">
  <CoSimulation modelIdentifier="NomotoHeadingPlant"/>
  <TypeDefinitions>
    <SimpleType name="Degrees"><Real unit="deg"/></SimpleType>
    <SimpleType name="Radians"><Real unit="rad"/></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="RudderAngleDeg" valueReference="1" causality="input"><Real unit="deg" start="0"/></ScalarVariable>
    <ScalarVariable name="HeadingDeg" valueReference="2" causality="output"><Real declaredType="Degrees"/></ScalarVariable>
    <ScalarVariable name="HeadingRateDegS" valueReference="3" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="InitialHeadingDeg" valueReference="4" causality="parameter"><Real unit="" declaredType="Radians" start="0"/></ScalarVariable>
    <ScalarVariable name="RudderLimitDeg" valueReference="5" causality="parameter"><Real start="25"/></ScalarVariable>
    <ScalarVariable name="NomotoGain" valueReference="6" causality="parameter"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="NomotoTimeConstant" valueReference="7" causality="parameter"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="Sea" valueReference="8" causality="input"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="HeadingRad" valueReference="9" causality="output"><Real declaredType="Radians"/></ScalarVariable>
    <ScalarVariable name="Mode" valueReference="10" causality="local"><Enumeration declaredType="M"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;

    fn description() -> ModelDescription {
        ModelDescription::parse(XML).unwrap()
    }

    fn nomoto() -> ConnectionMap {
        ConnectionMap::from_json(NOMOTO).unwrap()
    }

    /// A minimal valid document, with `edit` applied.
    fn minimal(edit: impl FnOnce(&mut Json)) -> Result<ConnectionMap, String> {
        let mut doc = json!({"inputs": {"rudder_command": "r"}, "outputs": {"heading": "h"}});
        edit(&mut doc);
        ConnectionMap::from_value(&doc, None)
    }

    fn refused(edit: impl FnOnce(&mut Json)) -> String {
        minimal(edit).expect_err("the map should be refused")
    }

    #[test]
    fn the_nomoto_map_parses_with_its_roles_scales_and_parameters() {
        let map = nomoto();
        assert_eq!(map.model_identifier.as_deref(), Some("NomotoHeadingPlant"));
        assert!(map.description.starts_with("NomotoHeadingPlant (pythonfmu"));
        assert_eq!(map.rudder.variable, "RudderAngleDeg");
        assert_eq!(map.rudder.unit.as_deref(), Some("deg"));
        assert_eq!(map.sea_state, None);
        let roles: Vec<&str> = map.outputs.iter().map(|s| s.role.as_str()).collect();
        assert_eq!(roles, ["heading", "heading_measured", "yaw_rate"]);
        assert_eq!(map.heading().convention, Some(HeadingConvention::Positive));
        assert_eq!(map.output("yaw_rate").unwrap().convention, None);
        let names: Vec<(&str, bool)> = map
            .parameters
            .iter()
            .map(|(n, s)| (n.as_str(), s.is_some()))
            .collect();
        assert_eq!(
            names,
            [
                ("initial_heading", true),
                ("rudder_limit", true),
                ("seed", false)
            ]
        );
        assert_eq!(
            map.fixed_parameters,
            [
                ("NomotoGain".to_string(), json!(0.916)),
                ("NomotoTimeConstant".to_string(), json!(3.91))
            ]
        );
        let roles = map.roles();
        assert_eq!(roles.rudder_command, "RudderAngleDeg");
        assert_eq!(roles.heading_measured, "HeadingDeg");
        assert_eq!(roles.sea_state, None);
        let deg = f64::from_bits(0x404ca5dc1a63c1f8); // Python's 1.0 / (math.pi / 180.0)
        assert_eq!(
            roles.conversion,
            Some(Conversion {
                heading_scale: deg,
                heading_offset: 0.0,
                rudder_scale: deg,
                rudder_offset: 0.0,
            })
        );
    }

    #[test]
    fn the_identity_map_copies_values() {
        let map = ConnectionMap::from_json(IDENTITY).unwrap();
        let roles = map.roles();
        assert_eq!(roles.rudder_command, "rudder_command");
        assert_eq!(roles.sea_state.as_deref(), Some("sea_state"));
        assert_eq!(roles.heading_measured, "heading_measured");
        assert_eq!(roles.conversion, None);
        assert!(map.parameters.is_empty() && map.fixed_parameters.is_empty());
        // An unwrapped measured heading, or any scale, goes through the conversion.
        let map = minimal(|d| d["outputs"]["heading"] = json!({"variable": "h"})).unwrap();
        assert!(map.roles().conversion.is_some());
    }

    #[test]
    fn unit_scales_have_the_bits_of_the_python_values() {
        // struct.pack('<d', 1.0 / factor) of each unit of connection_map.UNITS.
        let expected: [(&str, u64); 13] = [
            ("rad", 0x3ff0000000000000),
            ("deg", 0x404ca5dc1a63c1f8),
            ("rad/s", 0x3ff0000000000000),
            ("deg/s", 0x404ca5dc1a63c1f8),
            ("rad/s2", 0x3ff0000000000000),
            ("deg/s2", 0x404ca5dc1a63c1f8),
            ("m", 0x3ff0000000000000),
            ("m/s", 0x3ff0000000000000),
            ("kn", 0x3fff19fcaeb8ac82),
            ("s", 0x3ff0000000000000),
            ("N", 0x3ff0000000000000),
            ("N.m", 0x3ff0000000000000),
            ("1", 0x3ff0000000000000),
        ];
        assert_eq!(UNITS.len(), expected.len());
        for (unit, bits) in expected {
            // "x" has no canonical unit: any unit goes.
            let map = minimal(|d| d["outputs"]["x"] = json!({"variable": "v", "unit": unit}));
            let scale = map.unwrap().output("x").unwrap().scale;
            assert_eq!(scale.to_bits(), bits, "{unit}");
        }
    }

    #[test]
    fn explicit_scales_and_offsets_are_kept_and_strings_read_as_floats() {
        let map = minimal(|d| {
            d["inputs"]["rudder_command"] =
                json!({"variable": "delta", "scale": -57.29577951308232, "unit": "deg"});
            d["outputs"]["heading"] =
                json!({"variable": "h", "offset": "0.5", "convention": " ( -PI , pi ] "});
        })
        .unwrap();
        assert_eq!(map.rudder.scale, -57.29577951308232);
        assert_eq!(map.rudder.offset, 0.0);
        assert_eq!((map.heading().scale, map.heading().offset), (1.0, 0.5));
        assert_eq!(map.heading().convention, Some(HeadingConvention::Signed));
        // heading_measured defaults to the heading signal.
        let measured = map.heading_measured();
        assert_eq!((measured.variable.as_str(), measured.offset), ("h", 0.5));
        assert_eq!(measured.role, "heading_measured");
    }

    #[test]
    fn heading_conventions_have_the_python_aliases() {
        use HeadingConvention::*;
        for (text, convention) in [
            ("[0,360)", Positive),
            ("[0, 2pi)", Positive),
            ("POSITIVE", Positive),
            ("(-180,180]", Signed),
            ("(-pi,pi]", Signed),
            ("signed", Signed),
            ("unwrapped", Unwrapped),
            ("Any", Unwrapped),
        ] {
            assert_eq!(HeadingConvention::parse(text), Ok(convention), "{text}");
        }
        let map = minimal(|_| {}).unwrap();
        assert_eq!(map.heading().convention, Some(Unwrapped));
    }

    #[test]
    fn version_one_is_also_one_point_zero() {
        assert!(minimal(|d| d["version"] = json!(1.0)).is_ok());
        assert!(minimal(|d| d["format"] = json!(FORMAT_NAME)).is_ok());
    }

    #[test]
    fn every_malformed_map_is_refused_with_the_python_message() {
        assert_eq!(
            ConnectionMap::from_value(&json!([]), None).unwrap_err(),
            "a connection map is an object"
        );
        type Edit = Box<dyn FnOnce(&mut Json)>;
        let cases: Vec<(Edit, &str)> = vec![
            (
                Box::new(|d| d["format"] = json!("x")),
                "format 'x', expected 'auvsim.connection_map'",
            ),
            (
                Box::new(|d| d["version"] = json!(2)),
                "version 2, this reader handles 1",
            ),
            (
                Box::new(|d| {
                    d["foo"] = json!(1);
                    d["bar"] = json!(2);
                }),
                "unknown keys ['bar', 'foo']",
            ),
            (
                Box::new(|d| d["inputs"] = json!({})),
                "input 'rudder_command' is required",
            ),
            (
                Box::new(|d| d["inputs"]["rudder_command"] = json!(null)),
                "input 'rudder_command' is required",
            ),
            (
                Box::new(|d| d["outputs"] = json!({"heading": false})),
                "output 'heading' is required",
            ),
            (
                Box::new(|d| d["inputs"]["wind"] = json!("w")),
                "unknown input roles ['wind']; the master drives rudder_command, sea_state \
                 (set others with fixed_parameters)",
            ),
            (
                Box::new(|d| d["inputs"]["rudder_command"] = json!(5)),
                "rudder_command: expected a variable name or an object, got 5",
            ),
            (
                Box::new(|d| d["inputs"]["rudder_command"] = json!({"variable": "r", "gain": 2})),
                "rudder_command: unknown keys ['gain']",
            ),
            (
                Box::new(|d| d["inputs"]["rudder_command"] = json!({"unit": "deg"})),
                "rudder_command: 'variable' (the vendor's variable name) is required",
            ),
            (
                Box::new(|d| {
                    d["inputs"]["rudder_command"] = json!({"variable": "r", "unit": "furlong"})
                }),
                "rudder_command: unknown unit 'furlong'; known: rad, deg, rad/s, deg/s, rad/s2, \
                 deg/s2, m, m/s, kn, s, N, N.m, 1 (or give scale)",
            ),
            (
                Box::new(|d| {
                    d["inputs"]["rudder_command"] =
                        json!({"variable": "r", "unit": "furlong", "scale": 2})
                }),
                "rudder_command: unknown unit 'furlong'",
            ),
            (
                Box::new(|d| {
                    d["inputs"]["rudder_command"] = json!({"variable": "r", "unit": "m/s"})
                }),
                "rudder_command: unit 'm/s' is not a rad quantity",
            ),
            (
                Box::new(|d| d["inputs"]["rudder_command"] = json!({"variable": "r", "scale": 0})),
                "rudder_command: scale must be finite and non-zero, offset finite",
            ),
            (
                Box::new(|d| {
                    d["inputs"]["rudder_command"] = json!({"variable": "r", "offset": "inf"})
                }),
                "rudder_command: scale must be finite and non-zero, offset finite",
            ),
            (
                Box::new(|d| {
                    d["inputs"]["rudder_command"] = json!({"variable": "r", "scale": null})
                }),
                "rudder_command: scale must be a number, got None",
            ),
            (
                Box::new(|d| {
                    d["outputs"]["heading"] = json!({"variable": "h", "convention": "clockwise"})
                }),
                "heading: unknown heading convention 'clockwise'; use \"[0,360)\", \"(-180,180]\" \
                 or \"unwrapped\"",
            ),
            (
                Box::new(|d| {
                    d["outputs"]["heading"] = json!({"variable": "h", "convention": null})
                }),
                "heading: unknown heading convention None; use \"[0,360)\", \"(-180,180]\" \
                 or \"unwrapped\"",
            ),
            (
                Box::new(|d| {
                    d["inputs"]["rudder_command"] = json!({"variable": "r", "convention": "signed"})
                }),
                "rudder_command: 'convention' applies to heading roles only",
            ),
            (
                Box::new(|d| {
                    d["parameters"] = json!({"initial_heading": {"variable": "i", "unit": "m"}})
                }),
                "initial_heading: unit 'm' is not a rad quantity",
            ),
            (
                Box::new(|d| {
                    d["parameters"] = json!({"seed": {"variable": "s", "convention": "any"}})
                }),
                "seed: 'convention' applies to heading roles only",
            ),
            (
                Box::new(|d| d["fixed_parameters"] = json!({"k": [1]})),
                "fixed parameter k: [1] is not a scalar",
            ),
            (
                Box::new(|d| d["inputs"] = json!("rudder")),
                "inputs: expected an object, got 'rudder'",
            ),
        ];
        for (edit, message) in cases {
            assert_eq!(refused(edit), message);
        }
    }

    #[test]
    fn a_file_names_itself_in_its_messages() {
        let dir = std::env::temp_dir().join(format!("cmap-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("bad.map.json");
        std::fs::write(&path, r#"{"inputs": {}, "outputs": {"heading": "h"}}"#).unwrap();
        let error = ConnectionMap::load(&path).unwrap_err();
        assert_eq!(
            error,
            format!("{}: input 'rudder_command' is required", path.display())
        );
        std::fs::write(&path, "{").unwrap();
        assert!(ConnectionMap::load(&path)
            .unwrap_err()
            .starts_with(&format!(
                "{}: cannot read the connection map: ",
                path.display()
            )));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_toml_map_reads_like_json_with_false_as_null() {
        let dir = std::env::temp_dir().join(format!("cmap-toml-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("nomoto.map.TOML");
        std::fs::write(
            &path,
            r#"format = "auvsim.connection_map"
version = 1
model_identifier = "NomotoHeadingPlant"
[inputs]
rudder_command = { variable = "RudderAngleDeg", unit = "deg" }
sea_state = false
[outputs]
heading = { variable = "HeadingDeg", unit = "deg", convention = "[0,360)" }
heading_measured = { variable = "HeadingDeg", unit = "deg", convention = "[0,360)" }
yaw_rate = { variable = "HeadingRateDegS", unit = "deg/s" }
[parameters]
initial_heading = { variable = "InitialHeadingDeg", unit = "deg" }
rudder_limit = { variable = "RudderLimitDeg", unit = "deg" }
seed = ""
[fixed_parameters]
NomotoGain = 0.916
NomotoTimeConstant = 3.91
"#,
        )
        .unwrap();
        let from_toml = ConnectionMap::load(&path).unwrap();
        assert_eq!(from_toml.source.as_deref(), Some(path.as_path()));
        let from_json = ConnectionMap {
            description: String::new(),
            source: Some(path.clone()),
            ..nomoto()
        };
        assert_eq!(from_toml, from_json);
        // A TOML nan reaches the finite check as Python's float('nan') does.
        std::fs::write(
            &path,
            "[inputs]\nrudder_command = { variable = \"r\", scale = nan }\n[outputs]\nheading = \"h\"\n",
        )
        .unwrap();
        assert!(ConnectionMap::load(&path)
            .unwrap_err()
            .ends_with("rudder_command: scale must be finite and non-zero, offset finite"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_nomoto_map_fits_its_plant() {
        let d = description();
        assert_eq!(
            d.variable("HeadingDeg").unwrap().unit.as_deref(),
            Some("deg")
        );
        assert_eq!(
            d.variable("InitialHeadingDeg").unwrap().unit.as_deref(),
            Some("")
        );
        assert_eq!(d.variable("HeadingRateDegS").unwrap().unit, None);
        nomoto().check(&d).unwrap();
    }

    #[test]
    fn a_map_that_does_not_fit_lists_every_problem() {
        let doc = json!({
            "model_identifier": "Other",
            "inputs": {
                "rudder_command": {"variable": "HeadingDeg", "unit": "deg"},
                "sea_state": {"variable": "Sea", "scale": 2.0},
            },
            "outputs": {
                "heading": {"variable": "Nope", "unit": "deg"},
                "heading_measured": {"variable": "HeadingRad", "unit": "deg"},
                "yaw_rate": {"variable": "Sea"},
            },
            "parameters": {"initial_heading": {"variable": "InitialHeadingDeg", "unit": "deg"}},
            "fixed_parameters": {"Missing": 1, "HeadingRateDegS": 2},
        });
        let map = ConnectionMap::from_value(&doc, Some(Path::new("m.json"))).unwrap();
        let problems = [
            "the map is for 'Other', the FMU is 'NomotoHeadingPlant'",
            "input rudder_command: HeadingDeg has causality output, expected input",
            "input sea_state: Sea is Integer; only Real converts",
            "output heading: the FMU has no variable 'Nope'",
            "output heading_measured: the map says 'deg', the FMU declares HeadingRad in 'rad'",
            "output yaw_rate: Sea has causality input, expected output",
            "output yaw_rate: Sea is Integer, expected Real",
            "fixed parameter: the FMU has no variable 'Missing'",
            "fixed parameter HeadingRateDegS has causality output",
        ];
        assert_eq!(
            map.check(&description()).unwrap_err(),
            format!(
                "connection map does not fit the plant FMU (m.json):\n  {}",
                problems.join("\n  ")
            )
        );
    }

    #[test]
    fn parameters_are_renamed_converted_dropped_or_passed() {
        let map = nomoto();
        let values = vec![
            ("initial_heading".to_string(), Value::Real(PI)),
            ("seed".to_string(), Value::Integer(3)),
            ("NomotoGain".to_string(), Value::Real(1.0)),
            ("rudder_limit".to_string(), Value::Real(0.4363323129985824)),
            ("flag".to_string(), Value::Boolean(true)),
        ];
        // Python: {'InitialHeadingDeg': 180.0, 'NomotoGain': 1.0, 'RudderLimitDeg': 25.0, 'flag': True}
        assert_eq!(
            map.translate_parameters(&values, None).unwrap(),
            [
                ("InitialHeadingDeg".to_string(), Value::Real(180.0)),
                ("NomotoGain".to_string(), Value::Real(1.0)),
                ("RudderLimitDeg".to_string(), Value::Real(25.0)),
                ("flag".to_string(), Value::Boolean(true)),
            ]
        );
        // Only what the plant declares; an integer converts as a float.
        let values = vec![
            ("initial_heading".to_string(), Value::Integer(2)),
            ("flag".to_string(), Value::Boolean(true)),
        ];
        assert_eq!(
            map.translate_parameters(&values, Some(&description()))
                .unwrap(),
            [(
                "InitialHeadingDeg".to_string(),
                Value::Real(f64::from_bits(114.59155902616465f64.to_bits()))
            )]
        );
        let error = map
            .translate_parameters(
                &[("initial_heading".to_string(), Value::Boolean(true))],
                None,
            )
            .unwrap_err();
        assert_eq!(error, "parameter initial_heading: cannot convert True");
        // Two names for one variable: the last value, in the first place (a dict).
        let values = vec![
            ("InitialHeadingDeg".to_string(), Value::Real(1.0)),
            ("NomotoGain".to_string(), Value::Real(2.0)),
            ("initial_heading".to_string(), Value::Real(0.0)),
        ];
        assert_eq!(
            map.translate_parameters(&values, None).unwrap(),
            [
                ("InitialHeadingDeg".to_string(), Value::Real(0.0)),
                ("NomotoGain".to_string(), Value::Real(2.0)),
            ]
        );
    }

    #[test]
    fn a_runs_parameter_groups_come_in_the_python_masters_order() {
        let map = nomoto();
        let groups = map
            .parameter_groups(
                &description(),
                &[
                    ("initial_heading".to_string(), Value::Real(PI)),
                    ("wave_gain".to_string(), Value::Real(2.0)),
                ],
                &[("seed".to_string(), Value::Integer(1))],
                &[("strategy".to_string(), Value::Integer(2))],
            )
            .unwrap();
        let shown: Vec<(Target, String)> = groups.iter().map(|g| (g.target, g.display())).collect();
        assert_eq!(
            shown,
            [
                (
                    Target::Plant,
                    "{'NomotoGain': 0.916, 'NomotoTimeConstant': 3.91}".to_string()
                ),
                (Target::Plant, "{'InitialHeadingDeg': 180.0}".to_string()),
                (Target::Plant, "{}".to_string()),
                (Target::Controller, "{'strategy': 2}".to_string()),
            ]
        );
        let text = minimal(|d| d["fixed_parameters"] = json!({"name": "x"})).unwrap();
        assert_eq!(
            text.fixed_values().unwrap_err(),
            "fixed parameter name: the engine sets numbers and booleans, got 'x' \
             (the Python master sets other values)"
        );
    }

    #[test]
    fn python_reprs() {
        assert_eq!(py_float_repr(1.0), "1.0");
        assert_eq!(py_float_repr(1e16), "1e+16");
        assert_eq!(py_float_repr(1.5e-5), "1.5e-05");
        assert_eq!(py_float_repr(0.0001), "0.0001");
        assert_eq!(py_float_repr(123456.75), "123456.75");
        assert_eq!(py_repr_str("it's"), "\"it's\"");
        assert_eq!(
            py_repr(&json!({"a": [true, null, 2, "b"]})),
            "{'a': [True, None, 2, 'b']}"
        );
    }
}
