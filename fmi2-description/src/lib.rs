//! modelDescription.xml, the GUID, and `documentation/index.html`, all
//! generated from a model's variable table (`serde` + `quick-xml`): the
//! FMI 2.0 description here, the FMI 3.0 one in [`fmi3`], both from the same
//! table.

mod common;
pub mod fmi3;

use common::{
    braced_hash, default_experiment, html_page, log_categories, range_text, unit_definitions,
    unit_text, xml_document, DefaultExperimentXml, HtmlRow, LogCategories, UnitDefinitions,
};
use fmi2::model::Model;
use fmi2::variables::{format_real, Access, Causality, Variable};
use serde::Serialize;
use std::path::Path;

pub use fmi3::{documentation_html_fmi3, instantiation_token, model_description_fmi3};

/// Name of the tool written to `generationTool`.
pub const GENERATION_TOOL: &str = concat!("fmi2-rs ", env!("CARGO_PKG_VERSION"));

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct FmiModelDescription<'a> {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'a str,
    #[serde(rename = "@modelName")]
    model_name: &'a str,
    #[serde(rename = "@guid")]
    guid: &'a str,
    #[serde(rename = "@description")]
    description: &'a str,
    #[serde(rename = "@version")]
    version: &'a str,
    #[serde(rename = "@generationTool")]
    generation_tool: &'a str,
    #[serde(rename = "@variableNamingConvention")]
    variable_naming_convention: &'a str,
    #[serde(rename = "@numberOfEventIndicators")]
    number_of_event_indicators: u32,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation<'a>,
    #[serde(rename = "UnitDefinitions")]
    unit_definitions: UnitDefinitions<'static>,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories<'static>,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperimentXml,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables<'a>,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

#[derive(Serialize)]
struct CoSimulation<'a> {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'a str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    can_handle_variable_communication_step_size: bool,
    #[serde(rename = "@canInterpolateInputs")]
    can_interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously")]
    can_run_asynchronuously: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    can_be_instantiated_only_once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    can_not_use_memory_management_functions: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    provides_directional_derivative: bool,
}

#[derive(Serialize)]
struct ModelVariables<'a> {
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariable<'a>>,
}

#[derive(Serialize)]
struct ScalarVariable<'a> {
    #[serde(rename = "@name")]
    name: &'a str,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description")]
    description: &'a str,
    #[serde(rename = "@causality")]
    causality: &'a str,
    #[serde(rename = "@variability")]
    variability: &'a str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'a str>,
    #[serde(rename = "$value")]
    kind: TypeXml<'a>,
}

#[derive(Serialize)]
enum TypeXml<'a> {
    Real {
        #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
        unit: Option<&'a str>,
        #[serde(rename = "@displayUnit", skip_serializing_if = "Option::is_none")]
        display_unit: Option<&'a str>,
        #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
        min: Option<String>,
        #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
        max: Option<String>,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<String>,
    },
    Integer {
        #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
        min: Option<String>,
        #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
        max: Option<String>,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<String>,
    },
    Boolean {
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<String>,
    },
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Outputs")]
    outputs: Unknowns,
    #[serde(rename = "InitialUnknowns")]
    initial_unknowns: Unknowns,
}

#[derive(Serialize)]
struct Unknowns {
    #[serde(rename = "Unknown")]
    unknowns: Vec<UnknownXml>,
}

#[derive(Serialize)]
struct UnknownXml {
    #[serde(rename = "@index")]
    index: usize,
}

fn scalar_variable<'a, M>(variable: &'a Variable<M>, defaults: &M) -> ScalarVariable<'a> {
    let start = variable.has_start().then(|| variable.value_text(defaults));
    let bound = |b: Option<f64>| b.map(format_real);
    let int_bound = |b: Option<f64>| b.map(|v| (v as i64).to_string());
    let kind = match variable.access {
        Access::Real { .. } => TypeXml::Real {
            unit: variable.unit,
            display_unit: variable.display_unit,
            min: bound(variable.min),
            max: bound(variable.max),
            start,
        },
        Access::Integer { .. } => TypeXml::Integer {
            min: int_bound(variable.min),
            max: int_bound(variable.max),
            start,
        },
        Access::Boolean { .. } => TypeXml::Boolean { start },
    };
    ScalarVariable {
        name: variable.name,
        value_reference: variable.value_reference,
        description: variable.description,
        causality: variable.causality.name(),
        variability: variable.variability.name(),
        initial: variable.initial().map(|i| i.name()),
        kind,
    }
}

