//! The FMI 3.0 modelDescription.xml, instantiation token and
//! `documentation/index.html`, from the same variable table as the FMI 2.0
//! ones.
//!
//! The table is the FMI 2.0 interface row by row; FMI 3.0 sees it through
//! [`Model::ARRAYS`] and each row's enumeration: a run of rows named by an
//! [`ArrayVariable`] becomes one array variable that takes the value
//! reference of its first row (the other rows' references are FMI 2.0
//! only), and an Integer row with an [`EnumerationType`] becomes an
//! `Enumeration` of that declared type. [`table_problems`] checks that a
//! table allows this view; the generator relies on it.

use crate::common::{
    braced_hash, default_experiment, html_escape, html_page, log_categories, range_text,
    unit_definitions, unit_text, xml_document, DefaultExperimentXml, HtmlRow, LogCategories,
    UnitDefinitions,
};
use crate::GENERATION_TOOL;
use fmi2::model::Model;
use fmi2::variables::{
    format_real, Access, ArrayVariable, Causality, EnumerationType, VarType, Variability, Variable,
    FMI3_TIME_VALUE_REFERENCE,
};
use serde::Serialize;

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct FmiModelDescription<'a> {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'a str,
    #[serde(rename = "@modelName")]
    model_name: &'a str,
    #[serde(rename = "@instantiationToken")]
    instantiation_token: &'a str,
    #[serde(rename = "@description")]
    description: &'a str,
    #[serde(rename = "@version")]
    version: &'a str,
    #[serde(rename = "@generationTool")]
    generation_tool: &'a str,
    #[serde(rename = "@variableNamingConvention")]
    variable_naming_convention: &'a str,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation<'a>,
    #[serde(rename = "UnitDefinitions")]
    unit_definitions: UnitDefinitions<'static>,
    #[serde(rename = "TypeDefinitions", skip_serializing_if = "Option::is_none")]
    type_definitions: Option<TypeDefinitions>,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories<'static>,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperimentXml,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

#[derive(Serialize)]
struct CoSimulation<'a> {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'a str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    can_be_instantiated_only_once_per_process: bool,
    #[serde(rename = "@canGetAndSetFMUState")]
    can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUState")]
    can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivatives")]
    provides_directional_derivatives: bool,
    #[serde(rename = "@providesAdjointDerivatives")]
    provides_adjoint_derivatives: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    can_handle_variable_communication_step_size: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@providesIntermediateUpdate")]
    provides_intermediate_update: bool,
    #[serde(rename = "@mightReturnEarlyFromDoStep")]
    might_return_early_from_do_step: bool,
    #[serde(rename = "@canReturnEarlyAfterIntermediateUpdate")]
    can_return_early_after_intermediate_update: bool,
    #[serde(rename = "@hasEventMode")]
    has_event_mode: bool,
    #[serde(rename = "@providesEvaluateDiscreteStates")]
    provides_evaluate_discrete_states: bool,
}

#[derive(Serialize)]
struct TypeDefinitions {
    #[serde(rename = "EnumerationType")]
    enumerations: Vec<EnumerationTypeXml>,
}

#[derive(Serialize)]
struct EnumerationTypeXml {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "Item")]
    items: Vec<ItemXml>,
}

#[derive(Serialize)]
struct ItemXml {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@value")]
    value: i32,
    #[serde(rename = "@description")]
    description: &'static str,
}

#[derive(Serialize)]
struct ModelVariables {
    #[serde(rename = "$value")]
    variables: Vec<TypedVariable>,
}

/// The element name is the FMI 3.0 type; the attributes are the same set
/// for every type (those a type does not have stay `None`).
#[derive(Serialize)]
enum TypedVariable {
    Float64(VariableXml),
    Int32(VariableXml),
    Enumeration(VariableXml),
    Boolean(VariableXml),
}

#[derive(Serialize)]
struct VariableXml {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'static str>,
    #[serde(rename = "@declaredType", skip_serializing_if = "Option::is_none")]
    declared_type: Option<&'static str>,
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
    unit: Option<&'static str>,
    #[serde(rename = "@displayUnit", skip_serializing_if = "Option::is_none")]
    display_unit: Option<&'static str>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<String>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<String>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<String>,
    #[serde(rename = "Dimension", skip_serializing_if = "Option::is_none")]
    dimension: Option<DimensionXml>,
}

