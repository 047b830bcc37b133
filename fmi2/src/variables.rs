//! The variable table: one declaration per FMU variable, from which the value
//! references, getters and setters, modelDescription.xml and the HTML
//! documentation are all derived.
//!
//! A table is a `static` slice of [`Variable`], built with `const` builders:
//!
//! ```ignore
//! Variable::real(0, "rudder_command", |m: &Plant| m.rudder_command)
//!     .input(|m, v| m.rudder_command = v)
//!     .unit("rad").display_unit("deg")
//!     .describe("Commanded rudder angle"),
//! ```
//!
//! Start values are not written in the table: they are read from the model's
//! default instance, so the XML can never disagree with the code.

/// FMI 2.0 `causality`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

impl Causality {
    pub fn name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

/// FMI 2.0 `variability`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Variability {
    pub fn name(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// FMI 2.0 `initial`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Initial {
    pub fn name(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// What a setter does with a value outside `[min, max]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutOfRange {
    /// Reject the whole call with `fmi2Error`; nothing changes.
    Reject,
    /// Clamp to the range, log a warning and return `fmi2Warning`.
    Clamp,
}

/// Typed access to the model field behind a variable.
pub enum Access<M> {
    Real {
        get: fn(&M) -> f64,
        set: Option<fn(&mut M, f64)>,
    },
    Integer {
        get: fn(&M) -> i32,
        set: Option<fn(&mut M, i32)>,
    },
    Boolean {
        get: fn(&M) -> bool,
        set: Option<fn(&mut M, bool)>,
    },
}

/// The FMI base type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
}

impl VarType {
    pub fn name(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
        }
    }
}

/// One row of the variable table.
pub struct Variable<M> {
    pub value_reference: u32,
    pub name: &'static str,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub unit: Option<&'static str>,
    pub display_unit: Option<&'static str>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub out_of_range: OutOfRange,
    pub access: Access<M>,
    /// Item names of an Integer variable's codes: an `Enumeration` variable
    /// in the FMI 3.0 description (the FMI 2.0 one keeps the plain Integer).
    pub enumeration: Option<&'static EnumerationType>,
}

/// A named set of codes (FMI 3.0 `EnumerationType`).
#[derive(Debug)]
pub struct EnumerationType {
    pub name: &'static str,
    pub description: &'static str,
    pub items: &'static [EnumerationItem],
}

/// One code of an [`EnumerationType`].
#[derive(Debug)]
pub struct EnumerationItem {
    pub name: &'static str,
    pub value: i32,
    pub description: &'static str,
}

/// Consecutive rows of a table published as one array variable in FMI 3.0
/// (a per-code table: FMI 2.0 has one scalar per element). The array takes
/// the value reference of its first element; the elements' own references
/// are FMI 2.0 only.
#[derive(Debug)]
pub struct ArrayVariable {
    pub name: &'static str,
    pub description: &'static str,
    pub first_value_reference: u32,
    pub len: usize,
}

/// Value reference of FMI 3.0's independent variable `time` (FMI 3.0 wants
/// exactly one; its value is the FMU time, which no table row can read).
/// It is outside every table: table references stay below `u16::MAX`.
pub const FMI3_TIME_VALUE_REFERENCE: u32 = u16::MAX as u32;

impl<M> Variable<M> {
    const fn base(value_reference: u32, name: &'static str, access: Access<M>) -> Self {
        Variable {
            value_reference,
            name,
            description: "",
            causality: Causality::Local,
            variability: Variability::Continuous,
            unit: None,
            display_unit: None,
            min: None,
            max: None,
            out_of_range: OutOfRange::Reject,
            access,
            enumeration: None,
        }
    }

    /// A Real variable read by `get`; an output until declared otherwise.
    pub const fn real(value_reference: u32, name: &'static str, get: fn(&M) -> f64) -> Self {
        Self::base(value_reference, name, Access::Real { get, set: None })
            .with_causality(Causality::Output, Variability::Continuous)
    }

    /// An Integer variable read by `get`; an output until declared otherwise.
    pub const fn integer(value_reference: u32, name: &'static str, get: fn(&M) -> i32) -> Self {
        Self::base(value_reference, name, Access::Integer { get, set: None })
            .with_causality(Causality::Output, Variability::Discrete)
    }

    /// A Boolean variable read by `get`; an output until declared otherwise.
    pub const fn boolean(value_reference: u32, name: &'static str, get: fn(&M) -> bool) -> Self {
        Self::base(value_reference, name, Access::Boolean { get, set: None })
            .with_causality(Causality::Output, Variability::Discrete)
    }

    const fn with_causality(mut self, causality: Causality, variability: Variability) -> Self {
        self.causality = causality;
        self.variability = variability;
        self
    }