fn render<M: Model>(guid: &str) -> String {
    let defaults = M::new();
    let variables = M::VARIABLES;
    // FMI indices are 1-based positions in ModelVariables.
    let indices = |keep: fn(&Variable<M>) -> bool| Unknowns {
        unknowns: variables
            .iter()
            .enumerate()
            .filter(|(_, v)| keep(v))
            .map(|(i, _)| UnknownXml { index: i + 1 })
            .collect(),
    };
    let description = FmiModelDescription {
        fmi_version: "2.0",
        model_name: M::MODEL_IDENTIFIER,
        guid,
        description: M::DESCRIPTION,
        version: M::VERSION,
        generation_tool: GENERATION_TOOL,
        variable_naming_convention: "flat",
        number_of_event_indicators: 0,
        co_simulation: CoSimulation {
            model_identifier: M::MODEL_IDENTIFIER,
            needs_execution_tool: false,
            can_handle_variable_communication_step_size: true,
            can_interpolate_inputs: false,
            max_output_derivative_order: 0,
            can_run_asynchronuously: false,
            can_be_instantiated_only_once_per_process: false,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: false,
        },
        unit_definitions: unit_definitions::<M>(),
        log_categories: log_categories(),
        default_experiment: default_experiment::<M>(),
        model_variables: ModelVariables {
            variables: variables
                .iter()
                .map(|v| scalar_variable(v, &defaults))
                .collect(),
        },
        model_structure: ModelStructure {
            outputs: indices(|v| v.causality == Causality::Output),
            initial_unknowns: indices(|v| {
                matches!(
                    v.causality,
                    Causality::Output | Causality::CalculatedParameter
                )
            }),
        },
    };
    xml_document(&description)
}

/// The GUID: a hash of everything in the description, so any change to the
/// interface (names, references, units, start values, texts) changes it.
pub fn guid<M: Model>() -> String {
    braced_hash(&render::<M>(""))
}

/// The complete modelDescription.xml.
pub fn model_description<M: Model>() -> String {
    render::<M>(&guid::<M>())
}

/// `documentation/index.html`: the model's own text plus the variable table.
pub fn documentation_html<M: Model>() -> String {
    let defaults = M::new();
    let rows: String = M::VARIABLES
        .iter()
        .map(|v| {
            HtmlRow {
                name: v.name,
                value_reference: v.value_reference,
                causality: v.causality.name(),
                type_name: v.var_type().name(),
                unit: unit_text(v),
                start: if v.has_start() {
                    v.value_text(&defaults)
                } else {
                    String::new()
                },
                range: range_text(v),
                description: v.description,
            }
            .render()
        })
        .collect();
    let interface = format!(
        "FMI 2.0 co-simulation FMU, GUID <code>{}</code>, version {}.",
        guid::<M>(),
        M::VERSION
    );
    html_page::<M>(&interface, &rows, "")
}