#[derive(Serialize)]
struct DimensionXml {
    #[serde(rename = "@start")]
    start: usize,
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Output")]
    outputs: Vec<UnknownXml>,
    #[serde(rename = "InitialUnknown")]
    initial_unknowns: Vec<UnknownXml>,
}

#[derive(Serialize)]
struct UnknownXml {
    #[serde(rename = "@valueReference")]
    value_reference: u32,
}

/// Name and description of the independent variable, which the generator
/// adds to every table (see [`FMI3_TIME_VALUE_REFERENCE`]).
const TIME: (&str, &str) = ("time", "Simulation time");

/// One FMI 3.0 variable: a single row of the table, or the run of rows an
/// [`ArrayVariable`] names. The first row gives every attribute but the
/// name and description (the rows of a run share them, see
/// [`table_problems`]).
struct View<'a, M> {
    name: &'static str,
    description: &'static str,
    rows: &'a [Variable<M>],
    array: bool,
}

impl<M> View<'_, M> {
    fn first(&self) -> &Variable<M> {
        &self.rows[0]
    }

    fn value_reference(&self) -> u32 {
        self.first().value_reference
    }

    /// The start value: the rows' values, space-separated for an array.
    fn start(&self, defaults: &M) -> Option<String> {
        self.first().has_start().then(|| {
            let values: Vec<String> = self.rows.iter().map(|r| r.value_text(defaults)).collect();
            values.join(" ")
        })
    }
}

/// The table as FMI 3.0 variables, in table order; an array stands where
/// its first row is.
fn view<'a, M>(table: &'a [Variable<M>], arrays: &[ArrayVariable]) -> Vec<View<'a, M>> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < table.len() {
        let row = &table[i];
        let array = arrays
            .iter()
            .find(|a| a.first_value_reference == row.value_reference && a.len > 0);
        out.push(match array {
            Some(a) => {
                let end = (i + a.len).min(table.len());
                View {
                    name: a.name,
                    description: a.description,
                    rows: &table[i..end],
                    array: true,
                }
            }
            None => View {
                name: row.name,
                description: row.description,
                rows: &table[i..=i],
                array: false,
            },
        });
        i += out.last().map_or(1, |v| v.rows.len());
    }
    out
}

/// The FMI 3.0 type name of a row.
fn type_name<M>(v: &Variable<M>) -> &'static str {
    match (v.var_type(), v.enumeration) {
        (VarType::Real, _) => "Float64",
        (VarType::Integer, None) => "Int32",
        (VarType::Integer, Some(_)) => "Enumeration",
        (VarType::Boolean, _) => "Boolean",
    }
}

/// The distinct enumeration types of a table, in order of first use.
fn enumerations<M>(table: &[Variable<M>]) -> Vec<&'static EnumerationType> {
    let mut out: Vec<&'static EnumerationType> = Vec::new();
    for e in table.iter().filter_map(|v| v.enumeration) {
        if !out.iter().any(|seen| std::ptr::eq(*seen, e)) {
            out.push(e);
        }
    }
    out
}

fn variable_xml<M>(v: &View<'_, M>, defaults: &M) -> TypedVariable {
    let first = v.first();
    let integer_bound = |b: Option<f64>| b.map(|x| (x as i64).to_string());
    let (min, max) = match first.access {
        Access::Real { .. } => (first.min.map(format_real), first.max.map(format_real)),
        Access::Integer { .. } => (integer_bound(first.min), integer_bound(first.max)),
        Access::Boolean { .. } => (None, None),
    };
    let xml = VariableXml {
        name: v.name,
        value_reference: first.value_reference,
        description: v.description,
        causality: first.causality.name(),
        variability: first.variability.name(),
        initial: first.initial().map(|i| i.name()),
        declared_type: first.enumeration.map(|e| e.name),
        unit: first.unit,
        display_unit: first.display_unit,
        min,
        max,
        start: v.start(defaults),
        dimension: v.array.then_some(DimensionXml {
            start: v.rows.len(),
        }),
    };
    let typed: fn(VariableXml) -> TypedVariable = match (first.var_type(), first.enumeration) {
        (VarType::Real, _) => TypedVariable::Float64,
        (VarType::Integer, None) => TypedVariable::Int32,
        (VarType::Integer, Some(_)) => TypedVariable::Enumeration,
        (VarType::Boolean, _) => TypedVariable::Boolean,
    };
    typed(xml)
}