    /// Declare as a fixed parameter (settable before initialization only).
    pub const fn parameter_real(self, set: fn(&mut M, f64)) -> Self {
        self.with_real_setter(set)
            .with_causality(Causality::Parameter, Variability::Fixed)
    }

    /// Declare as a fixed Integer parameter.
    pub const fn parameter_integer(self, set: fn(&mut M, i32)) -> Self {
        self.with_integer_setter(set)
            .with_causality(Causality::Parameter, Variability::Fixed)
    }

    /// Declare as a fixed Boolean parameter.
    pub const fn parameter_boolean(self, set: fn(&mut M, bool)) -> Self {
        self.with_boolean_setter(set)
            .with_causality(Causality::Parameter, Variability::Fixed)
    }

    /// Make a parameter tunable (settable between steps too).
    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// Declare as a continuous Real input.
    pub const fn input_real(self, set: fn(&mut M, f64)) -> Self {
        self.with_real_setter(set)
            .with_causality(Causality::Input, Variability::Continuous)
    }

    /// Declare as a discrete Integer input.
    pub const fn input_integer(self, set: fn(&mut M, i32)) -> Self {
        self.with_integer_setter(set)
            .with_causality(Causality::Input, Variability::Discrete)
    }

    /// Declare as a calculated parameter (read-only, computed from parameters).
    pub const fn calculated_parameter(self) -> Self {
        self.with_causality(Causality::CalculatedParameter, Variability::Fixed)
    }

    /// Declare as a discrete output (for Real outputs that change only at events).
    pub const fn discrete(mut self) -> Self {
        self.variability = Variability::Discrete;
        self
    }

    const fn with_real_setter(mut self, setter: fn(&mut M, f64)) -> Self {
        if let Access::Real { get, .. } = self.access {
            self.access = Access::Real {
                get,
                set: Some(setter),
            };
        } else {
            panic!("real setter on a non-Real variable");
        }
        self
    }

    const fn with_integer_setter(mut self, setter: fn(&mut M, i32)) -> Self {
        if let Access::Integer { get, .. } = self.access {
            self.access = Access::Integer {
                get,
                set: Some(setter),
            };
        } else {
            panic!("integer setter on a non-Integer variable");
        }
        self
    }

    const fn with_boolean_setter(mut self, setter: fn(&mut M, bool)) -> Self {
        if let Access::Boolean { get, .. } = self.access {
            self.access = Access::Boolean {
                get,
                set: Some(setter),
            };
        } else {
            panic!("boolean setter on a non-Boolean variable");
        }
        self
    }

    pub const fn unit(mut self, unit: &'static str) -> Self {
        self.unit = Some(unit);
        self
    }

    pub const fn display_unit(mut self, display_unit: &'static str) -> Self {
        self.display_unit = Some(display_unit);
        self
    }

    /// Valid range; values outside are rejected unless [`Variable::clamp`] is set.
    pub const fn range(mut self, min: f64, max: f64) -> Self {
        self.min = Some(min);
        self.max = Some(max);
        self
    }

    pub const fn min(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }

    pub const fn max(mut self, max: f64) -> Self {
        self.max = Some(max);
        self
    }

    /// Clamp out-of-range values with a warning instead of rejecting them.
    pub const fn clamp(mut self) -> Self {
        self.out_of_range = OutOfRange::Clamp;
        self
    }

    /// Name the codes of an Integer variable (FMI 3.0 `Enumeration`).
    pub const fn enumeration(mut self, enumeration: &'static EnumerationType) -> Self {
        self.enumeration = Some(enumeration);
        self
    }

    pub const fn describe(mut self, description: &'static str) -> Self {
        self.description = description;
        self
    }

    pub fn var_type(&self) -> VarType {
        match self.access {
            Access::Real { .. } => VarType::Real,
            Access::Integer { .. } => VarType::Integer,
            Access::Boolean { .. } => VarType::Boolean,
        }
    }

    /// `initial` as written to the XML (None = attribute omitted).
    pub fn initial(&self) -> Option<Initial> {
        match self.causality {
            Causality::Parameter | Causality::Input => None, // exact by default
            Causality::CalculatedParameter | Causality::Output => Some(Initial::Calculated),
            Causality::Local => Some(Initial::Calculated),
        }
    }

    /// Whether the XML carries a start value (and the importer may set it).
    pub fn has_start(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input)
    }

    pub fn is_settable(&self) -> bool {
        match self.access {
            Access::Real { set, .. } => set.is_some(),
            Access::Integer { set, .. } => set.is_some(),
            Access::Boolean { set, .. } => set.is_some(),
        }
    }

    /// Settable after initialization (inputs and tunable parameters).
    pub fn settable_while_stepping(&self) -> bool {
        self.causality == Causality::Input
            || (self.causality == Causality::Parameter && self.variability == Variability::Tunable)
    }

    /// The current value as text (for docs, GUID hashing and logs).
    pub fn value_text(&self, model: &M) -> String {
        match self.access {
            Access::Real { get, .. } => format_real(get(model)),
            Access::Integer { get, .. } => get(model).to_string(),
            Access::Boolean { get, .. } => get(model).to_string(),
        }
    }
}