/// Compare the checked-in `<dir>/<id>.xml` and `<dir>/<id>.html` (FMI 2.0)
/// and `<dir>/fmi3/<id>.xml` and `<dir>/fmi3/<id>.html` (FMI 3.0) with the
/// generator; with `UPDATE_MODEL_DESCRIPTION=1` rewrite them instead. Also
/// checks that the GUID and the instantiation token the binary embeds are
/// the current ones. Returns a description of the drift, if any.
pub fn check_generated_files<M: Model>(dir: &Path) -> Result<(), String> {
    let id = M::MODEL_IDENTIFIER;
    let fmi3_dir = dir.join("fmi3");
    let files = [
        (dir.join(format!("{id}.xml")), model_description::<M>()),
        (dir.join(format!("{id}.html")), documentation_html::<M>()),
        (
            fmi3_dir.join(format!("{id}.xml")),
            model_description_fmi3::<M>(),
        ),
        (
            fmi3_dir.join(format!("{id}.html")),
            documentation_html_fmi3::<M>(),
        ),
    ];
    let update = std::env::var("UPDATE_MODEL_DESCRIPTION").is_ok_and(|v| v == "1");
    for (path, generated) in files {
        if update {
            let parent = path.parent().expect("a file in a directory");
            std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
            std::fs::write(&path, generated).map_err(|e| format!("{}: {e}", path.display()))?;
            continue;
        }
        let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
        if checked_in != generated {
            return Err(format!(
                "{} differs from the generator; regenerate with \
                 `UPDATE_MODEL_DESCRIPTION=1 cargo test` and review the diff",
                path.display()
            ));
        }
    }
    if update {
        return Ok(());
    }
    let embedded = [
        ("GUID", M::GUID, guid::<M>()),
        (
            "instantiation token",
            M::INSTANTIATION_TOKEN,
            instantiation_token::<M>(),
        ),
    ];
    for (what, embedded, current) in embedded {
        if embedded != current {
            return Err(format!(
                "{id} embeds the {what} {embedded} but its table hashes to {current}: rebuild \
                 (its build.rs reads the checked-in XML)"
            ));
        }
    }
    Ok(())
}

/// Consistency checks of a variable table that the type system cannot make:
/// unique names and value references, units declared in `UNITS`, start
/// values finite and inside their range, and what the FMI 3.0 view needs
/// ([`fmi3::table_problems`]: arrays, enumerations, references unique across
/// types). Each model crate runs this in a test.
pub fn check_table<M: Model>() -> Result<(), String> {
    let defaults = M::new();
    let mut problems = Vec::new();
    let variables = M::VARIABLES;
    for (i, v) in variables.iter().enumerate() {
        for w in &variables[..i] {
            if w.name == v.name {
                problems.push(format!("duplicate name {}", v.name));
            }
            if w.value_reference == v.value_reference && w.var_type() == v.var_type() {
                problems.push(format!(
                    "{} and {} share {} value reference {}",
                    w.name,
                    v.name,
                    v.var_type().name(),
                    v.value_reference
                ));
            }
        }
        if v.value_reference as usize >= u16::MAX as usize {
            problems.push(format!("{}: value reference too large", v.name));
        }
        if v.description.is_empty() {
            problems.push(format!("{}: no description", v.name));
        }
        if let Some(unit) = v.unit {
            match M::UNITS.iter().find(|u| u.name == unit) {
                None => problems.push(format!("{}: unit {unit} is not in UNITS", v.name)),
                Some(u) => {
                    if let Some(d) = v.display_unit {
                        if !u.display_units.iter().any(|x| x.name == d) {
                            problems.push(format!(
                                "{}: display unit {d} is not defined for {unit}",
                                v.name
                            ));
                        }
                    }
                }
            }
        } else if v.display_unit.is_some() {
            problems.push(format!("{}: display unit without unit", v.name));
        }
        if v.var_type() == fmi2::variables::VarType::Real && v.unit.is_none() {
            problems.push(format!("{}: Real variable without unit", v.name));
        }
        if v.has_start() {
            let value = match v.access {
                Access::Real { get, .. } => get(&defaults),
                Access::Integer { get, .. } => get(&defaults) as f64,
                Access::Boolean { .. } => 0.0,
            };
            let lo = v.min.unwrap_or(f64::NEG_INFINITY);
            let hi = v.max.unwrap_or(f64::INFINITY);
            if !value.is_finite() || !(lo..=hi).contains(&value) {
                problems.push(format!(
                    "{}: start value {value} outside [{lo}, {hi}]",
                    v.name
                ));
            }
        }
    }
    problems.extend(fmi3::table_problems(variables, M::ARRAYS, &defaults));
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems.join("\n"))
    }
}