/// The independent variable: no start value, no `initial` (FMI 3.0 forbids both).
fn time_xml() -> TypedVariable {
    TypedVariable::Float64(VariableXml {
        name: TIME.0,
        value_reference: FMI3_TIME_VALUE_REFERENCE,
        description: TIME.1,
        causality: "independent",
        variability: "continuous",
        initial: None,
        declared_type: None,
        unit: None,
        display_unit: None,
        min: None,
        max: None,
        start: None,
        dimension: None,
    })
}

fn render<M: Model>(token: &str) -> String {
    let defaults = M::new();
    let variables = view(M::VARIABLES, M::ARRAYS);
    let references = |keep: fn(Causality) -> bool| -> Vec<UnknownXml> {
        variables
            .iter()
            .filter(|v| keep(v.first().causality))
            .map(|v| UnknownXml {
                value_reference: v.value_reference(),
            })
            .collect()
    };
    let enumerations = enumerations(M::VARIABLES);
    let description = FmiModelDescription {
        fmi_version: "3.0",
        model_name: M::MODEL_IDENTIFIER,
        instantiation_token: token,
        description: M::DESCRIPTION,
        version: M::VERSION,
        generation_tool: GENERATION_TOOL,
        variable_naming_convention: "flat",
        co_simulation: CoSimulation {
            model_identifier: M::MODEL_IDENTIFIER,
            needs_execution_tool: false,
            can_be_instantiated_only_once_per_process: false,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivatives: false,
            provides_adjoint_derivatives: false,
            can_handle_variable_communication_step_size: true,
            max_output_derivative_order: 0,
            provides_intermediate_update: false,
            might_return_early_from_do_step: false,
            can_return_early_after_intermediate_update: false,
            has_event_mode: false,
            provides_evaluate_discrete_states: false,
        },
        unit_definitions: unit_definitions::<M>(),
        type_definitions: (!enumerations.is_empty()).then(|| TypeDefinitions {
            enumerations: enumerations
                .iter()
                .map(|e| EnumerationTypeXml {
                    name: e.name,
                    description: e.description,
                    items: e
                        .items
                        .iter()
                        .map(|i| ItemXml {
                            name: i.name,
                            value: i.value,
                            description: i.description,
                        })
                        .collect(),
                })
                .collect(),
        }),
        log_categories: log_categories(),
        default_experiment: default_experiment::<M>(),
        model_variables: ModelVariables {
            variables: std::iter::once(time_xml())
                .chain(variables.iter().map(|v| variable_xml(v, &defaults)))
                .collect(),
        },
        model_structure: ModelStructure {
            outputs: references(|c| c == Causality::Output),
            initial_unknowns: references(|c| {
                matches!(c, Causality::Output | Causality::CalculatedParameter)
            }),
        },
    };
    xml_document(&description)
}

/// The `instantiationToken`: a hash of the whole FMI 3.0 description, so
/// any change of the interface changes it (formatted like the GUID).
pub fn instantiation_token<M: Model>() -> String {
    braced_hash(&render::<M>(""))
}

/// The complete FMI 3.0 modelDescription.xml.
pub fn model_description_fmi3<M: Model>() -> String {
    render::<M>(&instantiation_token::<M>())
}