/// Shortest round-trip decimal text of a finite f64 (valid XML `xs:double`).
pub fn format_real(value: f64) -> String {
    let magnitude = value.abs();
    if magnitude == 0.0 || (1e-4..1e15).contains(&magnitude) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}

/// A unit of `UnitDefinitions`, with SI base-unit exponents and display units.
#[derive(Clone, Copy, Debug)]
pub struct Unit {
    pub name: &'static str,
    /// Exponents of kg, m, s, A, K, mol, cd, rad.
    pub base: BaseUnit,
    pub display_units: &'static [DisplayUnit],
}

/// SI base-unit exponents (FMI 2.0 `BaseUnit`).
#[derive(Clone, Copy, Debug, Default)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub rad: i32,
    pub factor: f64,
}

/// A display unit: `display = factor * value + offset`.
#[derive(Clone, Copy, Debug)]
pub struct DisplayUnit {
    pub name: &'static str,
    pub factor: f64,
    pub offset: f64,
}

/// Degrees, for angles held in radians.
pub const DEG: DisplayUnit = DisplayUnit {
    name: "deg",
    factor: 180.0 / std::f64::consts::PI,
    offset: 0.0,
};
/// Degrees per second, for angular rates held in rad/s.
pub const DEG_PER_S: DisplayUnit = DisplayUnit {
    name: "deg/s",
    factor: 180.0 / std::f64::consts::PI,
    offset: 0.0,
};

impl Unit {
    pub const fn new(name: &'static str, kg: i32, m: i32, s: i32, rad: i32) -> Unit {
        Unit {
            name,
            base: BaseUnit {
                kg,
                m,
                s,
                rad,
                factor: 1.0,
            },
            display_units: &[],
        }
    }

    pub const fn with_display(mut self, display_units: &'static [DisplayUnit]) -> Unit {
        self.display_units = display_units;
        self
    }
}

/// SI units used by marine models, ready for a model's unit list.
pub mod si {
    use super::{Unit, DEG, DEG_PER_S};
    pub const RAD: Unit = Unit::new("rad", 0, 0, 0, 1).with_display(&[DEG]);
    pub const RAD_PER_S: Unit = Unit::new("rad/s", 0, 0, -1, 1).with_display(&[DEG_PER_S]);
    pub const RAD_PER_S2: Unit = Unit::new("rad/s2", 0, 0, -2, 1);
    /// Dimensionless.
    pub const ONE: Unit = Unit::new("1", 0, 0, 0, 0);
    pub const ONE_PER_S: Unit = Unit::new("1/s", 0, 0, -1, 0);
    pub const S: Unit = Unit::new("s", 0, 0, 1, 0);
    pub const M: Unit = Unit::new("m", 0, 1, 0, 0);
    pub const M_PER_S: Unit = Unit::new("m/s", 0, 1, -1, 0);
    pub const KG: Unit = Unit::new("kg", 1, 0, 0, 0);
    pub const KG_M2: Unit = Unit::new("kg.m2", 1, 2, 0, 0);
    pub const KG_PER_M3: Unit = Unit::new("kg/m3", 1, -3, 0, 0);
    pub const N: Unit = Unit::new("N", 1, 1, -2, 0);
    pub const N_M: Unit = Unit::new("N.m", 1, 2, -2, 0);
    pub const N_S_PER_M: Unit = Unit::new("N.s/m", 1, 0, -1, 0);
    pub const N_S: Unit = Unit::new("N.s", 1, 1, -1, 0);
    pub const N_M_S: Unit = Unit::new("N.m.s", 1, 2, -1, 0);
    pub const N_PER_RAD: Unit = Unit::new("N/rad", 1, 1, -2, -1);
    pub const N_M_PER_RAD: Unit = Unit::new("N.m/rad", 1, 2, -2, -1);
}

#[cfg(test)]
mod tests {
    use super::format_real;

    #[test]
    fn reals_round_trip_as_text() {
        for v in [
            0.0,
            1.0,
            -2.5,
            0.01,
            1e-7,
            137.4,
            57.29577951308232,
            1e20,
            -3.7e-12,
        ] {
            let text = format_real(v);
            assert_eq!(text.parse::<f64>().unwrap(), v, "{text}");
        }
        assert_eq!(format_real(36.0), "36");
        assert_eq!(format_real(1e-7), "1e-7");
        assert_eq!(format_real(0.01), "0.01");
    }
}