/// `documentation/index.html` of the FMI 3.0 archive: the variables as FMI
/// 3.0 sees them, the enumeration types, and which FMI 2.0 rows each array
/// gathers.
pub fn documentation_html_fmi3<M: Model>() -> String {
    let defaults = M::new();
    let variables = view(M::VARIABLES, M::ARRAYS);
    let time = HtmlRow {
        name: TIME.0,
        value_reference: FMI3_TIME_VALUE_REFERENCE,
        causality: "independent",
        type_name: "Float64",
        unit: String::new(),
        start: String::new(),
        range: String::new(),
        description: TIME.1,
    }
    .render();
    let rows: String = std::iter::once(time)
        .chain(variables.iter().map(|v| {
            let first = v.first();
            let mut type_name = match first.enumeration {
                Some(e) => format!("Enumeration {}", e.name),
                None => type_name(first).to_string(),
            };
            if v.array {
                type_name.push_str(&format!("[{}]", v.rows.len()));
            }
            HtmlRow {
                name: v.name,
                value_reference: v.value_reference(),
                causality: first.causality.name(),
                type_name: &type_name,
                unit: unit_text(first),
                start: v.start(&defaults).unwrap_or_default(),
                range: range_text(first),
                description: v.description,
            }
            .render()
        }))
        .collect();
    let mut sections = String::new();
    let enumerations = enumerations(M::VARIABLES);
    if !enumerations.is_empty() {
        sections.push_str("<h2>Enumerations</h2>\n");
        for e in enumerations {
            sections.push_str(&format!(
                "<h3><code>{}</code></h3>\n<p>{}</p>\n<table>\n\
                 <tr><th>item</th><th>value</th><th>description</th></tr>\n",
                html_escape(e.name),
                html_escape(e.description)
            ));
            for i in e.items {
                sections.push_str(&format!(
                    "<tr><td><code>{}</code></td><td>{}</td><td>{}</td></tr>\n",
                    html_escape(i.name),
                    i.value,
                    html_escape(i.description)
                ));
            }
            sections.push_str("</table>\n");
        }
    }
    let arrays: Vec<&View<'_, M>> = variables.iter().filter(|v| v.array).collect();
    if !arrays.is_empty() {
        sections.push_str(
            "<h2>Arrays</h2>\n<p>Each array is a run of scalar variables of the FMI 2.0 \
             interface; it takes the value reference of its first element, the other \
             elements' references exist in FMI 2.0 only.</p>\n<ul>\n",
        );
        for a in arrays {
            let last = &a.rows[a.rows.len() - 1];
            sections.push_str(&format!(
                "<li><code>{}</code> (value reference {}): FMI 2.0 <code>{}</code> .. \
                 <code>{}</code>, value references {}..{}</li>\n",
                html_escape(a.name),
                a.value_reference(),
                html_escape(a.first().name),
                html_escape(last.name),
                a.value_reference(),
                last.value_reference
            ));
        }
        sections.push_str("</ul>\n");
    }
    let interface = format!(
        "FMI 3.0 co-simulation FMU, instantiation token <code>{}</code>, version {}.",
        instantiation_token::<M>(),
        M::VERSION
    );
    html_page::<M>(&interface, &rows, &sections)
}

/// What keeps `table` from being published as FMI 3.0 with `arrays`
/// (empty: nothing). The checks the FMI 2.0 view needs are in
/// [`crate::check_table`], which calls this one.
pub fn table_problems<M>(
    table: &[Variable<M>],
    arrays: &[ArrayVariable],
    defaults: &M,
) -> Vec<String> {
    let mut problems = Vec::new();
    for (i, v) in table.iter().enumerate() {
        for w in &table[..i] {
            if w.value_reference == v.value_reference && w.var_type() != v.var_type() {
                problems.push(format!(
                    "{} and {} share value reference {} (FMI 3.0 references are unique across types)",
                    w.name, v.name, v.value_reference
                ));
            }
        }
        if v.var_type() != VarType::Real && v.variability == Variability::Continuous {
            problems.push(format!(
                "{}: {} variables cannot be continuous in FMI 3.0",
                v.name,
                type_name(v)
            ));
        }
        if matches!(
            v.causality,
            Causality::Parameter | Causality::CalculatedParameter
        ) && !matches!(v.variability, Variability::Fixed | Variability::Tunable)
        {
            problems.push(format!(
                "{}: a {} must be fixed or tunable",
                v.name,
                v.causality.name()
            ));
        }
        if let Some(e) = v.enumeration {
            problems.extend(enumeration_problems(v, e, defaults));
        }
    }
    let used = enumerations(table);
    for (i, e) in used.iter().enumerate() {
        if used[..i].iter().any(|f| f.name == e.name) {
            problems.push(format!(
                "two different enumeration types are named {}",
                e.name
            ));
        }
    }
    if table.iter().any(|v| v.name == TIME.0) || arrays.iter().any(|a| a.name == TIME.0) {
        problems.push(format!(
            "the name {} is FMI 3.0's independent variable",
            TIME.0
        ));
    }
    for (k, a) in arrays.iter().enumerate() {
        problems.extend(array_problems(table, a));
        if table.iter().any(|v| v.name == a.name) || arrays[..k].iter().any(|b| b.name == a.name) {
            problems.push(format!("array {}: the name is already taken", a.name));
        }
        let overlaps = |b: &ArrayVariable| {
            let (a0, b0) = (
                a.first_value_reference as usize,
                b.first_value_reference as usize,
            );
            a0 < b0 + b.len && b0 < a0 + a.len
        };
        if arrays[..k].iter().any(overlaps) {
            problems.push(format!("array {} overlaps another array", a.name));
        }
    }
    problems
}

fn enumeration_problems<M>(v: &Variable<M>, e: &EnumerationType, defaults: &M) -> Vec<String> {
    let mut problems = Vec::new();
    let Access::Integer { get, .. } = v.access else {
        return vec![format!(
            "{}: only an Integer variable can be an enumeration",
            v.name
        )];
    };
    if e.items.is_empty() {
        problems.push(format!("enumeration {} has no items", e.name));
    }
    for (i, item) in e.items.iter().enumerate() {
        for earlier in &e.items[..i] {
            if earlier.name == item.name {
                problems.push(format!(
                    "enumeration {}: duplicate item name {}",
                    e.name, item.name
                ));
            }
            if earlier.value == item.value {
                problems.push(format!(
                    "enumeration {}: duplicate item value {}",
                    e.name, item.value
                ));
            }
        }
    }
    let is_item = |value: i64| e.items.iter().any(|item| i64::from(item.value) == value);
    if let (Some(lo), Some(hi)) = (v.min, v.max) {
        let (lo, hi) = (lo.ceil() as i64, hi.floor() as i64);
        // More codes than items cannot all be items: say so without walking
        // a possibly huge range.
        if hi - lo >= e.items.len() as i64 {
            problems.push(format!(
                "{}: range [{lo}, {hi}] has more codes than enumeration {} has items",
                v.name, e.name
            ));
        } else if let Some(missing) = (lo..=hi).find(|&c| !is_item(c)) {
            problems.push(format!(
                "{}: code {missing} in [{lo}, {hi}] is not an item of enumeration {}",
                v.name, e.name
            ));
        }
    }
    if v.has_start() && !is_item(i64::from(get(defaults))) {
        problems.push(format!(
            "{}: start value {} is not an item of enumeration {}",
            v.name,
            get(defaults),
            e.name
        ));
    }
    problems
}

fn array_problems<M>(table: &[Variable<M>], a: &ArrayVariable) -> Vec<String> {
    if a.len == 0 {
        return vec![format!("array {} has no elements", a.name)];
    }
    let Some(start) = table
        .iter()
        .position(|v| v.value_reference == a.first_value_reference)
    else {
        return vec![format!(
            "array {}: no variable has value reference {}",
            a.name, a.first_value_reference
        )];
    };
    let Some(rows) = table.get(start..start + a.len) else {
        return vec![format!(
            "array {}: the table ends before its {} elements",
            a.name, a.len
        )];
    };
    let first = &rows[0];
    let mut problems = Vec::new();
    for (k, row) in rows.iter().enumerate().skip(1) {
        if row.value_reference != a.first_value_reference + k as u32 {
            problems.push(format!(
                "array {}: element {k} ({}) has value reference {}, not {} (elements are \
                 consecutive rows with consecutive references)",
                a.name,
                row.name,
                row.value_reference,
                a.first_value_reference + k as u32
            ));
        }
        let same = row.var_type() == first.var_type()
            && row.causality == first.causality
            && row.variability == first.variability
            && row.unit == first.unit
            && row.display_unit == first.display_unit
            && row.min == first.min
            && row.max == first.max
            && row.out_of_range == first.out_of_range
            && match (row.enumeration, first.enumeration) {
                (Some(x), Some(y)) => std::ptr::eq(x, y),
                (None, None) => true,
                _ => false,
            };
        if !same {
            problems.push(format!(
                "array {}: element {k} ({}) differs from element 0 ({}) in type, causality, \
                 variability, unit, range or enumeration",
                a.name, row.name, first.name
            ));
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2::fmu_state::{StateError, StateReader, StateWriter};
    use fmi2::variables::{si, EnumerationItem, Unit};
    use fmi2::{Logger, Step, StepError, StepOutcome};

    #[derive(Clone)]
    struct Toy {
        x: f64,
        gains: [f64; 3],
        mode: i32,
    }

    type V = Variable<Toy>;

    static MODE: EnumerationType = EnumerationType {
        name: "Mode",
        description: "Toy mode",
        items: &[
            EnumerationItem {
                name: "off",
                value: 0,
                description: "Off",
            },
            EnumerationItem {
                name: "on",
                value: 1,
                description: "On",
            },
        ],
    };

    macro_rules! gain {
        ($vr:expr, $name:expr, $k:literal) => {
            V::real($vr, $name, |t| t.gains[$k])
                .parameter_real(|t, v| t.gains[$k] = v)
                .unit("m")
                .min(0.0)
                .describe("gain")
        };
    }

    const fn mode(vr: u32, name: &'static str) -> V {
        V::integer(vr, name, |t| t.mode)
            .parameter_integer(|t, v| t.mode = v)
            .enumeration(&MODE)
            .range(0.0, 1.0)
            .describe("mode")
    }

    static TABLE: &[V] = &[
        V::real(0, "x", |t| t.x)
            .input_real(|t, v| t.x = v)
            .unit("m")
            .describe("input"),
        gain!(10, "gain_0", 0),
        gain!(11, "gain_1", 1),
        gain!(12, "gain_2", 2),
        mode(20, "mode"),
        V::integer(1, "count", |t| t.mode * 2).describe("an Int32 output"),
        V::boolean(2, "flag", |t| t.mode == 1).describe("a Boolean output"),
        V::real(30, "twice", |t| 2.0 * t.x)
            .calculated_parameter()
            .unit("m")
            .describe("calculated"),
    ];

    static ARRAYS: &[ArrayVariable] = &[ArrayVariable {
        name: "gains",
        description: "the gains",
        first_value_reference: 10,
        len: 3,
    }];

    impl Model for Toy {
        const MODEL_IDENTIFIER: &'static str = "Toy";
        const DESCRIPTION: &'static str = "toy";
        const VERSION: &'static str = "1";
        const GUID: &'static str = "";
        const STATE_VERSION: u16 = 1;
        const VARIABLES: &'static [Variable<Self>] = TABLE;
        const UNITS: &'static [Unit] = &[si::M];
        const ARRAYS: &'static [ArrayVariable] = ARRAYS;
        const INSTANTIATION_TOKEN: &'static str = "";
        const DOCUMENTATION_HTML: &'static str = "";

        fn new() -> Self {
            Toy {
                x: 0.5,
                gains: [1.0, 2.0, 3.0],
                mode: 1,
            }
        }
        fn initialize(&mut self, _: f64, _: &mut Logger) -> Result<(), String> {
            Ok(())
        }
        fn do_step(&mut self, _: &Step, _: &mut Logger) -> Result<StepOutcome, StepError> {
            Ok(StepOutcome::Continue)
        }
        fn save_state(&self, _: &mut StateWriter) {}
        fn load_state(&mut self, _: &mut StateReader<'_>) -> Result<(), StateError> {
            Ok(())
        }
    }

    /// The element of the variable named `name` in `xml`, up to the first `/>`
    /// (its end, or its first child's).
    fn element<'a>(xml: &'a str, name: &str) -> &'a str {
        let key = format!(" name=\"{name}\"");
        let at = xml
            .find(&key)
            .unwrap_or_else(|| panic!("no {name} in\n{xml}"));
        let start = xml[..at].rfind('<').unwrap();
        let end = at + xml[at..].find("/>").unwrap() + 2;
        &xml[start..end]
    }

    #[test]
    fn the_fmi3_description_publishes_the_table_view() {
        let xml = model_description_fmi3::<Toy>();
        let token = instantiation_token::<Toy>();
        assert!(xml.contains(&format!("instantiationToken=\"{token}\"")));
        assert!(element(&xml, "time").starts_with(
            "<Float64 name=\"time\" valueReference=\"65535\" description=\"Simulation time\" \
             causality=\"independent\" variability=\"continuous\""
        ));
        // The run of three rows is one array with the first row's reference.
        let gains = element(&xml, "gains");
        assert!(gains.starts_with(
            "<Float64 name=\"gains\" valueReference=\"10\" description=\"the gains\" \
             causality=\"parameter\" variability=\"fixed\" unit=\"m\" min=\"0\" start=\"1 2 3\">"
        ));
        assert!(gains.contains("<Dimension start=\"3\"/>"));
        assert!(!xml.contains("gain_0") && !xml.contains("gain_1"));
        assert!(!xml.contains("valueReference=\"11\""));
        assert_eq!(
            element(&xml, "mode"),
            "<Enumeration name=\"mode\" valueReference=\"20\" description=\"mode\" \
             causality=\"parameter\" variability=\"fixed\" declaredType=\"Mode\" min=\"0\" \
             max=\"1\" start=\"1\"/>"
        );
        assert!(xml.contains(
            "<EnumerationType name=\"Mode\" description=\"Toy mode\">\n      \
             <Item name=\"off\" value=\"0\" description=\"Off\"/>"
        ));
        assert!(element(&xml, "count").starts_with(
            "<Int32 name=\"count\" valueReference=\"1\" description=\"an Int32 output\" \
             causality=\"output\" variability=\"discrete\" initial=\"calculated\""
        ));
        assert!(element(&xml, "flag").starts_with("<Boolean name=\"flag\""));
        assert!(element(&xml, "twice").contains("causality=\"calculatedParameter\""));
        let structure = &xml[xml.find("<ModelStructure>").unwrap()..];
        assert_eq!(
            structure,
            "<ModelStructure>\n    <Output valueReference=\"1\"/>\n    \
             <Output valueReference=\"2\"/>\n    <InitialUnknown valueReference=\"1\"/>\n    \
             <InitialUnknown valueReference=\"2\"/>\n    \
             <InitialUnknown valueReference=\"30\"/>\n  </ModelStructure>\n\
             </fmiModelDescription>\n"
        );
    }

    #[test]
    fn the_token_is_the_hash_of_the_description_without_it() {
        let token = instantiation_token::<Toy>();
        assert_eq!(token, braced_hash(&render::<Toy>("")));
        let groups: Vec<usize> = token
            .trim_matches(|c| c == '{' || c == '}')
            .split('-')
            .map(str::len)
            .collect();
        assert_eq!(groups, [8, 4, 4, 4, 12]);
        assert_ne!(token, crate::guid::<Toy>());
    }

    #[test]
    fn the_fmi3_documentation_lists_arrays_and_enumerations() {
        let html = documentation_html_fmi3::<Toy>();
        assert!(html.contains(&instantiation_token::<Toy>()));
        assert!(html.contains(
            "<td><code>gains</code></td><td>10</td><td>parameter</td><td>Float64[3]</td>"
        ));
        assert!(html.contains("<td>Enumeration Mode</td>"));
        assert!(html.contains("<tr><td><code>on</code></td><td>1</td><td>On</td></tr>"));
        assert!(html.contains(
            "FMI 2.0 <code>gain_0</code> .. <code>gain_2</code>, value references 10..12"
        ));
        assert!(!html.contains("<code>gain_1</code>"));
    }

    fn problems(table: &[V], arrays: &[ArrayVariable]) -> String {
        table_problems(table, arrays, &Toy::new()).join("\n")
    }

    fn array(name: &'static str, first: u32, len: usize) -> ArrayVariable {
        ArrayVariable {
            name,
            description: "",
            first_value_reference: first,
            len,
        }
    }

    #[test]
    fn a_consistent_table_has_no_problems() {
        assert_eq!(problems(TABLE, ARRAYS), "");
        assert!(crate::check_table::<Toy>().is_ok());
    }

    #[test]
    fn value_references_are_unique_across_types() {
        let table = [gain!(10, "g", 0), mode(10, "m")];
        assert!(problems(&table, &[]).contains("g and m share value reference 10"));
    }

    #[test]
    fn array_elements_are_consecutive_alike_rows() {
        let gaps = [gain!(10, "a", 0), gain!(12, "b", 1)];
        assert!(problems(&gaps, &[array("g", 10, 2)]).contains("has value reference 12, not 11"));
        let interleaved = [gain!(10, "a", 0), mode(20, "m"), gain!(11, "b", 1)];
        assert!(problems(&interleaved, &[array("g", 10, 2)]).contains("element 1 (m)"));
        let other_unit = [gain!(10, "a", 0), gain!(11, "b", 1).unit("s")];
        assert!(problems(&other_unit, &[array("g", 10, 2)]).contains("differs from element 0"));
        let other_range = [gain!(10, "a", 0), gain!(11, "b", 1).max(5.0)];
        assert!(problems(&other_range, &[array("g", 10, 2)]).contains("differs from element 0"));
        let short = [gain!(10, "a", 0)];
        assert!(problems(&short, &[array("g", 10, 2)]).contains("table ends"));
        assert!(
            problems(&short, &[array("g", 99, 1)]).contains("no variable has value reference 99")
        );
        assert!(problems(&short, &[array("g", 10, 0)]).contains("no elements"));
        assert!(problems(&short, &[array("a", 10, 1)]).contains("the name is already taken"));
        let pair = [gain!(10, "a", 0), gain!(11, "b", 1)];
        assert!(problems(&pair, &[array("g", 10, 2), array("h", 11, 1)]).contains("overlaps"));
    }

    #[test]
    fn enumeration_ranges_are_items() {
        let wide = [mode(20, "m").range(0.0, 2.0)];
        assert!(problems(&wide, &[]).contains("more codes than enumeration Mode has items"));
        let shifted = [mode(20, "m").range(1.0, 2.0)];
        assert!(problems(&shifted, &[]).contains("code 2 in [1, 2] is not an item"));
        static TWICE: EnumerationType = EnumerationType {
            name: "Twice",
            description: "",
            items: &[
                EnumerationItem {
                    name: "a",
                    value: 0,
                    description: "",
                },
                EnumerationItem {
                    name: "a",
                    value: 0,
                    description: "",
                },
            ],
        };
        let duplicate = [mode(20, "m").enumeration(&TWICE).range(0.0, 0.0)];
        let found = problems(&duplicate, &[]);
        assert!(found.contains("duplicate item name a"), "{found}");
        assert!(found.contains("duplicate item value 0"), "{found}");
        let on_real = [gain!(10, "g", 0).enumeration(&MODE)];
        assert!(problems(&on_real, &[]).contains("only an Integer variable"));
    }

    #[test]
    fn fmi3_variability_rules_hold() {
        let continuous_integer = [V::integer(1, "n", |t| t.mode)
            .input_integer(|t, v| t.mode = v)
            .unit("m")];
        let mut table = continuous_integer;
        table[0].variability = Variability::Continuous;
        assert!(problems(&table, &[]).contains("n: Int32 variables cannot be continuous"));
        let mut parameter = [gain!(10, "g", 0)];
        parameter[0].variability = Variability::Discrete;
        assert!(problems(&parameter, &[]).contains("g: a parameter must be fixed or tunable"));
        let time = [gain!(10, "time", 0)];
        assert!(problems(&time, &[]).contains("independent variable"));
    }
}
